#pragma once
// Inelastic collapse guard, installed by every scenario (collapse.collisions, collapse.window;
// scenario/setup.hpp make_collapse_guard). With a constant restitution eps < 1 a group
// of disks can collide infinitely often in finite time (McNamara & Young 1992); event-driven MD
// then stalls at one instant. The guard watches every disk–disk impact (a CollisionObserver):
// if one disk takes part in more than `max_burst` collisions within a span shorter than
// `window_fraction` of the current mean free time, it throws InelasticCollapseError.
//
// A normal gas never comes near: a disk collides once per mean free time on average, and even in
// a dense cluster (g(sigma) ~ 100) 1000 collisions within 1e-6 mean free times would need a local
// collision rate 1e11 times the mean. In a collapse the intervals shrink geometrically and the
// clock finally freezes at round-off, so every window is filled.
//
// The engine calls on_pair from inside run_until, after the impact was applied: the Simulation
// is left mid-event and must not be used again once the guard has thrown (the scenario discards
// that realization; `hardshock run` exits 3 and writes nothing).
//
// Storage. With a fixed window (shock, equilibrium) only the bursts that may still grow are
// kept: those begun within the last window, in a small direct-mapped table (about twice the
// collisions of one window are open at a time; the table is 16 KB). A burst whose
// start lies more than a window back can never grow again (impacts arrive in time order), so
// dropping it changes nothing: that disk's next collision begins a new burst either way. A
// record per disk instead was a cache miss per disk and impact in a 120,000-disk shock, and
// 1.9 MB of the state the event loop keeps hot (the guard cost that run 7%, the headline 2%).
// A window that follows the mean free time (cooling) can grow, and then a burst dropped under
// the old window might still grow under the new one: that guard keeps a record per disk.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "engine/simulation.hpp"

namespace hardshock {

/// Thrown by CollapseGuard; a Simulation::CollapseError, so a std::runtime_error. what() is one
/// line: "inelastic collapse detected at t = ... tau1, disks i and j ...: use collision.model =
/// \"tc\" (Luding & McNamara 1998)".
struct InelasticCollapseError : Simulation::CollapseError {
  using Simulation::CollapseError::CollapseError;
  double time = 0;  ///< since the start of cooling (tau1)
  std::int32_t i = -1, j = -1;
};

class CollapseGuard : public CollisionObserver {
 public:
  static constexpr std::uint32_t kDefaultMaxBurst = 1000;
  static constexpr double kDefaultWindowFraction = 1e-6;

  /// How the window is set: window_fraction of 1 tau1 throughout (kFixed), or of the current
  /// mean free time (kFollowsMeanFreeTime, set_mean_free_time).
  enum class Window { kFixed, kFollowsMeanFreeTime };

  /// n disks; times in the messages are impact.time - time_origin (tau1).
  explicit CollapseGuard(std::size_t n, std::uint32_t max_burst = kDefaultMaxBurst,
                         double window_fraction = kDefaultWindowFraction, double time_origin = 0.0,
                         Window window = Window::kFixed);
  /// The current mean free time (tau1); the window is window_fraction times it. Starts at 1.
  /// Only for a guard built with Window::kFollowsMeanFreeTime (std::logic_error otherwise).
  void set_mean_free_time(double tau);
  /// Text appended to the message context, e.g. "realization 3".
  void set_label(std::string label) { label_ = std::move(label); }
  /// Impacts must come in time order (the engine's order).
  void on_pair(const PairImpact& impact) override;
  /// The per-disk records (Window::kFollowsMeanFreeTime); none with a fixed window.
  PerDisk per_disk() const override {
    if (mode_ == Window::kFixed) return {};
    return {reinterpret_cast<const unsigned char*>(burst_.data()), sizeof(Burst)};
  }

  double window() const { return window_; }
  /// Largest number of collisions one disk had within one window so far.
  std::uint32_t max_burst_seen() const { return max_seen_; }

 private:
  // When a disk's current burst began and how many collisions it holds; `disk` keys the
  // table of open bursts (fixed window) and is unused in the per-disk records.
  struct Burst {
    double start;
    std::uint32_t count;
    std::int32_t disk;
  };
  static_assert(sizeof(Burst) == 16);
  static constexpr std::int32_t kEmpty = -1;  // a free slot of the table
  // A free slot, or a disk without a burst yet: begun at -inf, so closed at every impact.
  static constexpr Burst kFree{-std::numeric_limits<double>::infinity(), 0, kEmpty};
  // The one test of whether a burst is still open at `now`: count() extends it by this test,
  // and the table drops a burst only when it fails (it then fails for every later impact: no
  // earlier, and the rounded difference is monotone in the time).
  bool open_at(const Burst& b, double now) const { return now - b.start <= window_; }
  void count(Burst& b, std::int32_t disk, const PairImpact& impact);
  [[noreturn]] void collapsed(const Burst& b, std::int32_t disk, const PairImpact& impact) const;
  // Window::kFixed: the disk's burst, found, or begun empty at now.
  Burst& open_burst(std::int32_t disk, double now);
  Burst* find_spilled(std::int32_t disk, double now);
  Burst& spill(std::int32_t disk, double now);

  // Window::kFollowsMeanFreeTime: one record per disk (the caller's index).
  std::vector<Burst> burst_;
  // Window::kFixed: the open bursts, direct-mapped: disk d's burst has the place d & (size - 1)
  // of open_ (a power of two), unless another open burst holds it; then it waits in spill_ (a
  // short list, rare: ~10 bursts are open at a time in a 120,000-disk shock, against 1,024
  // places). A new burst takes a place whose burst has closed; a long spill list doubles the
  // places. No sweeps: an impact reads one record of a table of 16 KB and one branch.
  static constexpr std::size_t kMinPlaces = 1024;
  static constexpr std::size_t kMaxSpill = 16;
  std::vector<Burst> open_;
  std::vector<Burst> spill_;
  Burst& place_of(std::int32_t disk) {
    return open_[static_cast<std::size_t>(disk) & (open_.size() - 1)];
  }
  std::uint32_t max_burst_;
  double fraction_, window_, origin_;
  Window mode_;
  double last_time_;  // of the last impact (fixed window: they must come in time order)
  std::uint32_t max_seen_ = 0;
  std::string label_;
};

}  // namespace hardshock
