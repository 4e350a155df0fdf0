#pragma once
// How far ahead the event loop prefetches, and the tuner that picks the depth on the run itself.
//
// Prefetching never changes a run: it only moves data towards the core, so the depth may depend
// on the machine. What pays depends on where the working set lives. A system inside the
// last-level cache loses time to the prefetch instructions and to the records they must read to
// find their addresses: at N = 32,400 the deep pipeline ran 25-35% slower than the near one
// (bench_engine, eta 0.012-0.4). A system in DRAM gains from it: at N = 10^6 it ran 70% faster. The
// crossover lies where the host's cache ends (between N = 1.5e5 and 2e5 disks at eta 0.1 on the
// 2026-12-23 host), and a VM may report that cache wrongly (the same host says 508 MiB of L3), so
// the engine measures instead: it times each depth on short slices of its own events, runs the
// fastest for an epoch, then tries again; the epoch doubles while the same depth keeps winning.
//
// One slice per depth is not enough on a shared host. With one slice of 2^14 events each, the
// same depth's slice took 2-3x as long from one round to the next in a 120,000-disk shock (the
// neighbours' load), against a 10-20% difference between light and deep; the tuner ran deep for
// 37% of the events, and the whole run took 1.10x as long as with light throughout (deep
// throughout: 1.18x; 2026-12-25). So a round is several passes over the depths, in alternating
// order (near, light, deep, then deep, light, near, ...: a steady drift of the host's speed favours
// none), and a depth's time is the median of its slices (one slice slowed by the host does not
// decide).
//
// The tuner is a pure state machine over event counts and the clock readings it is given (no
// clock of its own), so it is tested with made-up timings.
#include <algorithm>
#include <array>
#include <cstdint>

namespace hardshock {

/// Prefetch depth of the event loop.
enum class Prefetch : std::uint8_t {
  kNear = 0,   ///< the next event's records only
  kLight = 1,  ///< instead, a walk through the buckets ahead: the records and the cell record
               ///< of an event a few pops away, and the neighbour cells of the next event
  kDeep = 2,   ///< also the neighbour cells and the candidates of those events further ahead
  kAuto = 3,   ///< timed trials pick one of the three, over and over (the default)
};

class PrefetchTuner {
 public:
  static constexpr int kDepths = 3;  // kNear, kLight, kDeep: the ones tried
  /// Lengths of the tuner's spans, in events, and the passes of a round.
  struct Spans {
    std::uint64_t trial = std::uint64_t{1} << 13;      ///< one slice of a depth's trial
    int passes = 4;                                    ///< slices per depth in a round
    std::uint64_t min_epoch = std::uint64_t{1} << 20;  ///< the winner's run after a change
    std::uint64_t max_epoch = std::uint64_t{1} << 24;  ///< the longest, after repeated wins
  };

  PrefetchTuner() : PrefetchTuner(Spans{}) {}
  /// (passes is clamped to 1 .. 16.)
  explicit PrefetchTuner(const Spans& spans) : spans_(checked(spans)), epoch_(spans.min_epoch) {}

  /// The depth to run now, and for how many events.
  Prefetch depth() const { return in_trial() ? slice_depth(phase_) : winner_; }
  std::uint64_t span_events() const { return in_trial() ? spans_.trial : epoch_; }
  /// Completed rounds of trials, the last round's winner, and the epoch it runs for.
  std::uint64_t rounds() const { return rounds_; }
  Prefetch winner() const { return winner_; }
  std::uint64_t epoch() const { return epoch_; }
  const Spans& spans() const { return spans_; }
  /// Seconds each depth took over a slice of the last round (the median of its slices; 0
  /// before the first round ends).
  const std::array<double, kDepths>& trial_seconds() const { return seconds_; }
  /// The depth of slice s of a round: pass s / kDepths, forward in even passes, backward in
  /// odd ones.
  static Prefetch slice_depth(int s) {
    const int j = s % kDepths;
    return static_cast<Prefetch>((s / kDepths) % 2 == 0 ? j : kDepths - 1 - j);
  }

  /// The clock (seconds, any origin) as the event loop starts or continues, and as it stops:
  /// time between a pause and the next resume (system events, re-sorts, the caller's own work)
  /// is not counted in any span. A resume without a pause before it (a loop left by an
  /// exception) drops the time since the previous resume.
  void resume(double clock) {
    since_ = clock;
    running_ = true;
  }
  void pause(double clock) {
    if (running_) counted_ += clock - since_;
    running_ = false;
  }
  /// The current span's events are done (clock as for resume): its time is recorded and the
  /// next span begins.
  void end_span(double clock) {
    pause(clock);
    const double seconds = counted_;
    counted_ = 0.0;
    resume(clock);
    if (!in_trial()) {  // the epoch is over: try every depth again
      phase_ = 0;
      return;
    }
    const auto d = static_cast<std::size_t>(slice_depth(phase_));
    slices_[d][static_cast<std::size_t>(phase_ / kDepths)] = seconds;
    if (++phase_ < slices()) return;
    for (std::size_t k = 0; k < kDepths; ++k) seconds_[k] = median(slices_[k]);
    int best = 0;  // ties go to the shallower depth
    for (int k = 1; k < kDepths; ++k)
      if (seconds_[k] < seconds_[best]) best = k;
    const auto w = static_cast<Prefetch>(best);
    epoch_ =
        rounds_ > 0 && w == winner_ ? std::min(2 * epoch_, spans_.max_epoch) : spans_.min_epoch;
    winner_ = w;
    ++rounds_;
  }

 private:
  static constexpr int kMaxPasses = 16;
  int slices() const { return kDepths * spans_.passes; }
  bool in_trial() const { return phase_ < slices(); }
  // The median of the passes' slice times (the mean of the middle two for an even count).
  double median(std::array<double, kMaxPasses> t) const {
    const auto n = static_cast<std::size_t>(spans_.passes);
    std::sort(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(n));
    return n % 2 == 1 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
  }
  static Spans checked(Spans s) {
    s.passes = std::clamp(s.passes, 1, kMaxPasses);
    return s;
  }

  Spans spans_;
  int phase_ = 0;  // 0 .. slices() - 1: that slice of the trials; slices(): the winner's epoch
  Prefetch winner_ = Prefetch::kNear;
  std::uint64_t epoch_;
  std::uint64_t rounds_ = 0;
  std::array<double, kDepths> seconds_{};
  std::array<std::array<double, kMaxPasses>, kDepths> slices_{};  // this round's, by depth, pass
  bool running_ = false;
  double since_ = 0.0;    // clock at the last resume
  double counted_ = 0.0;  // seconds counted in the current span so far
};

}  // namespace hardshock
