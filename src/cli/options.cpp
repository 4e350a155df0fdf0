#include "cli/options.hpp"

#include <filesystem>

namespace hardshock {

bool ArgWalk::option(std::string_view name) {
  const std::string& a = arg();
  if (a == name) {
    if (at_ + 1 >= args_.size()) throw UsageError("option " + std::string(name) + " needs a value");
    value_ = args_[++at_];
    return true;
  }
  if (a.size() > name.size() && a.compare(0, name.size(), name) == 0 && a[name.size()] == '=') {
    value_ = a.substr(name.size() + 1);
    return true;
  }
  return false;
}

UsageError ArgWalk::unknown(std::string_view command) const {
  return UsageError("option " + arg() + " is unknown (see hardshock " + std::string(command) +
                    " --help)");
}

bool ConfigArgs::take(ArgWalk& a) {
  if (a.option("--set")) {
    sets.push_back(a.value());
    return true;
  }
  if (a.is_option()) return false;
  if (!path.empty())
    throw UsageError("argument '" + a.arg() + "' is unexpected: one CONFIG file at most");
  path = a.arg();
  return true;
}

Config ConfigArgs::load() const {
  Config c = Config::load(path);
  for (const auto& s : sets) c.set(s);
  return c;
}

unsigned parse_jobs(const std::string& v) {
  try {
    std::size_t pos = 0;
    const long j = std::stol(v, &pos);
    if (pos != v.size() || j < 1 || j > 1024) throw 0;
    return static_cast<unsigned>(j);
  } catch (...) {
    throw UsageError("option --jobs = " + v + " is out of range: allowed an integer in [1, 1024]");
  }
}

bool holds_finished_run(const std::string& dir, const Config& cfg) {
  namespace fs = std::filesystem;
  const fs::path d(dir);
  return fs::exists(d / "summary.json") && fs::exists(d / "config.toml") &&
         same_resolved_config(d / "config.toml", cfg);
}

const std::string& check_thermal_cache_dir(const std::string& v) {
  namespace fs = std::filesystem;
  if (fs::exists(v) && !fs::is_directory(v))
    throw UsageError("option --thermal-cache = " + v +
                     " is not a directory: allowed a directory (created if missing)");
  return v;
}

}  // namespace hardshock
