// PrefetchTuner (engine/prefetch_tuner.hpp): the state machine that picks the event loop's
// prefetch depth, driven here by made-up clock readings (the tuner has no clock of its own).
#include "engine/prefetch_tuner.hpp"

#include <gtest/gtest.h>

using namespace hardshock;

namespace {

constexpr PrefetchTuner::Spans kSpans{.trial = 10, .passes = 4, .min_epoch = 100, .max_epoch = 400};
constexpr int kSlices = PrefetchTuner::kDepths * kSpans.passes;
// The order of the slices of a round: forward, backward, forward, backward.
constexpr int kOrder[kSlices] = {0, 1, 2, 2, 1, 0, 0, 1, 2, 2, 1, 0};

// Runs one round of trials in which every slice of depth k takes seconds[k]; the clock advances
// by that much.
void trial_round(PrefetchTuner& t, double& clock, const double (&seconds)[3]) {
  for (int s = 0; s < kSlices; ++s) {
    ASSERT_EQ(t.depth(), static_cast<Prefetch>(kOrder[s])) << "slice " << s;
    ASSERT_EQ(t.span_events(), kSpans.trial);
    clock += seconds[kOrder[s]];
    t.end_span(clock);
  }
}

}  // namespace

TEST(PrefetchTuner, TriesEveryDepthThenRunsTheFastestForAnEpoch) {
  PrefetchTuner t(kSpans);
  double clock = 100.0;
  t.resume(clock);
  trial_round(t, clock, {3.0, 1.0, 2.0});
  EXPECT_EQ(t.rounds(), 1u);
  EXPECT_EQ(t.depth(), Prefetch::kLight);
  EXPECT_EQ(t.winner(), Prefetch::kLight);
  EXPECT_EQ(t.span_events(), kSpans.min_epoch);
  EXPECT_DOUBLE_EQ(t.trial_seconds()[0], 3.0);
  EXPECT_DOUBLE_EQ(t.trial_seconds()[1], 1.0);
  EXPECT_DOUBLE_EQ(t.trial_seconds()[2], 2.0);
  clock += 50.0;  // the epoch
  t.end_span(clock);
  EXPECT_EQ(t.depth(), Prefetch::kNear) << "after the epoch the trials start again";
}

TEST(PrefetchTuner, TheEpochDoublesWhileTheSameDepthWinsAndResetsWhenAnotherDoes) {
  PrefetchTuner t(kSpans);
  double clock = 0.0;
  t.resume(clock);
  const std::uint64_t expected[] = {100, 200, 400, 400};
  for (const std::uint64_t epoch : expected) {
    trial_round(t, clock, {2.0, 2.0, 1.0});
    EXPECT_EQ(t.depth(), Prefetch::kDeep);
    EXPECT_EQ(t.span_events(), epoch);
    clock += 1.0;
    t.end_span(clock);
  }
  trial_round(t, clock, {1.0, 2.0, 3.0});
  EXPECT_EQ(t.depth(), Prefetch::kNear);
  EXPECT_EQ(t.span_events(), kSpans.min_epoch) << "a new winner starts from the shortest epoch";
}

TEST(PrefetchTuner, TimePausedIsNotCounted) {
  // One pass: a round is one slice of each depth, and the times are those slices'.
  PrefetchTuner t({.trial = 10, .passes = 1, .min_epoch = 100, .max_epoch = 400});
  t.resume(0.0);
  // Depth near: 1 s of events, 100 s paused (a system event), 1 s more: 2 s counted.
  t.pause(1.0);
  t.resume(101.0);
  t.end_span(102.0);
  // Light: paused at its end, resumed later; the span ends while paused.
  t.pause(105.0);
  t.end_span(200.0);
  // Deep: the span started at 200 (end_span resumes); a second resume without a pause (a loop
  // left by an exception) drops the time before it.
  ASSERT_EQ(t.depth(), Prefetch::kDeep);
  t.resume(250.0);
  t.end_span(250.5);
  EXPECT_EQ(t.rounds(), 1u);
  EXPECT_DOUBLE_EQ(t.trial_seconds()[0], 2.0);
  EXPECT_DOUBLE_EQ(t.trial_seconds()[1], 3.0);
  EXPECT_DOUBLE_EQ(t.trial_seconds()[2], 0.5);
  EXPECT_EQ(t.depth(), Prefetch::kDeep);
}

TEST(PrefetchTuner, TiesGoToTheShallowerDepth) {
  PrefetchTuner t(kSpans);
  double clock = 0.0;
  t.resume(clock);
  trial_round(t, clock, {1.0, 1.0, 1.0});
  EXPECT_EQ(t.depth(), Prefetch::kNear);
}

// A host slowed by its neighbours for one slice must not decide: the depth's time is the
// median of its slices. Here deep is the fastest in three passes of four and its slice in the
// second pass took 10x as long; near and light are the same throughout.
TEST(PrefetchTuner, OneSlowSliceDoesNotDecide) {
  PrefetchTuner t(kSpans);
  double clock = 0.0;
  t.resume(clock);
  int deep_slices = 0;
  for (int s = 0; s < kSlices; ++s) {
    ASSERT_EQ(t.depth(), static_cast<Prefetch>(kOrder[s])) << "slice " << s;
    double seconds = kOrder[s] == 2 ? 1.0 : 1.5;
    if (kOrder[s] == 2 && deep_slices++ == 1) seconds = 10.0;
    clock += seconds;
    t.end_span(clock);
  }
  EXPECT_EQ(t.winner(), Prefetch::kDeep)
      << "deep's median " << t.trial_seconds()[2] << " s against light's " << t.trial_seconds()[1];
  EXPECT_DOUBLE_EQ(t.trial_seconds()[2], 1.0);
  EXPECT_DOUBLE_EQ(t.trial_seconds()[1], 1.5);
}

// A host that speeds up steadily during a round must favour no depth: with every depth equally
// fast, the slices alternate their order so that each depth's median sees the same host, and the
// tie goes to near. (Run in one fixed order, the depth tried last would win.)
TEST(PrefetchTuner, ASteadyDriftOfTheHostFavoursNoDepth) {
  PrefetchTuner t(kSpans);
  double clock = 0.0;
  t.resume(clock);
  for (int s = 0; s < kSlices; ++s) {
    ASSERT_EQ(t.depth(), static_cast<Prefetch>(kOrder[s])) << "slice " << s;
    clock += 2.0 - 0.125 * s;  // each slice a little faster than the one before
    t.end_span(clock);
  }
  EXPECT_EQ(t.winner(), Prefetch::kNear)
      << "medians: near " << t.trial_seconds()[0] << " s, light " << t.trial_seconds()[1]
      << " s, deep " << t.trial_seconds()[2] << " s";
  EXPECT_DOUBLE_EQ(t.trial_seconds()[0], t.trial_seconds()[2]);
}
