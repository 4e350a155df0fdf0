// CalendarQueue (engine/event_queue.hpp), in each of its tier layouts, against a reference priority
// structure (std::set of (time, id) plus a map id -> time) under heavy random traffic: inserts,
// updates in both directions, kNever removals, remove(), pops, equal times, times spread over many
// calendar windows (so the overflow list and the width re-tuning are exercised), and clock rebasing
// with shift(). Times are engine-clock tau1.
#include "engine/event_queue.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

using hardshock::CalendarQueue;

namespace {

constexpr double kNever = CalendarQueue::kNever;

class Reference {
 public:
  void set(std::int32_t id, double t) {
    erase(id);
    if (t == kNever) return;
    time_[id] = t;
    order_.insert({t, id});
  }
  void erase(std::int32_t id) {
    auto it = time_.find(id);
    if (it == time_.end()) return;
    order_.erase({it->second, id});
    time_.erase(it);
  }
  bool empty() const { return order_.empty(); }
  std::size_t size() const { return order_.size(); }
  double min_time() const { return order_.empty() ? kNever : order_.begin()->first; }
  double time(std::int32_t id) const {
    auto it = time_.find(id);
    return it == time_.end() ? kNever : it->second;
  }
  bool contains(std::int32_t id) const { return time_.count(id) != 0; }
  void shift(double dt) {
    std::map<std::int32_t, double> old;
    old.swap(time_);
    order_.clear();
    for (const auto& [id, t] : old) set(id, t - dt);
  }
  const std::map<std::int32_t, double>& all() const { return time_; }
  /// The id of the smallest (time, id): the one the engine's order pops first.
  std::int32_t first_id() const { return order_.empty() ? -1 : order_.begin()->second; }
  void permute(const std::vector<std::int32_t>& new_of_old) {
    std::map<std::int32_t, double> old;
    old.swap(time_);
    order_.clear();
    for (const auto& [id, t] : old) set(new_of_old[id], t);
  }

 private:
  std::map<std::int32_t, double> time_;
  std::set<std::pair<double, std::int32_t>> order_;
};

// top() must name an id whose key is the smallest queued key (ties: any of them).
::testing::AssertionResult top_matches(CalendarQueue& q, const Reference& ref) {
  if (q.size() != ref.size())
    return ::testing::AssertionFailure() << "size " << q.size() << " vs reference " << ref.size();
  const std::int32_t id = q.top();
  if (ref.empty()) {
    if (id != -1) return ::testing::AssertionFailure() << "empty reference but top() = " << id;
    return ::testing::AssertionSuccess();
  }
  if (id < 0) return ::testing::AssertionFailure() << "top() = -1 with " << ref.size() << " queued";
  if (!ref.contains(id))
    return ::testing::AssertionFailure() << "top() = " << id << " which is not queued";
  if (q.time(id) != ref.time(id))
    return ::testing::AssertionFailure()
           << "time(" << id << ") = " << q.time(id) << " vs reference " << ref.time(id);
  if (ref.time(id) != ref.min_time())
    return ::testing::AssertionFailure() << "top() = " << id << " at t = " << ref.time(id)
                                         << " but the smallest key is " << ref.min_time();
  return ::testing::AssertionSuccess();
}

// A time drawn from a mixture that hits every path of the calendar: the current bucket, the
// buckets ahead, far beyond the window (overflow), exact ties with queued keys, and the past.
double draw_time(std::mt19937_64& rng, double clock, double window, const Reference& ref) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = u(rng);
  if (r < 0.35) return clock + window * 0.01 * u(rng);               // near: current block
  if (r < 0.60) return clock + window * u(rng);                      // within the window
  if (r < 0.80) return clock + window * std::pow(10.0, 3 * u(rng));  // up to 1000 windows ahead
  if (r < 0.92 && !ref.empty()) {                                    // an exact tie
    auto it = ref.all().begin();
    std::advance(it, std::uniform_int_distribution<std::size_t>(0, ref.size() - 1)(rng));
    return it->second;
  }
  if (r < 0.96) return clock;             // equal to "now"
  return clock - window * 0.05 * u(rng);  // slightly in the past
}

// Pops every event, at most `limit` of them (a queue that pops an event twice must not loop
// forever): (time, id) in pop order.
std::vector<std::pair<double, std::int32_t>> pop_all(CalendarQueue& q, std::size_t limit) {
  std::vector<std::pair<double, std::int32_t>> popped;
  while (q.top() >= 0 && popped.size() < limit) {
    const std::int32_t id = q.top();
    popped.push_back({q.time(id), id});
    q.update(id, kNever);
  }
  return popped;
}

