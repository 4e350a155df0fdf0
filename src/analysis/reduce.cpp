#include "analysis/reduce.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/hdf5.hpp"
#include "io/provenance.hpp"
#include "io/text_file.hpp"

namespace hardshock::analysis {
namespace fs = std::filesystem;
namespace h5 = io::h5;

namespace {

/// The files copied as they are.
const char* const kCopied[] = {"summary.json", "config.toml", "analysis.json", "sweep.csv",
                               "compare.json"};

/// A summary.json whose provenance has no date (builds before the date was recorded) gets the
/// UTC day its file was last written, the day the run finished, marked as such; any other
/// summary is copied byte for byte.
std::string dated_summary(const fs::path& file, std::string bytes) {
  nlohmann::json j = nlohmann::json::parse(bytes, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("provenance") ||
      !j["provenance"].is_object() || j["provenance"].contains("date"))
    return bytes;
  const auto written = std::chrono::file_clock::to_sys(fs::last_write_time(file));
  const auto day = std::chrono::floor<std::chrono::days>(written);
  const std::chrono::year_month_day ymd{day};
  char text[16];
  std::snprintf(text, sizeof text, "%04d-%02u-%02u", static_cast<int>(ymd.year()),
                static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()));
  j["provenance"]["date"] = text;
  j["provenance"]["date_source"] =
      "the day summary.json was written (hardshock reduce; the run's build recorded no date)";
  return j.dump(2) + "\n";
}

/// fields.h5 -> reduced.h5 (see reduce.hpp).
void write_reduced(const fs::path& fields, const fs::path& target, const std::string& source,
                   std::span<const char* const> datasets) {
  const h5::File in = h5::File::open_read(fields);
  const std::size_t strips =
      in.exists("piston_frame/x") ? in.open_dataset("piston_frame/x").shape().at(0) : 0;
  io::AtomicFile af(target);
  {
    auto out = h5::File::create(af.temp_path());
    out.set_attr("description",
                 "hardshock reduce: the arrays `hardshock report` reads, cut from " + source +
                     "; [time][strip] arrays keep the first " + std::to_string(kReducedStrips) +
                     " strips (the piston strip and the end-state registration strips); units "
                     "as in fields.h5 (attribute units of each dataset)");
    out.set_attr("source", source);
    if (in.has_attr("config")) out.set_attr("config", in.attr_string("config"));
    // The provenance of the run the arrays come from, and the build that reduced them.
    for (const char* key : {"hardshock_version", "hardshock_commit", "hardshock_dirty",
                            "build_type", "compiler", "config_hash"})
      if (in.has_attr(key)) out.set_attr(key, in.attr_string(key));
    out.set_attr("reduced_by", io::version_line());
    if (in.has_attr("realizations"))
      out.set_attr("realizations", in.attr<std::int64_t>("realizations").at(0));
    for (const char* name : datasets) {
      if (!in.exists(name)) continue;
      const h5::Dataset ds = in.open_dataset(name);
      h5::Array<double> a = ds.read<double>();
      const bool strip_array = std::string(name).rfind("piston_frame/", 0) == 0 &&
                               a.shape.size() == 2 && strips > 0 && a.shape[1] == strips;
      if (strip_array && strips > kReducedStrips) {
        std::vector<double> cut;
        cut.reserve(a.shape[0] * kReducedStrips);
        for (std::size_t k = 0; k < a.shape[0]; ++k)
          cut.insert(cut.end(), a.data.begin() + static_cast<std::ptrdiff_t>(k * strips),
                     a.data.begin() + static_cast<std::ptrdiff_t>(k * strips + kReducedStrips));
        a.data = std::move(cut);
        a.shape[1] = kReducedStrips;
      } else if (std::string(name) == "piston_frame/x" && a.shape[0] > kReducedStrips) {
        a.data.resize(kReducedStrips);
        a.shape[0] = kReducedStrips;
      }
      h5::DatasetOptions opt;
      if (a.data.size() >= 256) opt.gzip_level = 6;
      auto d = out.create_dataset<double>(name, a.shape, a.data, opt);
      if (ds.has_attr("units")) d.set_attr("units", ds.attr_string("units"));
    }
    out.close();
  }
  af.commit();
}

}  // namespace

ReduceSummary reduce_runs(const fs::path& runs, const fs::path& out) {
  std::error_code ec;
  if (!fs::is_directory(runs, ec))
    throw std::invalid_argument("runs directory " + runs.string() + " is not a directory");
  const fs::path in_abs = fs::weakly_canonical(runs), out_abs = fs::weakly_canonical(out);
  const auto rel_out = out_abs.lexically_relative(in_abs);
  if (out_abs == in_abs || (!rel_out.empty() && *rel_out.begin() != ".."))
    throw std::invalid_argument("output directory " + out.string() + " lies inside " +
                                runs.string() + " (expected a separate directory)");
  std::vector<fs::path> dirs = {runs};
  for (auto it = fs::recursive_directory_iterator(runs); it != fs::recursive_directory_iterator();
       ++it) {
    if (!it->is_directory()) continue;
    const std::string name = it->path().filename().string();
    if (name == "checkpoint" || name == "figures") {
      it.disable_recursion_pending();
      continue;
    }
    dirs.push_back(it->path());
  }
  std::sort(dirs.begin(), dirs.end());
  ReduceSummary sum;
  for (const auto& dir : dirs) {
    const bool run = std::any_of(std::begin(kCopied), std::end(kCopied),
                                 [&](const char* f) { return fs::exists(dir / f); });
    if (!run && !fs::exists(dir / "fields.h5")) continue;
    const fs::path rel = dir.lexically_relative(runs);
    const fs::path target = out / rel;
    fs::create_directories(target);
    for (const char* file : kCopied) {
      if (!fs::exists(dir / file)) continue;
      std::string bytes = io::read_text(dir / file);
      if (std::string_view(file) == "summary.json")
        bytes = dated_summary(dir / file, std::move(bytes));
      io::write_text_atomic(target / file, bytes);
      sum.bytes += bytes.size();
    }
    if (fs::exists(dir / "fields.h5")) {
      // A sweep point (its parent holds sweep.csv): only the registration strips are read.
      const bool point = fs::exists(dir.parent_path() / "sweep.csv") && dir != runs;
      write_reduced(dir / "fields.h5", target / "reduced.h5", (rel / "fields.h5").generic_string(),
                    point ? std::span<const char* const>(kPointDatasets)
                          : std::span<const char* const>(kReducedDatasets));
      sum.bytes += fs::file_size(target / "reduced.h5");
      ++sum.reduced_h5;
    }
    ++sum.directories;
  }
  return sum;
}

}  // namespace hardshock::analysis
