// The progress line's collision rate (observe/progress.hpp): the collisions since the line's
// previous print over the wall time since then, counted across a restart of the engine's
// counters (the end of the thermalization), where a count since the start of the run read ~0.
#include "observe/progress.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "engine/lattice_start.hpp"
#include "physics/collision_rules.hpp"
#include "physics/initial_state.hpp"

namespace hardshock {
namespace {

TEST(CollisionTally, CountsFromTheFirstReadingAcrossRestarts) {
  CollisionTally t;
  t.read(5'000);  // a resumed run's counters: the baseline, not counted
  EXPECT_EQ(t.total, 0u);
  t.read(5'300);
  t.read(9'000);
  EXPECT_EQ(t.total, 4'000u);
  t.read(120);  // the counters restarted: all 120 are new
  t.read(700);
  EXPECT_EQ(t.total, 4'700u) << "a restart of the counters lost or double-counted collisions";
}

double printed_rate(const std::string& line) {
  const auto at = line.find(" done, ");
  double rate = -1;
  if (at == std::string::npos || std::sscanf(line.c_str() + at + 7, "%lf", &rate) != 1) return -1;
  return rate * 1e6;
}

TEST(ProgressLine, AfterTheCountersRestartTheRateIsOfTheCollisionsSinceThePreviousPrint) {
  // Checks (and, with no gap, prints) every 5 tau1. A first stretch to t = 20.5, then a bracket
  // of wall time around t = 20.5-45.5 with a counter restart at 35.5 (as thermalize() does): the
  // last line (t = 45, covering 40-45) reports the rate r of that stretch, at least the bracket's
  // collisions since the restart over the bracket's wall time (about 0.4 r); a preemption of
  // more than the last stretch's own time would be needed to push it below. A rate of the
  // collisions since the restart over the whole run's wall time is about 0.2 r, below the bound.
  const SystemGeometry g = make_geometry(20000, 0.1, 1.0);
  Rng rng(11);
  Boundaries box;
  box.lx = g.lx;
  box.ly = g.ly;
  box.periodic_x = box.periodic_y = true;
  Simulation sim(lattice_start(g, rng), g.diameter, box, ElasticRule{});
  ProgressBoard& board = ProgressBoard::instance();
  board.start(1);
  board.set_lines_gap(0.0);
  ProgressLine line(ProgressMode::Lines, 0.0, 100.0, 5.0, "");
  SystemEvent* sys[] = {&line};
  testing::internal::CaptureStderr();
  sim.run_until(20.5, sys);
  const auto t0 = std::chrono::steady_clock::now();
  sim.run_until(35.5, sys);
  sim.reset_counters();
  sim.run_until(45.5, sys);
  const double bracket =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string err = testing::internal::GetCapturedStderr();
  board.set_lines_gap(30.0);
  const auto last = err.rfind("hardshock progress: ");
  ASSERT_NE(last, std::string::npos) << err;
  const std::string tail = err.substr(last);
  ASSERT_NE(tail.find("t = 45.000"), std::string::npos) << tail;
  const double rate = printed_rate(tail);
  const double bound = static_cast<double>(sim.counters().collisions) / bracket;
  // Printed in M collisions/s to two decimals: 0.005e6 of rounding.
  EXPECT_GE(rate, bound - 0.005e6) << "printed " << rate << " collisions/s; the "
                                   << sim.counters().collisions << " collisions since the "
                                   << "restart took at most " << bracket << " s, a rate of at "
                                   << "least " << bound << "; line: " << tail;
}

}  // namespace
}  // namespace hardshock
