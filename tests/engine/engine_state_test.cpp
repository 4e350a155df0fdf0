// Simulation::save_state / load_state (engine/engine_state.*): a state saved at a canonical
// point (right after a grid rebuild) and loaded into a fresh Simulation continues bit for bit
// as the original, through regrids, rebases, re-sorts, the moving piston and the TC rule's
// history; and the API refuses what it cannot restore exactly.
// Units: lengths lambda1, speeds u_rms1, times tau1.
#include "engine/engine_state.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "io/archive.hpp"
#include "io/config.hpp"
#include "scenario/setup.hpp"

using namespace hardshock;

namespace {

// Rebuilds the grid at fixed times, as the shock scenario's regrids do (bin 0: uniform); can
// save the state right after its save_after-th rebuild.
class Regrid : public SystemEvent {
 public:
  Regrid(double first, double every, double bin) : next_(first), every_(every), bin_(bin) {}
  double next_time() const override { return next_; }
  void execute(Simulation& s) override {
    next_ += every_;
    if (bin_ > 0)
      s.regrid_profile(bin_);
    else
      s.regrid_uniform();
    if (++done_ == save_after) {
      saved = s.save_state();
      saved_next = next_;
    }
  }
  int save_after = -1;
  std::optional<EngineState> saved;
  double saved_next = 0.0;

 private:
  double next_, every_, bin_;
  int done_ = 0;
};

Config shock_like() {
  Config c;
  c.set("system.n=1500");
  c.set("collision.model=activated");
  c.set("collision.threshold=2");
  c.set("collision.restitution=0.8");
  c.set("run.piston_displacement=10");
  c.validate();
  return c;
}

Config periodic_tc() {
  Config c;
  c.set("scenario=equilibrium");
  c.set("system.n=1200");
  c.set("system.packing_fraction=0.2");
  c.set("system.aspect_ratio=1");
  c.set("boundary.x=periodic");
  c.set("boundary.y=periodic");
  c.set("collision.model=tc");
  c.set("collision.restitution=0.7");
  c.set("collision.tc=0.3");
  c.validate();
  return c;
}

void expect_same(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.disks().size(), b.disks().size());
  EXPECT_EQ(a.time(), b.time());
  // Bitwise: positions, velocities, counters.
  for (std::size_t k = 0; k < a.disks().size(); ++k) {
    const Disk &p = a.disks()[k], &q = b.disks()[k];
    ASSERT_EQ(std::memcmp(&p.x, &q.x, 4 * sizeof(double)), 0) << "disk " << k;
    ASSERT_EQ(p.count, q.count) << "disk " << k;
  }
  const EngineCounters &c = a.counters(), &d = b.counters();
  EXPECT_EQ(c.collisions, d.collisions);
  EXPECT_EQ(c.activated_collisions, d.activated_collisions);
  EXPECT_EQ(c.wall_collisions, d.wall_collisions);
  EXPECT_EQ(c.piston_collisions, d.piston_collisions);
  EXPECT_EQ(c.cell_crossings, d.cell_crossings);
  EXPECT_EQ(c.stale_events, d.stale_events);
  EXPECT_EQ(c.events, d.events);
  EXPECT_EQ(c.energy_dissipated, d.energy_dissipated);
  EXPECT_EQ(c.virial, d.virial);
  EXPECT_EQ(c.piston_work, d.piston_work);
}

// A state through an archive and back, as a checkpoint or a thermal cache entry stores it.
EngineState round_trip(const EngineState& saved) {
  io::OutArchive out;
  out(saved);
  EngineState s;
  io::InArchive in(out.bytes());
  in(s);
  in.expect_end();
  return s;
}

// Continues the original `a` and the restored `b` from t_save to t_end with the same regrids
// (every `every` tau1, bin as Regrid's): they must agree bit for bit.
void expect_same_continuation(Simulation& a, Simulation& b, double t_save, double every, double bin,
                              double t_end) {
  EXPECT_EQ(b.time(), t_save);
  Regrid ra(t_save + every, every, bin), rb(t_save + every, every, bin);
  SystemEvent* sa[] = {&ra};
  SystemEvent* sb[] = {&rb};
  a.run_until(t_end, sa);
  b.run_until(t_end, sb);
  expect_same(a, b);
  EXPECT_GT(a.counters().collisions, 1000u);
}

// Runs `setup` (which ends at a canonical point) on one Simulation, saves, and continues it to
// t_end with regrids; a second Simulation of the same config loads the state (through an
// archive round trip) and continues with the same regrids. Both must agree bit for bit.
void check_resume(const Config& cfg, const std::function<double(Simulation&)>& setup, double every,
                  double bin, double t_end) {
  auto a = make_simulation(cfg, 7);
  const double t_save = setup(*a);
  const EngineState s = round_trip(a->save_state());
  auto b = make_simulation(cfg, 99);  // another start: everything must come from the state
  b->load_state(s);
  expect_same_continuation(*a, *b, t_save, every, bin, t_end);
}

}  // namespace

