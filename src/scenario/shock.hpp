#pragma once
// scenario = "shock": the paper's experiment. Thermalize with the piston at rest at x = 0, then
// drive it at constant piston.speed along +x; sample strips (piston and lab frames), track the
// shock, take 2D coarse-grained grids and particle snapshots; ensemble over realizations.
// Writes DIR/fields.h5 and DIR/snapshots.h5 and returns the summary.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "observe/shock_front.hpp"  // shock_front(), used with the shock scenario
#include "scenario/config_keys.hpp"
#include "scenario/setup.hpp"

namespace hardshock {

nlohmann::json run_shock(const Config& cfg, const RunOptions& opt, io::OutputDir& dir);
/// A run's late bad-input checks (its observables' keys), without running (driver.hpp
/// check_config).
void check_shock(const Config& cfg);
/// `hardshock merge` of shock parts (run directories of disjoint realizations of `cfg`).
nlohmann::json merge_shock(const Config& cfg, const std::vector<std::filesystem::path>& parts,
                           io::OutputDir& dir);

// Shared trajectories. Observing never changes a run (Simulation::disks()), regrids come at
// fixed times from the piston start and rebases at fixed marks, so a shock realization's
// trajectory does not depend on kTrajectoryNeutralKeys (scenario/config_keys.hpp): runs that
// differ only in where they end and in what they observe make the same trajectory in realization
// k, each a prefix of the longest one's.
// The paper's grid runs and its sweeps' points at the same (u_p, u*, eps) are such runs.

/// The trajectory class of a resolved shock config: every key but kTrajectoryNeutralKeys, one
/// "key = value" line each. Runs of one class may share their trajectories.
std::string shock_trajectory_class(const Config& cfg);

/// One run of a group run by run_shock_groups: its resolved config and output directory.
struct SharedShockRun {
  Config cfg;
  std::filesystem::path out;
};
/// Called once per run of a group when the group is done, with the run's files written to
/// `dir` (fields.h5, snapshots.h5) and its summary: the caller adds the rest and keeps `dir`.
using SharedRunDone =
    std::function<void(const SharedShockRun& run, io::OutputDir& dir, nlohmann::json summary)>;

/// Runs groups of shock runs, each group of one trajectory class (else std::logic_error): each
/// realization's trajectory is made once per group, as long as its longest run, with every
/// run's observers on it, and each run ends and is measured where it would alone, so it writes
/// what it writes alone, byte for byte (wall-clock keys aside; tested). The realizations of all
/// groups share one pool of opt.jobs threads, in order. No checkpoints, --check, ranges or MPI
/// ranks. Returns the indices of the groups in which a realization collapsed: nothing of those
/// is written (a run alone collapses or not on its own; make them alone).
std::vector<std::size_t> run_shock_groups(const std::vector<std::vector<SharedShockRun>>& groups,
                                          const RunOptions& opt, const SharedRunDone& done);

}  // namespace hardshock
