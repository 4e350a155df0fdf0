// CollapseGuard on constructed impact sequences: a burst of one disk's collisions inside the
// window throws (with where and when), the same count spread wider does not, the window scales
// with the mean free time, and many disks colliding at once are not a collapse.
#include "observe/cooling_collapse.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "observe/observer_list.hpp"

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
  CollapseGuard guard(4, 10, 0.01, 100.0);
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
  CollapseGuard guard(2, 10, 0.01);
  // 10000 collisions, each just over a window after the last: every one starts a new burst.
  for (int k = 0; k < 10000; ++k) guard.on_pair(impact(0.0101 * k, 0, 1));
  EXPECT_EQ(guard.max_burst_seen(), 1u);
  // Spaced 0.6 windows: at most two fall into one burst window.
  CollapseGuard tighter(2, 10, 0.01);
  for (int k = 0; k < 10000; ++k) tighter.on_pair(impact(0.006 * k, 0, 1));
  EXPECT_EQ(tighter.max_burst_seen(), 2u);
}

TEST(CollapseGuard, WindowFollowsTheMeanFreeTime) {
  CollapseGuard guard(2, 10, 1e-3);
  EXPECT_DOUBLE_EQ(guard.window(), 1e-3);  // mean free time 1 to start with
  guard.set_mean_free_time(0.25);
  EXPECT_DOUBLE_EQ(guard.window(), 2.5e-4);
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    guard.set_mean_free_time(bad);
    EXPECT_DOUBLE_EQ(guard.window(), 2.5e-4) << "ignored: " << bad;
  }
  // 11 collisions 3e-5 apart span 3e-4: inside a window of 1e-3, outside one of 2.5e-4.
  CollapseGuard wide(2, 10, 1e-3);
  EXPECT_THROW(for (int k = 0; k <= 10; ++k) wide.on_pair(impact(3e-5 * k, 0, 1)),
               InelasticCollapseError);
  for (int k = 0; k <= 10; ++k) guard.on_pair(impact(3e-5 * k, 0, 1));
  EXPECT_LE(guard.max_burst_seen(), 10u);
}

TEST(CollapseGuard, ManyDisksCollidingAtOnceAreNotACollapse) {
  // 100 disks in a ring of pairs (k, k+1): 1000 collisions inside one window, but each disk
  // takes part in only 20 of them (max_burst 30).
  CollapseGuard guard(100, 30, 1.0);
  for (int k = 0; k < 1000; ++k) guard.on_pair(impact(1e-4 * k, k % 100, (k + 1) % 100));
  EXPECT_EQ(guard.max_burst_seen(), 20u);
}

TEST(CollapseGuard, NamesItsPerDiskRecordsForTheEngineToPrefetch) {
  // The guard touches one record per disk at every impact; it names that table (one record per
  // disk, by the caller's index), and an observer list passes on the first table of its members.
  struct Counting : CollisionObserver {
    int impacts = 0;
    void on_pair(const PairImpact&) override { ++impacts; }
  } counting;
  CollapseGuard guard(100);
  const CollisionObserver::PerDisk t = guard.per_disk();
  ASSERT_NE(t.base, nullptr);
  EXPECT_GE(t.stride, sizeof(double));
  EXPECT_EQ(counting.per_disk().base, nullptr);
  const ObserverList list{&counting, &guard};
  EXPECT_EQ(list.per_disk().base, t.base);
  EXPECT_EQ(list.per_disk().stride, t.stride);
}
