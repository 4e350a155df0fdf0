#pragma once
// From a validated Config to a ready Simulation: geometry, boundaries, collision rule, start.
#include <cstdint>
#include <memory>
#include <string>

#include "engine/simulation.hpp"
#include "io/config.hpp"
#include "observe/cooling_collapse.hpp"
#include "observe/observable.hpp"
#include "observe/progress.hpp"
#include "physics/collision_models.hpp"
#include "physics/initial_state.hpp"

namespace hardshock {

class Checkpoint;    // scenario/checkpoint.hpp
class ThermalCache;  // scenario/thermal_cache.hpp

SystemGeometry geometry_from(const Config& cfg);
CollisionRule rule_from(const Config& cfg);
/// The configured collision model (physics/collision_models.hpp) and a reader of its parameters
/// (valid while `cfg` lives).
const CollisionModel& collision_model_of(const Config& cfg);
ParameterReader parameters_of(const Config& cfg);
/// What the homogeneous kinetic theory uses of the configured model: its cooling law, the
/// restitution (1 for elastic) and the activation threshold u* (u_rms1; 0 for models without
/// one), for theory/cooling_reference.hpp.
struct CoolingTheoryInputs {
  CoolingTheory theory;
  double restitution, threshold;
};
CoolingTheoryInputs cooling_theory_of(const Config& cfg);
Boundaries boundaries_from(const Config& cfg, const SystemGeometry& g);
/// A fresh realization: lattice start with the given seed, at engine time 0.
std::unique_ptr<Simulation> make_simulation(const Config& cfg, std::uint64_t seed);

/// The inelastic collapse guard of a realization (collapse.collisions, collapse.window); times
/// in its message are relative to `time_origin` (tau1), `label` names the realization, and
/// `window` says whether its window follows the mean free time (cooling) or stays fixed.
CollapseGuard make_collapse_guard(const Config& cfg, std::size_t n, double time_origin,
                                  std::string label,
                                  CollapseGuard::Window window = CollapseGuard::Window::kFixed);

/// What the observables of a measurement phase from engine time t_start to t_start + duration
/// (tau1) are built from (observe/observable.hpp).
ObservableSetup observable_setup(const Config& cfg, const SystemGeometry& g, double t_start,
                                 double duration);

/// Options of `hardshock run` that are not physics (not part of the config).
struct RunOptions {
  bool check = false;                                        ///< overlap audit at every sample
  unsigned jobs = 1;                                         ///< threads for the ensemble
  ProgressMode progress = ProgressMode::Off;                 ///< progress on stderr
  std::int64_t first_realization = 0, end_realization = -1;  ///< range; -1 = all
  Checkpoint* checkpoint = nullptr;  ///< save and resume realizations there (null: never)
  /// Thermalized states shared across runs (null: every realization thermalizes); the outputs
  /// are the same either way.
  const ThermalCache* thermal_cache = nullptr;
};

}  // namespace hardshock
