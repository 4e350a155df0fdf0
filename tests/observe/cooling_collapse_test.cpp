// CollapseGuard on constructed impact sequences: a burst of one disk's collisions inside the
// window throws (with where and when), the same count spread wider does not, the window scales
// with the mean free time, and many disks colliding at once are not a collapse.
#include "observe/cooling_collapse.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace hardshock;

namespace {

PairImpact impact(double t, std::int32_t i, std::int32_t j) {
  PairImpact p{};
  p.time = t;
  p.i = i;
  p.j = j;
  p.restitution = 0.9;
  return p;
}

}  // namespace

TEST(CollapseGuard, OneDiskExceedingTheBurstInsideTheWindowThrows) {
  // max_burst 10, window 0.01 tau (mean free time 1), times reported from the origin 100.
  CollapseGuard guard(10, 0.01, 100.0);
  guard.set_label("realization 3");
  for (int k = 0; k < 10; ++k) guard.on_pair(impact(100.0 + 1e-4 * k, 0, 1));
  EXPECT_EQ(guard.max_burst_seen(), 10u);  // exactly max_burst: still allowed
  try {
    guard.on_pair(impact(100.0 + 1e-3, 1, 0));
    FAIL() << "the 11th collision of disks 0 and 1 within 0.01 tau must throw";
  } catch (const InelasticCollapseError& e) {
    EXPECT_NEAR(e.time, 1e-3, 1e-12);
    EXPECT_EQ(e.i, 1);
    EXPECT_EQ(e.j, 0);
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_NE(
        what.find(
            "inelastic collapse detected at t = 0.001 tau1, x = 0, y = 0 lambda1, disks 1 and 0"),
        std::string::npos)
        << what;
    EXPECT_NE(what.find("realization 3"), std::string::npos) << what;
    EXPECT_NE(what.find("11 collisions"), std::string::npos) << what;
  }
}

TEST(CollapseGuard, TheSameCountSpreadWiderThanTheWindowNeverThrows) {
  CollapseGuard guard(10, 0.01);
  // 10000 collisions, each just over a window after the last: every one starts a new burst.
  for (int k = 0; k < 10000; ++k) guard.on_pair(impact(0.0101 * k, 0, 1));
  EXPECT_EQ(guard.max_burst_seen(), 1u);
  // Spaced 0.6 windows: at most two fall into one burst window.
  CollapseGuard tighter(10, 0.01);
  for (int k = 0; k < 10000; ++k) tighter.on_pair(impact(0.006 * k, 0, 1));
  EXPECT_EQ(tighter.max_burst_seen(), 2u);
}

TEST(CollapseGuard, WindowFollowsTheMeanFreeTime) {
  CollapseGuard guard(10, 1e-3);
  EXPECT_DOUBLE_EQ(guard.window(), 1e-3);  // mean free time 1 to start with
  guard.set_mean_free_time(0.25);
  EXPECT_DOUBLE_EQ(guard.window(), 2.5e-4);
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    guard.set_mean_free_time(bad);
    EXPECT_DOUBLE_EQ(guard.window(), 2.5e-4) << "ignored: " << bad;
  }
  // 11 collisions 3e-5 apart span 3e-4: inside a window of 1e-3, outside one of 2.5e-4.
  CollapseGuard wide(10, 1e-3);
  EXPECT_THROW(for (int k = 0; k <= 10; ++k) wide.on_pair(impact(3e-5 * k, 0, 1)),
               InelasticCollapseError);
  for (int k = 0; k <= 10; ++k) guard.on_pair(impact(3e-5 * k, 0, 1));
  EXPECT_LE(guard.max_burst_seen(), 10u);
}

TEST(CollapseGuard, ManyDisksCollidingAtOnceAreNotACollapse) {
  // 100 disks in a ring of pairs (k, k+1): 1000 collisions inside one window, but each disk
  // takes part in only 20 of them (max_burst 30).
  CollapseGuard guard(30, 1.0);
  for (int k = 0; k < 1000; ++k) guard.on_pair(impact(1e-4 * k, k % 100, (k + 1) % 100));
  EXPECT_EQ(guard.max_burst_seen(), 20u);
}

namespace {

// The guard's definition, written out over a dense per-disk array: a disk's collision extends its
// burst if it comes within the burst's window of the burst's first collision, else it begins a
// new one (with the window current then).
struct DenseGuard {
  struct Burst {
    double start = -std::numeric_limits<double>::infinity(), window = 0;
    std::uint32_t count = 0;
  };
  std::vector<Burst> burst;
  std::uint32_t max_seen = 0;
  explicit DenseGuard(std::size_t n) : burst(n) {}
  std::uint32_t count(std::int32_t disk, double t, double window) {
    Burst& b = burst[static_cast<std::size_t>(disk)];
    if (t - b.start <= b.window) {
      ++b.count;
    } else {
      b = {t, window, 1};
    }
    max_seen = std::max(max_seen, b.count);
    return b.count;
  }
};

}  // namespace

