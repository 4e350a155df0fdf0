#pragma once
// An observable that samples the disks at fixed times t_first + k interval (k = 0, 1, ...; tau1,
// engine time; computed from k, not accumulated, so no rounding drifts): the system event and
// finish() written once. The engine runs a system event only strictly before the end of
// run_until, so finish() takes the sample due at the end time itself, then closes the
// realization. A derived observable implements sample() and end_realization() and saves
// `schedule_` with its state. FrameSchedule: the same times for observables taking a fixed
// number of frames.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "observe/observable.hpp"

namespace hardshock {

struct SampleSchedule {
  double t_first = 0, interval = 0;
  std::int64_t next = 0;  ///< k of the next sample (what a checkpoint keeps)

  double next_time() const { return t_first + static_cast<double>(next) * interval; }
  /// Whether the next sample is due by time t, up to round-off.
  bool due_by(double t) const { return next_time() <= t + 1e-9 * interval; }
  template <class Ar>
  void serialize(Ar& ar) {
    ar(next);
  }
};

/// A fixed number of frames at t_start + k interval, k = 0 .. count - 1, over a measurement of
/// `duration` (tau1): count = floor(duration / interval + 1e-9) + 1, the last one at the end up
/// to round-off (the frame observables virial_pressure, vorticity, upstream_noise). The frame
/// counter (`next`, frames taken) is the observable's own state.
struct FrameSchedule {
  double t_start = 0, interval = 0;
  std::size_t count = 0;

  static FrameSchedule over(double t_start, double duration, double interval) {
    return {.t_start = t_start,
            .interval = interval,
            .count = static_cast<std::size_t>(std::floor(duration / interval + 1e-9)) + 1};
  }
  /// The system event's next time with frames [0, next) taken: that of frame `next`, or
  /// Simulation::kNever after the last one and whenever `taking` is false.
  double next_time(bool taking, std::size_t next) const {
    return taking && next < count ? t_start + static_cast<double>(next) * interval
                                  : Simulation::kNever;
  }
  /// Whether frame `next` is due by time t, up to round-off (at the end of the measurement: the
  /// engine runs a system event only strictly before the end, so finish() takes that frame).
  bool due_by(bool taking, std::size_t next, double t) const {
    return taking && next < count && next_time(taking, next) <= t + 1e-9 * interval;
  }
};

class SampledObservable : public Observable, public SystemEvent {
 public:
  SampledObservable(double t_first, double interval)
      : schedule_{.t_first = t_first, .interval = interval} {}

  /// One configuration: every disk at the same time.
  virtual void sample(const std::vector<Disk>& disks) = 0;
  /// The end of a realization's measurement (its own result enters the ensemble sums).
  virtual void end_realization() = 0;

  SystemEvent* system_event() override { return this; }
  double next_time() const override { return schedule_.next_time(); }
  void execute(Simulation& sim) override {
    sample(sim.disks());
    ++schedule_.next;
  }
  void finish(const Simulation& sim) override {
    if (schedule_.due_by(sim.time())) {  // the sample at the end time
      sample(sim.disks());
      ++schedule_.next;
    }
    end_realization();
  }

 protected:
  SampleSchedule schedule_;
};

}  // namespace hardshock
