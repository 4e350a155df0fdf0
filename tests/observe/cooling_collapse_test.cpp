// CollapseGuard on constructed impact sequences: a burst of one disk's collisions inside the
// window throws (with where and when), the same count spread wider does not, the window scales
// with the mean free time, many disks colliding at once are not a collapse, and the fixed
// window's table of open bursts counts exactly what a record per disk counts.
#include "observe/cooling_collapse.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <random>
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
  constexpr auto kFollows = CollapseGuard::Window::kFollowsMeanFreeTime;
  CollapseGuard guard(2, 10, 1e-3, 0.0, kFollows);
  EXPECT_DOUBLE_EQ(guard.window(), 1e-3);  // mean free time 1 to start with
  guard.set_mean_free_time(0.25);
  EXPECT_DOUBLE_EQ(guard.window(), 2.5e-4);
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    guard.set_mean_free_time(bad);
    EXPECT_DOUBLE_EQ(guard.window(), 2.5e-4) << "ignored: " << bad;
  }
  // 11 collisions 3e-5 apart span 3e-4: inside a window of 1e-3, outside one of 2.5e-4.
  CollapseGuard wide(2, 10, 1e-3, 0.0, kFollows);
  EXPECT_THROW(for (int k = 0; k <= 10; ++k) wide.on_pair(impact(3e-5 * k, 0, 1)),
               InelasticCollapseError);
  for (int k = 0; k <= 10; ++k) guard.on_pair(impact(3e-5 * k, 0, 1));
  EXPECT_LE(guard.max_burst_seen(), 10u);
  // A fixed window cannot follow: the bursts it dropped as closed might reopen under a wider one.
  CollapseGuard fixed(2, 10, 1e-3);
  EXPECT_THROW(fixed.set_mean_free_time(0.25), std::logic_error);
}

TEST(CollapseGuard, FixedWindowTableCountsWhatARecordPerDiskCounts) {
  // Random impacts, now and then after a pause of many windows that closes every burst. The table
  // of open bursts (Window::kFixed) must see the same largest burst as the per-disk records after
  // every impact, and throw at the same impact. Two gases: 20,000 disks, ~150 impacts per window
  // (hundreds of bursts open at once: the table must grow), with a hot trio colliding among
  // themselves a third of the time (bursts of tens; its disks 0, 8192 and 16384 share a place of
  // any table up to 8192 places, so two of them wait in the spill list); and 300 disks 64 apart,
  // ~20 impacts per window (~40 open bursts on 64 places once the table has 4096, so new bursts
  // keep meeting open ones in their places), with bursts of a few, where a low limit makes any
  // disk's burst the one that throws.
  constexpr double kWindow = 1e-3;
  constexpr std::int32_t kDisks = 20000;
  constexpr std::int32_t kTrio[3] = {0, 8192, 16384};
  struct Gas {
    std::int32_t pool, stride;
    double per_window;  // impacts
    bool trio;
  };
  const auto play = [&](const Gas& gas, std::uint32_t max_burst, std::uint32_t& max_dense,
                        std::uint32_t& max_table) -> int {  // the impact that threw, or -1
    CollapseGuard table(kDisks, max_burst, kWindow);
    CollapseGuard dense(kDisks, max_burst, kWindow, 0.0,
                        CollapseGuard::Window::kFollowsMeanFreeTime);  // window never changed
    std::mt19937_64 rng(7);
    std::uniform_int_distribution<std::int32_t> any(0, gas.pool - 1), trio(0, 2);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double t = 0.0;
    for (int k = 0; k < 200000; ++k) {
      t += u(rng) < 1e-3 ? 20 * kWindow : 2 * kWindow / gas.per_window * u(rng);
      std::int32_t i = any(rng), j = any(rng);
      if (i == j) j = (i + 1) % gas.pool;
      i *= gas.stride;
      j *= gas.stride;
      if (gas.trio && u(rng) < 1.0 / 3) {
        const int a = trio(rng);
        i = kTrio[a];
        j = kTrio[(a + 1 + trio(rng) % 2) % 3];
      }
      int threw = 0;
      try {
        dense.on_pair(impact(t, i, j));
      } catch (const InelasticCollapseError&) {
        threw |= 1;
      }
      try {
        table.on_pair(impact(t, i, j));
      } catch (const InelasticCollapseError&) {
        threw |= 2;
      }
      max_dense = dense.max_burst_seen();
      max_table = table.max_burst_seen();
      if (max_dense != max_table || threw == 1 || threw == 2) {
        ADD_FAILURE() << "impact " << k << " at t = " << t << ": largest burst " << max_table
                      << " (table) against " << max_dense << " (per disk), thrown " << threw;
        return k;
      }
      if (threw) return k;
    }
    return -1;
  };
  for (const Gas& gas : {Gas{kDisks, 1, 150, true}, Gas{300, 64, 20, false}}) {
    SCOPED_TRACE(testing::Message() << gas.pool << " disks " << gas.stride << " apart");
    std::uint32_t dense = 0, table = 0;
    EXPECT_EQ(play(gas, 1000000, dense, table), -1);
    EXPECT_EQ(table, dense);
    EXPECT_GT(dense, gas.trio ? 10u : 2u) << "bursts long enough to test anything";
    // Limits below the largest burst: both throw, at the same impact.
    for (std::uint32_t limit = 2; limit < dense; limit += gas.trio ? 8 : 1)
      EXPECT_GE(play(gas, limit, dense, table), 0) << "a burst of " << limit + 1 << " must throw";
  }
}