// Every test runs with the queue's own tiers (kAutoSpans: lists throughout for these sizes),
// with one bucket per span (every event beyond the current bucket waits in the far tier) and
// with spans of 8 buckets.
class Queue : public ::testing::TestWithParam<int> {};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Spans, Queue, ::testing::Values(CalendarQueue::kAutoSpans, 0, 3),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return p.param == CalendarQueue::kAutoSpans
                                      ? std::string("auto")
                                      : "log2_" + std::to_string(p.param);
                         });

TEST_P(Queue, EmptyQueue) {
  CalendarQueue q;
  q.reset(10, 0.0, 1.0, GetParam());
  EXPECT_EQ(q.size(), 0u);
  EXPECT_EQ(q.top(), -1);
  EXPECT_EQ(q.top_time(), kNever);
  q.update(3, 2.0);
  EXPECT_EQ(q.top(), 3);
  q.update(3, kNever);
  EXPECT_EQ(q.top(), -1);
  EXPECT_EQ(q.size(), 0u);
  q.update(4, kNever);  // removing an id that is not queued is a no-op
  EXPECT_EQ(q.size(), 0u);
}

TEST_P(Queue, DrainsInNonDecreasingOrder) {
  std::mt19937_64 rng(1);
  const std::int32_t n = 5000;
  CalendarQueue q;
  q.reset(n, 0.0, 1e-3, GetParam());
  std::vector<double> keys(n);
  for (std::int32_t i = 0; i < n; ++i) {
    // Log-uniform over eight decades: a few buckets hold many keys, most windows are empty.
    keys[i] = std::pow(10.0, std::uniform_real_distribution<double>(-4, 4)(rng));
    if (i % 7 == 0) keys[i] = keys[i / 2];  // ties
    q.update(i, keys[i]);
  }
  std::vector<double> sorted = keys;
  std::sort(sorted.begin(), sorted.end());
  std::vector<char> seen(n, 0);
  for (std::int32_t k = 0; k < n; ++k) {
    const std::int32_t id = q.top();
    ASSERT_GE(id, 0) << "pop " << k;
    ASSERT_FALSE(seen[id]) << "id " << id << " popped twice";
    seen[id] = 1;
    ASSERT_EQ(q.time(id), sorted[k]) << "pop " << k;
    q.update(id, kNever);
  }
  EXPECT_EQ(q.top(), -1);
}

TEST_P(Queue, AllKeysEqual) {
  const std::int32_t n = 1000;
  CalendarQueue q;
  q.reset(n, 0.0, 0.5, GetParam());
  for (std::int32_t i = 0; i < n; ++i) q.update(i, 3.25);
  std::set<std::int32_t> ids;
  while (q.size() > 0) {
    const std::int32_t id = q.top();
    ASSERT_EQ(q.time(id), 3.25);
    ASSERT_TRUE(ids.insert(id).second) << "id " << id << " popped twice";
    q.update(id, kNever);
  }
  EXPECT_EQ(ids.size(), static_cast<std::size_t>(n));
}

TEST_P(Queue, KeysBeforeTheWindowStartAndAtBucketEdges) {
  CalendarQueue q;
  const double w = 0.1;
  q.reset(64, 10.0, w, GetParam());
  Reference ref;
  // Exactly on bucket edges, and before t0.
  for (std::int32_t i = 0; i < 32; ++i) {
    const double t = 10.0 + (i - 8) * w;
    q.update(i, t);
    ref.set(i, t);
  }
  for (std::int32_t i = 32; i < 64; ++i) {
    const double t = std::nextafter(10.0 + (i - 40) * w, -1.0);
    q.update(i, t);
    ref.set(i, t);
  }
  while (!ref.empty()) {
    ASSERT_TRUE(top_matches(q, ref));
    const std::int32_t id = q.top();
    q.update(id, kNever);
    ref.erase(id);
  }
  EXPECT_TRUE(top_matches(q, ref));
}

