#pragma once
// The restorable state of a Simulation at a canonical point (see Simulation::save_state):
// everything the event loop's future depends on that a grid rebuild does not re-derive.
// Per disk, in the engine's internal (cell) order: the trajectory (x0, y0, vx, vy: position
// extrapolated to engine clock 0, lambda1; velocity, u_rms1), the event counter, the cell (a
// check on the rebuild) and the caller's index. Plus the clock (engine time and its absolute
// origin, tau1), the box and piston, the counters, the re-sort schedule and the grid rebuild
// to repeat. Calendar-queue contents and cached pair predictions are not state: the rebuild's
// predict_all() re-derives them.
#include <cstdint>
#include <vector>

#include "engine/simulation.hpp"

namespace hardshock {

struct EngineState {
  std::uint64_t n = 0;
  double diameter = 0.0;
  std::vector<double> kin;  ///< x0, y0, vx, vy of each disk (internal order)
  std::vector<std::uint32_t> count;
  std::vector<std::int32_t> cell, orig;
  std::vector<double> last_collision;  ///< TC rule only (engine clock)
  double now = 0.0, origin = 0.0;
  Boundaries box;
  EngineCounters counters;
  std::uint64_t events_total = 0, next_resort = 0;
  double grid_bin = 0.0;  ///< the rebuild: regrid_profile(grid_bin), or regrid_uniform() if 0

  template <class Ar>
  void serialize(Ar& ar) {
    ar(n, diameter, kin, count, cell, orig, last_collision, now, origin);
    ar(box.lx, box.ly, box.periodic_x, box.periodic_y, box.piston_x, box.piston_t, box.piston_u);
    auto& c = counters;
    ar(c.collisions, c.activated_collisions, c.wall_collisions, c.piston_collisions,
       c.cell_crossings, c.stale_events, c.roundoff_kicks, c.events, c.energy_dissipated, c.virial,
       c.piston_work);
    ar(events_total, next_resort, grid_bin);
  }
};

}  // namespace hardshock
