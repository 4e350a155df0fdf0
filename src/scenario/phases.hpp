#pragma once
// The pieces a scenario's realization is written with: a realization is a short list of phases
// (thermalize, drive, cool, measure, ...), each a run_until with its system events, and every
// phase runs with the same watchers beside it (scenario/driver.hpp runs the realizations).
#include <cstdint>
#include <string>

#include "engine/simulation.hpp"
#include "observe/audit.hpp"
#include "observe/progress.hpp"
#include "observe/velocity_moments.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/driver.hpp"

namespace hardshock {

/// The watchers of a phase from engine time t_begin to t_end (tau1): the overlap audit
/// (--check; first at t_first, then every `interval`), the progress line (checked every
/// min(interval, 1% of the phase)), and in a checkpointed run the stop poll (t_first, interval).
/// They only observe: with them or without, a run is the same.
struct PhaseWatch {
  PhaseWatch(const RealizationContext& ctx, double t_begin, double t_end, double t_first,
             double interval, const char* label)
      : audit(ctx.options.check, t_first, interval),
        progress(ctx.options.progress, t_begin, t_end, std::min(interval, 0.01 * (t_end - t_begin)),
                 label),
        stop(ctx.stoppable(), t_first, interval) {}
  OverlapAudit audit;
  ProgressLine progress;
  StopPoll stop;
};

/// The end of a thermalization phase: the kinetic energy the next phase's bookkeeping starts from
/// (u_rms1^2, unit mass) and the velocity moments (kurtosis 2 for a 2D Maxwellian).
struct Thermalized {
  double kinetic_energy = 0;
  VelocityMoments moments;
  std::uint64_t collisions = 0;  ///< disk-disk collisions of the phase (the counters restart)
};

/// Thermalization: runs `sim` to engine time t_end with only the watchers, then restarts its
/// counters (the measurement counts from here).
inline Thermalized thermalize(Simulation& sim, double t_end, PhaseWatch& watch) {
  SystemEvent* sys[] = {&watch.audit, &watch.progress, &watch.stop};
  sim.run_until(t_end, sys);
  const std::uint64_t collisions = sim.counters().collisions;
  sim.reset_counters();
  return Thermalized{.kinetic_energy = sim.kinetic_energy(),
                     .moments = velocity_moments(sim.disks()),
                     .collisions = collisions};
}

/// The thermalized-state keys every scenario's summary reports (per realization).
inline void add_thermalized_scalars(std::map<std::string, double>& sc, const Thermalized& th) {
  // <|u|^4> / <|u|^2>^2: 2 for a 2D Maxwellian; the lattice start (equal speeds, 1) relaxes as
  // ~exp(-0.46 t), so the default run.thermalize = 15 is within 0.5%.
  sc["thermalized_velocity_kurtosis"] = th.moments.kurtosis;
  sc["thermalized_velocity_kurtosis_sampling_stderr"] = th.moments.kurtosis_stderr;
}

}  // namespace hardshock