TEST(CollapseGuard, OpenBurstsSharingAPlaceAreAllKept) {
  // Disks 0, 1024 and 2048 share the first place of the fixed window's table (1,024 places):
  // the burst begun first holds it, the others wait in the spill list, and none is lost.
  CollapseGuard guard(4096, 10, 1.0);
  guard.on_pair(impact(0.0, 0, 1));     // disk 0 begins a burst: the shared place
  guard.on_pair(impact(0.6, 1024, 2));  // the place holds an open burst (0.6 < 1): spilled
  guard.on_pair(impact(0.7, 2048, 3));  // spilled too
  guard.on_pair(impact(0.9, 0, 4));     // disk 0: its second collision within the window
  EXPECT_EQ(guard.max_burst_seen(), 2u);
  guard.on_pair(impact(1.5, 1024, 5));   // 0.9 after its start: its second
  guard.on_pair(impact(1.6, 2048, 6));   // its second
  guard.on_pair(impact(1.65, 2048, 7));  // its third
  EXPECT_EQ(guard.max_burst_seen(), 3u);
  guard.on_pair(impact(1.7, 0, 8));  // 1.7 after disk 0's start: a new burst
  guard.on_pair(impact(1.8, 0, 9));
  guard.on_pair(impact(1.85, 0, 10));
  guard.on_pair(impact(1.9, 0, 11));  // the fourth of its new burst
  EXPECT_EQ(guard.max_burst_seen(), 4u);
}

TEST(CollapseGuard, FixedWindowWantsImpactsInTimeOrder) {
  CollapseGuard guard(4, 10, 0.01);
  guard.on_pair(impact(1.0, 0, 1));
  guard.on_pair(impact(1.0, 2, 3));  // the same time is in order
  EXPECT_THROW(guard.on_pair(impact(0.5, 0, 2)), std::logic_error);
}

TEST(CollapseGuard, ManyDisksCollidingAtOnceAreNotACollapse) {
  // 100 disks in a ring of pairs (k, k+1): 1000 collisions inside one window, but each disk
  // takes part in only 20 of them (max_burst 30).
  CollapseGuard guard(100, 30, 1.0);
  for (int k = 0; k < 1000; ++k) guard.on_pair(impact(1e-4 * k, k % 100, (k + 1) % 100));
  EXPECT_EQ(guard.max_burst_seen(), 20u);
}

TEST(CollapseGuard, NamesItsPerDiskRecordsForTheEngineToPrefetch) {
  // A guard whose window follows the mean free time touches one record per disk at every
  // impact; it names that table (one record per disk, by the caller's index), and an observer
  // list passes on the first table of its members. A fixed window's guard has no such table.
  struct Counting : CollisionObserver {
    int impacts = 0;
    void on_pair(const PairImpact&) override { ++impacts; }
  } counting;
  CollapseGuard guard(100, CollapseGuard::kDefaultMaxBurst, CollapseGuard::kDefaultWindowFraction,
                      0.0, CollapseGuard::Window::kFollowsMeanFreeTime);
  const CollisionObserver::PerDisk t = guard.per_disk();
  ASSERT_NE(t.base, nullptr);
  EXPECT_GE(t.stride, sizeof(double));
  EXPECT_EQ(counting.per_disk().base, nullptr);
  const ObserverList list{&counting, &guard};
  EXPECT_EQ(list.per_disk().base, t.base);
  EXPECT_EQ(list.per_disk().stride, t.stride);
  EXPECT_EQ(CollapseGuard(100).per_disk().base, nullptr);
}