TEST(EngineState, ResumeAfterProfileRegridWithPistonIsBitIdentical) {
  // Thermalize, start the piston, rebuild from the density profile: the shock scenario's
  // canonical point. Runs on past a clock rebase (16 tau1) and several re-sorts.
  check_resume(
      shock_like(),
      [](Simulation& s) {
        s.run_until(2.0);
        s.set_piston_speed(1.0);
        s.regrid_profile(0.5);
        return s.time();
      },
      0.4, 0.5, 19.0);
}

TEST(EngineState, ResumeFromARegridEventInsideRunUntilIsBitIdentical) {
  // Saved by a regrid event in the middle of run_until, after a clock rebase (16 tau1), with
  // the piston moving; the resumed run picks up the same regrid schedule.
  const Config cfg = shock_like();
  auto a = make_simulation(cfg, 7);
  a->run_until(1.0);
  a->set_piston_speed(1.0);
  Regrid ra(1.3, 0.3, 0.5);
  ra.save_after = 55;  // at t = 17.5
  SystemEvent* sa[] = {&ra};
  a->run_until(23.0, sa);
  ASSERT_TRUE(ra.saved.has_value());

  auto b = make_simulation(cfg, 1);
  b->load_state(*ra.saved);
  EXPECT_NEAR(b->time(), 17.5, 1e-9);
  Regrid rb(ra.saved_next, 0.3, 0.5);
  SystemEvent* sb[] = {&rb};
  b->run_until(23.0, sb);
  expect_same(*a, *b);
}

TEST(EngineState, ResumeWithUniformGridAndTcHistoryIsBitIdentical) {
  // Periodic box, uniform grid, the TC rule's per-disk last-collision times.
  check_resume(
      periodic_tc(),
      [](Simulation& s) {
        s.run_until(1.5);
        s.regrid_uniform();
        return s.time();
      },
      0.5, 0.0, 4.0);
}

TEST(EngineState, SaveRefusesAStateThatIsNotCanonical) {
  auto s = make_simulation(shock_like(), 3);
  EXPECT_NO_THROW(s->save_state());  // the constructor rebuilds the grid
  s->run_until(0.5);
  EXPECT_THROW(s->save_state(), std::logic_error);
  s->regrid_profile(0.5);
  EXPECT_NO_THROW(s->save_state());
  s->set_piston_speed(1.0);  // re-predicts from the rebuilt grid: still canonical
  EXPECT_NO_THROW(s->save_state());
}

TEST(EngineState, LoadRefusesAnotherSystem) {
  auto a = make_simulation(shock_like(), 3);
  const EngineState s = a->save_state();
  Config other = shock_like();
  other.set("system.n=1400");
  auto b = make_simulation(other, 3);
  EXPECT_THROW(b->load_state(s), std::runtime_error);
  EngineState bad = s;
  bad.orig[0] = bad.orig[1];  // not a permutation
  auto c = make_simulation(shock_like(), 3);
  EXPECT_THROW(c->load_state(bad), std::runtime_error);
}

namespace {

// The thermal cache's use of the engine (scenario/thermal_cache.hpp): a state saved between
// events (no rebuild since, so save_state() refuses it) and restored with
// load_state_for_rebuild() into a fresh Simulation; both then start the piston and rebuild,
// and must continue bit for bit alike.
void check_restore_before_rebuild(const Config& cfg, double t_save, double up, double bin,
                                  double every, double t_end) {
  auto a = make_simulation(cfg, 7);
  a->run_until(t_save);
  ASSERT_THROW(a->save_state(), std::logic_error) << "the test must save between rebuilds";
  const EngineState s = round_trip(a->save_state_for_rebuild());
  auto start = [&](Simulation& s) {
    s.set_piston_speed(up);
    if (bin > 0)
      s.regrid_profile(bin);
    else
      s.regrid_uniform();
  };
  start(*a);
  auto b = make_simulation(cfg, 99);  // another start: everything must come from the state
  b->load_state_for_rebuild(s);
  EXPECT_THROW(b->run_until(t_save + 1.0), std::logic_error) << "ran before the rebuild";
  EXPECT_THROW(b->save_state_for_rebuild(), std::logic_error);
  start(*b);
  expect_same_continuation(*a, *b, t_save, every, bin, t_end);
}

}  // namespace

TEST(EngineState, AStateSavedBetweenEventsContinuesExactlyAfterAPistonStartAndRebuild) {
  // The shock scenario's piston start after its thermalization, past a clock rebase (16 tau1).
  check_restore_before_rebuild(shock_like(), 17.3, 1.0, 0.5, 0.4, 20.0);
}

TEST(EngineState, AStateSavedBetweenEventsWithTcHistoryContinuesExactlyAfterARebuild) {
  check_restore_before_rebuild(periodic_tc(), 1.7, 0.0, 0.0, 0.5, 4.0);
}
