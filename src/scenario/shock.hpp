#pragma once
// scenario = "shock": the paper's experiment. Thermalize with the piston at rest at x = 0, then
// drive it at constant piston.speed along +x; sample strips (piston and lab frames), track the
// shock, take 2D coarse-grained grids and particle snapshots; ensemble over realizations.
// Writes DIR/fields.h5 and DIR/snapshots.h5 and returns the summary.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "observe/shock_front.hpp"  // shock_front(), used with the shock scenario
#include "scenario/setup.hpp"

namespace hardshock {

nlohmann::json run_shock(const Config& cfg, const RunOptions& opt, io::OutputDir& dir);
/// `hardshock merge` of shock parts (run directories of disjoint realizations of `cfg`).
nlohmann::json merge_shock(const Config& cfg, const std::vector<std::filesystem::path>& parts,
                           io::OutputDir& dir);

}  // namespace hardshock
