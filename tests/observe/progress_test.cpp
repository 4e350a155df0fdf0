// The progress line's collision rate (observe/progress.hpp), on a fake wall clock: the collisions
// since the line's previous print over the wall time since then, counted across a restart of the
// engine's counters (the end of the thermalization), where a count since the start of the run read
// ~0.
#include "observe/progress.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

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

// A wall clock that advances 1 ms each time it is read: the progress line reads it once per
// check, so the rate it prints is the collisions of its last stretch over a known time.
double fake_seconds = 0;
double fake_clock() {
  return fake_seconds += 1e-3;
}

// Reads the collision counter at the progress line's check times (same time, same state).
struct CounterRecorder : SystemEvent {
  double next = 5.0, every = 5.0;
  std::vector<std::uint64_t> seen;
  double next_time() const override { return next; }
  void execute(Simulation& sim) override {
    seen.push_back(sim.counters().collisions);
    next += every;
  }
};

TEST(ProgressLine, AfterTheCountersRestartTheRateIsOfTheCollisionsSinceThePreviousPrint) {
  // Checks (and, with no gap, prints) every 5 tau1 to t = 45, the counters restarted at 35.5 (as
  // thermalize() does). The last line (t = 45) reports the collisions of 40-45 over the 1 ms the
  // clock advanced between its checks; the collisions since the restart over the clock's time
  // since the start (the old rate) are about a tenth of that.
  const SystemGeometry g = make_geometry(2000, 0.1, 1.0);
  Rng rng(11);
  const Boundaries box{.lx = g.lx, .ly = g.ly, .periodic_x = true, .periodic_y = true};
  Simulation sim(lattice_start(g, rng), g.diameter, box, ElasticRule{});
  ProgressBoard& board = ProgressBoard::instance();
  board.start(1);
  board.set_lines_gap(0.0);
  ProgressLine line(ProgressMode::Lines, 0.0, 100.0, 5.0, "", fake_clock);
  CounterRecorder rec;
  SystemEvent* sys[] = {&line, &rec};
  testing::internal::CaptureStderr();
  sim.run_until(35.5, sys);
  sim.reset_counters();
  sim.run_until(45.5, sys);
  const std::string err = testing::internal::GetCapturedStderr();
  board.set_lines_gap(30.0);
  const auto last = err.rfind("hardshock progress: ");
  ASSERT_NE(last, std::string::npos) << err;
  const std::string tail = err.substr(last);
  ASSERT_NE(tail.find("t = 45.000"), std::string::npos) << tail;
  ASSERT_EQ(rec.seen.size(), 9u);
  const double expected = static_cast<double>(rec.seen[8] - rec.seen[7]) / 1e-3;
  // Printed in M collisions/s to two decimals: 0.005e6 of rounding.
  EXPECT_NEAR(printed_rate(tail), expected, 0.005e6)
      << "the " << rec.seen[8] - rec.seen[7]
      << " collisions of t = 40-45 over 1 ms; line: " << tail;
}

}  // namespace
}  // namespace hardshock
