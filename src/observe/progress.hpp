#pragma once
// Progress on stderr while a run goes (simulated time, realizations done, collisions/s since the
// line's previous print, ETA):
//   ProgressMode::Terminal  one line rewritten in place (\r), at most twice a second;
//   ProgressMode::Lines     a plain line every 30 s, the first after 30 s (batch jobs: Slurm,
//                           nohup, CI logs; `--progress=lines:S` every S seconds);
//   ProgressMode::Off       nothing.
// `hardshock run --progress=auto` picks Terminal when stderr is a terminal, else Lines.
// Every realization carries a ProgressLine; they share one board (realizations done, the run's
// start) and one throttle, so the threads of an ensemble print one line at a time. Progress
// lines only read the clock and the counters: they never change a run.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>

#include "engine/simulation.hpp"

namespace hardshock {

enum class ProgressMode { Off, Terminal, Lines };

/// The run-wide state the progress lines report: realizations done out of the total.
class ProgressBoard {
 public:
  static ProgressBoard& instance() {
    static ProgressBoard b;
    return b;
  }
  void start(std::int64_t total) {
    total_ = total;
    done_ = 0;
    start_ = last_ = std::chrono::steady_clock::now();
  }
  void realization_done() { ++done_; }
  std::int64_t done() const { return done_; }
  std::int64_t total() const { return total_; }
  double wall() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  /// True (and the clock reset) when `min_gap` seconds have passed since the last print, or
  /// since the start for the first one.
  bool may_print(double min_gap) {
    std::lock_guard lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_).count() < min_gap) return false;
    last_ = now;
    return true;
  }
  /// Seconds between plain progress lines (ProgressMode::Lines).
  void set_lines_gap(double seconds) { lines_gap_ = seconds; }
  double lines_gap() const { return lines_gap_; }
  std::mutex& output_mutex() { return output_; }

 private:
  ProgressBoard() = default;
  std::atomic<std::int64_t> total_{1}, done_{0};
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_ = start_;
  double lines_gap_ = 30.0;
  std::mutex mutex_, output_;
};

/// The collisions a progress line has seen, counted across restarts of the engine's counters
/// (thermalize() restarts them when the measurement begins; a resumed run starts from a
/// checkpoint's): fed the counter at every check, a count below the one before is a restart and
/// all of it is new. The first reading is the baseline, so a run resumed with large counters
/// counts only what it does from then on.
struct CollisionTally {
  std::uint64_t total = 0;  ///< collisions since the first reading
  std::uint64_t seen = 0;   ///< the counter at the last reading
  bool started = false;
  void read(std::uint64_t counter) {
    if (started) total += counter >= seen ? counter - seen : counter;
    started = true;
    seen = counter;
  }
};

class ProgressLine : public SystemEvent {
 public:
  static constexpr double kTerminalGap = 0.5;  ///< seconds between terminal updates
  /// The wall clock the rate is measured with (seconds; steady). Tests give their own.
  using WallClock = double (*)();
  static double steady_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  /// Checks the wall clock every `interval` tau1 of simulated time.
  ProgressLine(ProgressMode mode, double t_begin, double t_end, double interval, const char* label,
               WallClock clock = steady_seconds)
      : mode_(mode),
        t_begin_(t_begin),
        t_end_(t_end),
        interval_(interval),
        next_(t_begin + interval),
        label_(label),
        clock_(clock) {}
  double next_time() const override {
    return mode_ != ProgressMode::Off ? next_ : Simulation::kNever;
  }
  void execute(Simulation& sim) override {
    next_ += interval_;
    const double now = clock_();
    if (!tally_.started) mark_ = now;  // the rate counts from the first check
    tally_.read(sim.counters().collisions);
    ProgressBoard& board = ProgressBoard::instance();
    if (!board.may_print(mode_ == ProgressMode::Lines ? board.lines_gap() : kTerminalGap)) return;
    // The rate since this line's previous print (or its first check): the collisions of that
    // stretch over its wall time.
    const double wall = now - mark_;
    const double rate = static_cast<double>(tally_.total - total_at_mark_) / std::max(wall, 1e-9);
    mark_ = now;
    total_at_mark_ = tally_.total;
    const double frac = std::clamp((sim.time() - t_begin_) / (t_end_ - t_begin_), 0.0, 1.0);
    // The run's fraction done: finished realizations plus this one's part.
    const double total = static_cast<double>(std::max<std::int64_t>(1, board.total()));
    const double run_frac = std::min(1.0, (static_cast<double>(board.done()) + frac) / total);
    const double run_wall = board.wall();
    const double eta = run_frac > 0 ? run_wall * (1 - run_frac) / run_frac : 0;
    std::lock_guard lock(board.output_mutex());
    std::fprintf(stderr,
                 "%s%s t = %.3f tau1 (%.0f%%), realizations %lld/%lld done, %.2f M collisions/s, "
                 "ETA %.0f s%s",
                 mode_ == ProgressMode::Terminal ? "\r" : "hardshock progress: ", label_,
                 sim.time(), 100 * frac, static_cast<long long>(board.done()),
                 static_cast<long long>(board.total()), rate / 1e6, eta,
                 mode_ == ProgressMode::Terminal ? "   " : "\n");
    std::fflush(stderr);
  }

 private:
  ProgressMode mode_;
  double t_begin_, t_end_, interval_, next_;
  const char* label_;
  WallClock clock_;
  CollisionTally tally_;
  double mark_ = 0;                  ///< clock_() at the previous print (or the first check)
  std::uint64_t total_at_mark_ = 0;  ///< tally_.total then
};

}  // namespace hardshock
