#pragma once
// Config keys by the part of a run that reads them, for what is shared between runs: the thermal
// cache (scenario/thermal_cache.hpp: runs equal up to the end of the thermalization) and shared
// trajectories (scenario/shock.hpp run_shock_groups: runs equal up to where they end and what they
// observe). An entry ending in '.' is a whole table.
#include <array>
#include <string>
#include <string_view>

namespace hardshock {

/// Keys a realization's trajectory does not depend on: where the run ends, how many realizations
/// it has, what it samples and observes (observing never changes a run: Simulation::disks()),
/// and the other scenarios' tables.
inline constexpr std::array<std::string_view, 9> kTrajectoryNeutralKeys = {
    "run.duration",
    "run.piston_displacement",
    "run.stop_front_fraction",
    "run.realizations",
    "run.checkpoint_interval",
    "sampling.",
    "observe.",
    "hydro.",
    "cooling."};

/// Keys the drive reads from the piston start on (the trajectory after the thermalization
/// depends on them; the thermalization does not).
inline constexpr std::array<std::string_view, 2> kDriveKeys = {"piston.",
                                                               "neighbour.regrid_interval"};

/// Whether `key` is one of `keys` (or in one of its tables).
template <std::size_t N>
bool key_in(const std::array<std::string_view, N>& keys, const std::string& key) {
  for (const std::string_view k : keys)
    if (k.back() == '.' ? key.rfind(k, 0) == 0 : key == k) return true;
  return false;
}

}  // namespace hardshock