// The central test: a long random mix of every operation except remove() (see below), compared
// after every step with the reference.
TEST_P(Queue, RandomTrafficWithShiftMatchesReference) {
  for (std::uint64_t seed : {2u, 3u, 4u}) {
    std::mt19937_64 rng(seed);
    const std::int32_t n = 3000;
    CalendarQueue q;
    // Deliberately mis-sized initial width: the queue must re-tune itself.
    const double width = seed == 2 ? 1e-4 : seed == 3 ? 1.0 : 0.01;
    q.reset(n, 0.0, width, GetParam());
    Reference ref;
    double clock = 0.0;
    const double window = 5.0;  // the scale of the time draws
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::uniform_int_distribution<std::int32_t> pick(0, n - 1);
    int shifts = 0;
    std::size_t most_far = 0;
    for (int step = 0; step < 300000; ++step) {
      if (step % 1000 == 0) most_far = std::max(most_far, q.far_entries());
      const double r = u(rng);
      if (r < 0.45) {
        const std::int32_t id = pick(rng);
        const double t = draw_time(rng, clock, window, ref);
        q.update(id, t);
        ref.set(id, t);
      } else if (r < 0.55) {
        const std::int32_t id = pick(rng);
        q.update(id, kNever);
        ref.erase(id);
      } else if (r < 0.9995) {
        // Pop: the event at the top is executed, its id gets a later key (or none), as the
        // engine does. The clock follows the popped time.
        const std::int32_t id = q.top();
        if (id >= 0) {
          clock = std::max(clock, q.time(id));
          const double t = u(rng) < 0.1 ? kNever : draw_time(rng, clock, window, ref);
          q.update(id, t);
          ref.set(id, t);
        }
      } else {
        // Rebase the clock: every key moves by -dt, the order is kept.
        const double dt = clock * u(rng);
        q.shift(dt);
        ref.shift(dt);
        clock -= dt;
        ++shifts;
      }
      ASSERT_TRUE(top_matches(q, ref)) << "seed " << seed << " step " << step;
    }
    EXPECT_GT(shifts, 50);
    if (GetParam() != CalendarQueue::kAutoSpans)
      EXPECT_GT(most_far, 100u) << "the far tier was not exercised";
    else
      EXPECT_EQ(most_far, 0u) << n << " ids: below kFarTierMinIds there is no far tier";
    // Every key is still where the reference says.
    for (std::int32_t id = 0; id < n; ++id) ASSERT_EQ(q.time(id), ref.time(id)) << "id " << id;
    // Drain.
    while (!ref.empty()) {
      ASSERT_TRUE(top_matches(q, ref));
      const std::int32_t id = q.top();
      q.update(id, kNever);
      ref.erase(id);
    }
    EXPECT_EQ(q.top(), -1);
  }
}

TEST_P(Queue, PopsInTimeThenIdOrderThroughPermutesAndShifts) {
  // The engine's determinism needs more than "a smallest key": equal keys pop in id order, and
  // a relabelling of the ids (the engine's spatial re-sort) or a clock rebase keeps that order.
  // Ties are frequent here (keys on a coarse grid of times).
  for (std::uint64_t seed : {7u, 8u}) {
    std::mt19937_64 rng(seed);
    const std::int32_t n = 1500;
    CalendarQueue q;
    q.reset(n, 0.0, seed == 7 ? 1e-3 : 0.3, GetParam());
    Reference ref;
    double clock = 0.0;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::uniform_int_distribution<std::int32_t> pick(0, n - 1);
    auto key = [&] {  // on a grid of 1/64: many exact ties, some far ahead (overflow)
      const double ahead = u(rng) < 0.1 ? 200.0 * u(rng) : 4.0 * u(rng);
      return std::floor((clock + ahead) * 64.0) / 64.0;
    };
    std::vector<std::int32_t> perm(n);
    int permutes = 0;
    for (int step = 0; step < 200000; ++step) {
      const double r = u(rng);
      if (r < 0.3) {
        const std::int32_t id = pick(rng);
        const double t = u(rng) < 0.05 ? kNever : key();
        q.update(id, t);
        ref.set(id, t);
      } else if (r < 0.9990) {
        const std::int32_t id = q.top();
        ASSERT_EQ(id, ref.first_id()) << "seed " << seed << " step " << step;
        if (id >= 0) {
          clock = std::max(clock, q.time(id));
          const double t = key();
          q.update(id, t);
          ref.set(id, t);
        }
      } else if (r < 0.9996) {
        for (std::int32_t k = 0; k < n; ++k) perm[k] = k;
        std::shuffle(perm.begin(), perm.end(), rng);
        q.permute(perm);
        ref.permute(perm);
        ++permutes;
      } else {
        const double dt = std::floor(clock * u(rng));  // whole tau1: the key grid is kept
        q.shift(dt);
        ref.shift(dt);
        clock -= dt;
      }
      ASSERT_EQ(q.size(), ref.size()) << "seed " << seed << " step " << step;
    }
    EXPECT_GT(permutes, 20);
    while (!ref.empty()) {
      const std::int32_t id = q.top();
      ASSERT_EQ(id, ref.first_id());
      q.update(id, kNever);
      ref.erase(id);
    }
    EXPECT_EQ(q.top(), -1);
  }
}

TEST_P(Queue, RandomTrafficWithRemoveMatchesReference) {
  std::mt19937_64 rng(5);
  const std::int32_t n = 2000;
  CalendarQueue q;
  q.reset(n, 0.0, 0.01, GetParam());
  Reference ref;
  double clock = 0.0;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<std::int32_t> pick(0, n - 1);
  for (int step = 0; step < 200000; ++step) {
    const double r = u(rng);
    if (r < 0.45) {
      const std::int32_t id = pick(rng);
      const double t = draw_time(rng, clock, 2.0, ref);
      q.update(id, t);
      ref.set(id, t);
    } else if (r < 0.6) {
      const std::int32_t id = pick(rng);
      q.remove(id);
      ref.erase(id);
    } else {
      const std::int32_t id = q.top();
      if (id >= 0) {
        clock = std::max(clock, q.time(id));
        q.remove(id);
        ref.erase(id);
      }
    }
    ASSERT_TRUE(top_matches(q, ref)) << "step " << step;
  }
}

