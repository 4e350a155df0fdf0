#pragma once
// Inelastic collapse guard, installed by every scenario (collapse.collisions, collapse.window;
// scenario/setup.hpp make_collapse_guard). With a constant restitution eps < 1 a group
// of disks can collide infinitely often in finite time (McNamara & Young 1992); event-driven MD
// then stalls at one instant. The guard watches every disk–disk impact (a CollisionObserver):
// if one disk takes part in more than `max_burst` collisions within a span shorter than
// `window_fraction` of the mean free time (the one current when that burst began), it throws
// InelasticCollapseError.
//
// A normal gas never comes near: a disk collides once per mean free time on average, and even in
// a dense cluster (g(sigma) ~ 100) 1000 collisions within 1e-6 mean free times would need a local
// collision rate 1e11 times the mean. In a collapse the intervals shrink geometrically and the
// clock finally freezes at round-off, so every window is filled.
//
// The engine calls on_pair from inside run_until, after the impact was applied: the Simulation
// is left mid-event and must not be used again once the guard has thrown (the scenario discards
// that realization; `hardshock run` exits 3 and writes nothing).
#include <cstddef>
#include <cstdint>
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

  /// Times in the messages are impact.time - time_origin (tau1).
  explicit CollapseGuard(std::uint32_t max_burst = kDefaultMaxBurst,
                         double window_fraction = kDefaultWindowFraction, double time_origin = 0.0);
  /// The current mean free time (tau1); the window is window_fraction times it. Starts at 1. A
  /// burst keeps the window it began with.
  void set_mean_free_time(double tau);
  /// Text appended to the message context, e.g. "realization 3".
  void set_label(std::string label) { label_ = std::move(label); }
  void on_pair(const PairImpact& impact) override;

  double window() const { return window_; }
  /// Largest number of collisions one disk had within one window so far.
  std::uint32_t max_burst_seen() const { return max_seen_; }
  /// Bursts that can still grow (kept in memory): for tests.
  std::size_t open_bursts() const { return open_; }

 private:
  // A disk's burst: the collisions since `start` (its first), all within `window` of it. A disk
  // whose burst began more than its window ago starts a new one at its next collision, so only
  // the bursts begun within the last window are kept, in the order they began: about
  // 2 N window / tau of them, a handful in any gas. (A record per disk cost a cache miss per
  // disk and collision at 120,000 disks, 7% of a shock run.) One bit per disk says whether it
  // has a burst kept; only then is the list searched, from its newest end.
  struct Burst {
    double start;
    double window;
    std::int32_t disk;  // kSuperseded once the disk began a newer burst
    std::uint32_t count;
  };
  static constexpr std::int32_t kSuperseded = -1;

  void count(std::int32_t disk, const PairImpact& impact);
  void close_bursts(double now);
  bool kept(std::int32_t disk) const {
    const auto k = static_cast<std::size_t>(disk);
    return k / 64 < kept_.size() && (kept_[k / 64] >> (k % 64) & 1u) != 0;
  }
  void flip(std::int32_t disk) {
    const auto k = static_cast<std::size_t>(disk);
    if (k / 64 >= kept_.size()) grow_bits(k);
    kept_[k / 64] ^= std::uint64_t{1} << (k % 64);
  }
  [[gnu::noinline]] void grow_bits(std::size_t disk);

  std::vector<Burst> bursts_;  // [head_, end): begun within their windows, oldest first
  std::size_t head_ = 0;
  std::vector<std::uint64_t> kept_;  // bit per disk: a burst of it is in bursts_, not superseded
  std::size_t open_ = 0;             // those bits set
  std::uint32_t max_burst_;
  double fraction_, window_, origin_;
  std::uint32_t max_seen_ = 0;
  std::string label_;
};

}  // namespace hardshock
