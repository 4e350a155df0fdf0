#pragma once
// The summary.json side of an ensemble: ensemble mean and standard error of per-realization
// scalars (in realization order), the run's totals, and the per-realization table a merge of
// job-array parts reads back.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/text_file.hpp"
#include "physics/initial_state.hpp"
#include "stats/mean_stderr.hpp"

namespace hardshock {

using Scalars = std::map<std::string, double>;

/// The per-realization scalars read off the wall clock: the only ones two runs of the same config
/// and seed may differ in (a rerun, a resume, another --jobs). wall_seconds: the realization's
/// wall time; collisions_per_second: its collisions per wall second (the equilibrium scenario:
/// the whole realization, thermalization included); engine_collisions_per_second: the
/// measurement's collisions per wall second spent in the engine, without the system events;
/// sampling_fraction: the share of the measurement's wall time spent in system events (the
/// sync of every disk, the samplers, the watchers). The equilibrium scenario reports all four.
inline constexpr const char* kWallClockScalars[] = {
    "wall_seconds", "collisions_per_second", "engine_collisions_per_second", "sampling_fraction"};

/// `key` is a wall-clock scalar or its ensemble statistic (KEY_stderr, KEY_total).
inline bool is_wall_clock(const std::string& key) {
  for (const std::string base : kWallClockScalars)
    if (key == base || key == base + "_stderr" || key == base + "_total") return true;
  return false;
}

/// A summary.json less its wall-clock keys (top level and per realization): what a rerun, a
/// resume or another --jobs must reproduce exactly.
inline nlohmann::json without_wall_clock(nlohmann::json s) {
  auto strip = [](nlohmann::json& j) {
    for (auto it = j.begin(); it != j.end();) it = is_wall_clock(it.key()) ? j.erase(it) : ++it;
  };
  strip(s);
  if (s.contains("per_realization")) strip(s["per_realization"]);
  return s;
}

/// For every key of the per-realization objects: the mean under the key, and for more than one
/// realization the standard error of the mean under key + "_stderr".
inline void add_ensemble_stats(nlohmann::json& out, const std::vector<Scalars>& runs) {
  if (runs.empty()) return;
  std::vector<double> column(runs.size());
  for (const auto& [key, _] : runs.front()) {
    for (std::size_t q = 0; q < runs.size(); ++q) column[q] = runs[q].at(key);
    const stats::MeanStderr m = stats::mean_stderr(column);
    out[key] = m.mean;
    if (runs.size() > 1) out[key + "_stderr"] = m.se;
  }
}

/// Totals, not means, for the counters a user adds up: collisions_total, wall_seconds_total,
/// overlap_problems (every scenario's realizations report collisions, wall_seconds and
/// overlap_problems).
inline void add_totals(nlohmann::json& out, const std::vector<Scalars>& runs) {
  double coll = 0, wall = 0, ovl = 0;
  for (const auto& r : runs) {
    coll += r.at("collisions");
    wall += r.at("wall_seconds");
    ovl += r.at("overlap_problems");
  }
  out["collisions_total"] = coll;
  out["wall_seconds_total"] = wall;
  out["overlap_problems"] = ovl;
}

/// The box of a homogeneous run (equilibrium, cooling): n, packing_fraction, diameter (lambda1),
/// lx, ly (lambda1) and number_density (1/lambda1^2).
inline void add_geometry(nlohmann::json& out, const SystemGeometry& g) {
  out["n"] = g.n;
  out["packing_fraction"] = g.packing_fraction;
  out["diameter"] = g.diameter;
  out["lx"] = g.lx;
  out["ly"] = g.ly;
  out["number_density"] = g.number_density;
}

/// Activated over all disk-disk collisions of the ensemble (0 without collisions).
inline double activated_fraction(const std::vector<Scalars>& runs) {
  double coll = 0, act = 0;
  for (const auto& r : runs) {
    coll += r.at("collisions");
    act += r.at("activated_collisions");
  }
  return coll > 0 ? act / coll : 0.0;
}

/// summary.json's "per_realization" of a scenario whose per-realization results are all scalars:
/// the realization index and every scalar by key, in realization order (exact: JSON numbers
/// round-trip doubles; NaN is null). What `hardshock merge` reads back (read_per_realization).
inline nlohmann::json per_realization_json(const std::vector<std::int64_t>& index,
                                           const std::vector<Scalars>& runs) {
  nlohmann::json per;
  per["index"] = index;
  if (!runs.empty())
    for (const auto& [key, _] : runs.front()) {
      nlohmann::json col = nlohmann::json::array();
      for (const auto& r : runs) {
        const double v = r.at(key);
        col.push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr));
      }
      per[key] = std::move(col);
    }
  return per;
}

/// A part's summary.json (the per-realization table a merge reads); std::runtime_error naming the
/// file if it cannot be read or parsed.
inline nlohmann::json read_summary(const std::filesystem::path& file) {
  return io::read_json(file);
}

/// The inverse of per_realization_json (null reads as NaN); throws std::runtime_error naming
/// `what` when the summary has no such table.
inline void read_per_realization(const nlohmann::json& summary, const std::string& what,
                                 std::vector<std::int64_t>& index, std::vector<Scalars>& runs) {
  if (!summary.contains("per_realization") || !summary["per_realization"].contains("index"))
    throw std::runtime_error(what + " has no per_realization table (not a part of this version)");
  const nlohmann::json& per = summary["per_realization"];
  index = per["index"].get<std::vector<std::int64_t>>();
  runs.assign(index.size(), {});
  for (const auto& [key, col] : per.items()) {
    if (key == "index") continue;
    if (col.size() != index.size())
      throw std::runtime_error(what + ": per_realization." + key + " has " +
                               std::to_string(col.size()) + " entries for " +
                               std::to_string(index.size()) + " realizations");
    for (std::size_t q = 0; q < index.size(); ++q)
      runs[q][key] =
          col[q].is_number() ? col[q].get<double>() : std::numeric_limits<double>::quiet_NaN();
  }
}

/// A part's per-realization table (DIR/summary.json of a run made with --realizations-range),
/// what a merge folds: its realization indices and their scalars.
struct PartTable {
  std::vector<std::int64_t> index;
  std::vector<Scalars> scalars;
};
inline PartTable read_part_table(const std::filesystem::path& part) {
  const std::filesystem::path file = part / "summary.json";
  PartTable t;
  read_per_realization(read_summary(file), file.string(), t.index, t.scalars);
  return t;
}

}  // namespace hardshock