TEST_P(Queue, EventRateChangingByDecadesStaysOrdered) {
  // A gas that heats and cools: the spacing of new events changes by 1e6 up and down, so the
  // bucket width must re-tune over many windows without ever misordering.
  std::mt19937_64 rng(6);
  const std::int32_t n = 1000;
  CalendarQueue q;
  q.reset(n, 0.0, 1e-3, GetParam());
  Reference ref;
  std::exponential_distribution<double> ex(1.0);
  for (std::int32_t i = 0; i < n; ++i) {
    const double t = ex(rng);
    q.update(i, t);
    ref.set(i, t);
  }
  double clock = 0.0;
  for (int step = 0; step < 400000; ++step) {
    const double phase = std::sin(step * 2e-5);  // slow cycle over the run
    const double mean_dt = std::pow(10.0, 3.0 * phase);
    const std::int32_t id = q.top();
    ASSERT_TRUE(top_matches(q, ref)) << "step " << step;
    clock = q.time(id);
    const double t = clock + mean_dt * ex(rng);
    q.update(id, t);
    ref.set(id, t);
  }
  const double w = q.bucket_width();
  EXPECT_GT(w, 0.0);
  EXPECT_TRUE(std::isfinite(w));
}

TEST_P(Queue, ShiftKeepsKeysAndOrder) {
  std::mt19937_64 rng(8);
  const std::int32_t n = 500;
  CalendarQueue q;
  q.reset(n, 0.0, 0.05, GetParam());
  Reference ref;
  for (std::int32_t i = 0; i < n; ++i) {
    if (i % 5 == 0) continue;  // some ids never queued
    const double t = 100.0 + 50.0 * std::uniform_real_distribution<double>(0, 1)(rng);
    q.update(i, t);
    ref.set(i, t);
  }
  // Advance into the calendar a bit first, so the shift happens mid-window.
  for (int k = 0; k < 100; ++k) {
    const std::int32_t id = q.top();
    const double t = q.time(id) + 10.0;
    q.update(id, t);
    ref.set(id, t);
  }
  q.shift(64.0);
  ref.shift(64.0);
  for (std::int32_t id = 0; id < n; ++id) ASSERT_EQ(q.time(id), ref.time(id)) << "id " << id;
  EXPECT_EQ(q.size(), ref.size());
  while (!ref.empty()) {
    ASSERT_TRUE(top_matches(q, ref));
    const std::int32_t id = q.top();
    q.update(id, kNever);
    ref.erase(id);
  }
}

// remove(id) and then a clock rebase: the removed id must stay removed. (Found failing: remove()
// leaves time_[id] at the old key and shift() re-inserts every id whose key is finite.)
TEST_P(Queue, RemovedIdStaysRemovedAcrossShift) {
  CalendarQueue q;
  q.reset(8, 0.0, 0.1, GetParam());
  q.update(0, 1.0);
  q.update(1, 2.0);
  q.update(2, 3.0);
  q.remove(1);
  ASSERT_EQ(q.size(), 2u);
  q.shift(0.5);
  EXPECT_EQ(q.size(), 2u) << "shift() resurrected a removed id";
  std::vector<std::int32_t> order;
  for (const auto& [t, id] : pop_all(q, 8)) order.push_back(id);
  EXPECT_EQ(order, (std::vector<std::int32_t>{0, 2}));
}

// A far entry left behind stays dead, also when its disk's event comes back to the very same
// time in the same span (two entries then match the node: the first links it), so the
// event pops once.
TEST_P(Queue, AnEventMovedAwayAndBackToTheSameTimePopsOnce) {
  CalendarQueue q;
  q.reset(16, 0.0, 1.0, GetParam());
  q.update(1, 5.5);
  q.update(1, 9.5);
  q.update(1, 5.5);
  q.update(2, 6.25);
  q.update(1, 5.5);  // the same time again, with no move in between
  const std::vector<std::pair<double, std::int32_t>> popped = pop_all(q, 3);
  ASSERT_LE(popped.size(), 2u) << "id " << popped.back().second << " popped again at "
                               << popped.back().first;
  const std::vector<std::pair<double, std::int32_t>> want = {{5.5, 1}, {6.25, 2}};
  EXPECT_EQ(popped, want);
  EXPECT_EQ(q.size(), 0u);
}