TEST(CollapseGuard, KeepsOnlyOpenBurstsAndCountsAsADenseArrayWould) {
  // Random impacts among 2,000 disks, 200 per window (so bursts of two and three happen), a pair
  // hammering away 30 times every 1,000 impacts (below max_burst), the mean free time widening
  // and shrinking on the way, and at the end a hammering that does not stop: after every impact the
  // sparse guard's largest burst equals the dense definition's, and both throw at the same impact.
  constexpr std::int32_t kDisks = 2000;
  constexpr std::uint32_t kMax = 40;
  constexpr int kImpacts = 100000;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<std::int32_t> pick(0, kDisks - 1);
    CollapseGuard guard(kMax, 1e-3);
    DenseGuard dense(kDisks);
    double t = 0, tau = 1;
    std::size_t most_open = 0;
    int threw_at = -1;
    for (int k = 0; threw_at < 0; ++k) {
      ASSERT_LT(k, kImpacts + 1000) << "seed " << seed << ": the final hammering never threw";
      if (k % 500 == 0) {
        // The window widens and shrinks by turns (a shrunk window leaves later bursts closing
        // before earlier ones).
        tau *= (k / 500) % 2 == 0 ? 3.0 : 1.0 / 2.5;
        guard.set_mean_free_time(tau);
      }
      const bool hammer = k % 1000 < 30 || k >= kImpacts;
      std::exponential_distribution<double> gap(200.0 / (1e-3 * tau));
      t += hammer ? 1e-7 : gap(rng);
      const std::int32_t i = hammer ? 7 : pick(rng);
      const std::int32_t j = hammer ? 11 + k % 3 : pick(rng);
      if (i == j) continue;
      const std::uint32_t ci = dense.count(i, t, 1e-3 * tau);
      const std::uint32_t cj = dense.count(j, t, 1e-3 * tau);
      const bool dense_throws = ci > kMax || cj > kMax;
      try {
        guard.on_pair(impact(t, i, j));
        ASSERT_FALSE(dense_throws) << "seed " << seed << ", impact " << k
                                   << ": the dense guard throws, the sparse one did not";
        ASSERT_EQ(guard.max_burst_seen(), dense.max_seen) << "seed " << seed << ", impact " << k;
      } catch (const InelasticCollapseError&) {
        ASSERT_TRUE(dense_throws) << "seed " << seed << ", impact " << k
                                  << ": the sparse guard threw, the dense one does not";
        threw_at = k;
      }
      most_open = std::max(most_open, guard.open_bursts());
    }
    EXPECT_GE(threw_at, kImpacts) << "seed " << seed;
    // About 400 bursts begin per window: the guard keeps hundreds, not every disk.
    EXPECT_LT(most_open, static_cast<std::size_t>(kDisks / 2)) << "seed " << seed;
  }
}

TEST(CollapseGuard, ABurstKeepsTheWindowItBeganWith) {
  CollapseGuard guard(10, 1e-3);
  guard.on_pair(impact(0.0, 0, 1));
  guard.set_mean_free_time(10.0);     // window 1e-2 from now on
  guard.on_pair(impact(5e-3, 0, 1));  // outside the burst's window of 1e-3: a new burst
  EXPECT_EQ(guard.max_burst_seen(), 1u);
  guard.on_pair(impact(1.4e-2, 0, 1));  // inside the new burst's 1e-2
  EXPECT_EQ(guard.max_burst_seen(), 2u);
}

TEST(CollapseGuard, ThousandsOfDisksInOneWindowAreAllKept) {
  // 5,000 disks each colliding twice inside one window: every burst is open at once.
  CollapseGuard guard(10, 1.0);
  for (int pass = 0; pass < 2; ++pass)
    for (int k = 0; k < 5000; k += 2) guard.on_pair(impact(1e-5 * (k + 5000 * pass), k, k + 1));
  EXPECT_EQ(guard.max_burst_seen(), 2u);
  EXPECT_EQ(guard.open_bursts(), 5000u);
  // Past the window they all close at the next impact.
  guard.on_pair(impact(10.0, 0, 1));
  EXPECT_EQ(guard.open_bursts(), 2u);
  EXPECT_EQ(guard.max_burst_seen(), 2u);
}
