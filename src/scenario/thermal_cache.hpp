#pragma once
// The thermal cache (`hardshock run|sweep --thermal-cache DIR`): each realization's state at the
// end of its thermalization, kept across runs, so that runs differing only in what comes after
// it (the piston speed, the duration, sampling, observables: a sweep, the paper's grid of runs)
// thermalize each realization once.
//
// Rules:
// - An entry is found by the thermal class of the config and the realization's seed. The class
//   is a hash of this binary and of every resolved config key except those read only after the
//   thermalization (post_thermal_key). Another binary, or any other key changed, is a miss,
//   never a stale hit.
// - Exact: a realization restored from the cache writes byte for byte what it writes without
//   it (tested). That holds because the scenario rebuilds its grid right after the restore
//   (Simulation::load_state_for_rebuild), and that rebuild re-derives everything the saved
//   state leaves out. So the shock scenario uses the cache only when it regrids (a moving
//   piston with regrids), and never under --check (the audit of the thermalization would be
//   skipped).
// - Not carried: the collapse guard starts watching at the end of the thermalization (as on a
//   resume from a checkpoint), and a progress line skips the phase.
// - Files: DIR/<class>/<seed>.bin (16 hex digits each), written atomically and checksummed
//   (io/archive). A damaged or foreign file counts as a miss and is replaced.
// - Sharing: runs on other threads or processes may read and fill one DIR at the same time
//   (an entry is written whole under its final name, and two writers write the same bytes).
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "engine/engine_state.hpp"
#include "io/config.hpp"
#include "scenario/config_keys.hpp"
#include "scenario/phases.hpp"

namespace hardshock {

/// Whether a config key is read only after the thermalization (scenario/config_keys.hpp: the
/// keys a trajectory does not depend on, and those the drive reads).
inline bool post_thermal_key(const std::string& key) {
  return key_in(kTrajectoryNeutralKeys, key) || key_in(kDriveKeys, key);
}

/// One entry: the engine state right after thermalize() and what thermalize() returned.
struct ThermalEntry {
  EngineState engine;
  Thermalized thermalized;
};

class ThermalCache {
 public:
  /// Nothing is created until the first save (which makes the directories it needs).
  explicit ThermalCache(std::filesystem::path dir);
  const std::filesystem::path& dir() const { return dir_; }

  /// The thermal class of a resolved config (see the rules above).
  static std::uint64_t thermal_class(const Config& cfg);

  /// The entry of (class, seed), if there is a readable one.
  std::optional<ThermalEntry> load(std::uint64_t thermal_class, std::uint64_t seed) const;
  void save(std::uint64_t thermal_class, std::uint64_t seed, const ThermalEntry& e) const;
  std::filesystem::path path(std::uint64_t thermal_class, std::uint64_t seed) const;

 private:
  std::filesystem::path dir_;
};

/// The thermalization phase through the cache of the run (RunOptions::thermal_cache), else
/// thermalize(). On a hit `sim` holds the restored state and must be regridded before it runs
/// (the caller's rebuild, which the cache's exactness rests on); on a miss the phase runs and
/// its end state is saved. `cfg`: the run's resolved config (its thermal class).
Thermalized thermalize_cached(Simulation& sim, double t_end, PhaseWatch& watch,
                              const RealizationContext& ctx, const Config& cfg);

}  // namespace hardshock
