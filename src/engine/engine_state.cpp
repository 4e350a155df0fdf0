#include "engine/engine_state.hpp"

#include <stdexcept>
#include <string>
#include <variant>

namespace hardshock {

EngineState Simulation::save_state() const {
  if (events_total_ != rebuilt_events_ || now_ != rebuilt_now_ || origin_ != rebuilt_origin_)
    throw std::logic_error(
        "Simulation::save_state: not at a canonical point (events since the last grid rebuild)");
  return save_state_for_rebuild();
}

EngineState Simulation::save_state_for_rebuild() const {
  if (rebuild_pending_)
    throw std::logic_error(
        "Simulation::save_state_for_rebuild: a restored state awaits its grid rebuild");
  EngineState s;
  const std::size_t n = kin_.size();
  s.n = n;
  s.diameter = diameter_;
  s.kin.resize(4 * n);
  s.count.resize(n);
  s.cell.resize(n);
  s.orig.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Kin& a = kin_[k];
    s.kin[4 * k] = a.x0;
    s.kin[4 * k + 1] = a.y0;
    s.kin[4 * k + 2] = a.vx;
    s.kin[4 * k + 3] = a.vy;
    s.count[k] = ev_[k].changed;
    s.cell[k] = ev_[k].cell;
    s.orig[k] = ev_[k].orig;
  }
  s.last_collision = last_collision_;
  s.now = now_;
  s.origin = origin_;
  s.box = box_;
  s.counters = counters_;
  s.events_total = events_total_;
  s.next_resort = next_resort_;
  s.grid_bin = rebuilt_bin_;
  return s;
}

void Simulation::restore_disks(const EngineState& s) {
  ++view_version_;
  const std::size_t n = kin_.size();
  auto mismatch = [](const std::string& what) {
    return std::runtime_error("checkpoint: the saved engine state has another " + what +
                              " than this run");
  };
  if (s.n != n || s.kin.size() != 4 * n || s.count.size() != n || s.cell.size() != n ||
      s.orig.size() != n)
    throw mismatch("number of disks");
  if (s.diameter != diameter_) throw mismatch("disk diameter");
  if (s.box.lx != box_.lx || s.box.ly != box_.ly || s.box.periodic_x != box_.periodic_x ||
      s.box.periodic_y != box_.periodic_y)
    throw mismatch("box");
  if (s.last_collision.size() != last_collision_.size()) throw mismatch("collision rule");
  std::vector<bool> seen(n, false);
  for (const std::int32_t o : s.orig) {
    if (o < 0 || static_cast<std::size_t>(o) >= n || seen[o])
      throw mismatch("disk numbering (not a permutation)");
    seen[o] = true;
  }
  for (std::size_t k = 0; k < n; ++k) {
    kin_[k] = Kin{s.kin[4 * k], s.kin[4 * k + 1], s.kin[4 * k + 2], s.kin[4 * k + 3]};
    ev_[k] = Ev{kNever, -1, 0, s.count[k], -1, kNone, s.orig[k]};
  }
  last_collision_ = s.last_collision;
  now_ = s.now;
  origin_ = s.origin;
  box_ = s.box;
  counters_ = s.counters;
  profile_ = {};
  events_total_ = s.events_total;
  ahead_ = ahead2_ = ahead3_ = -1;
  set_prefetch(prefetch_, tuner_.spans());  // the tuner starts over at the restored event count
}

void Simulation::load_state_for_rebuild(const EngineState& s) {
  restore_disks(s);
  // The saved cells only for sync() until the rebuild (which locates every disk afresh); the
  // grid keeps whatever it held, unused: nothing is predicted until then.
  for (std::size_t k = 0; k < kin_.size(); ++k) ev_[k].cell = s.cell[k];
  rebuilt_bin_ = s.grid_bin;
  rebuild_pending_ = true;
}

void Simulation::load_state(const EngineState& s) {
  restore_disks(s);
  const std::size_t n = kin_.size();
  // The canonical rebuild. The saved order is already the cell order of this grid, so the
  // re-sort inside is the identity; anything else means the state was not canonical.
  if (s.grid_bin > 0)
    regrid_profile(s.grid_bin);
  else
    regrid_uniform();
  for (std::size_t k = 0; k < n; ++k)
    if (ev_[k].cell != s.cell[k] || ev_[k].orig != s.orig[k])
      throw std::runtime_error(
          "checkpoint: the grid rebuild does not reproduce the saved engine state");
  if (next_resort_ != s.next_resort)
    throw std::runtime_error(
        "checkpoint: the re-sort schedule does not match the saved engine state");
  sync();
}

}  // namespace hardshock
