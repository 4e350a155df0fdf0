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

  /// n disks; times in the messages are impact.time - time_origin (tau1).
  explicit CollapseGuard(std::size_t n, std::uint32_t max_burst = kDefaultMaxBurst,
                         double window_fraction = kDefaultWindowFraction, double time_origin = 0.0);
  /// The current mean free time (tau1); the window is window_fraction times it. Starts at 1.
  void set_mean_free_time(double tau);
  /// Text appended to the message context, e.g. "realization 3".
  void set_label(std::string label) { label_ = std::move(label); }
  void on_pair(const PairImpact& impact) override;
  PerDisk per_disk() const override {
    return {reinterpret_cast<const unsigned char*>(burst_.data()), sizeof(Burst)};
  }

  double window() const { return window_; }
  /// Largest number of collisions one disk had within one window so far.
  std::uint32_t max_burst_seen() const { return max_seen_; }

 private:
  void count(std::int32_t disk, const PairImpact& impact);

  // Per disk (the caller's index): when its current burst began and how many collisions it
  // holds. One record, so a collision reads one line per disk, not two (in a 120,000-disk
  // shock the two arrays' misses were 4% of the run).
  struct Burst {
    double start;
    std::uint32_t count;
  };
  std::vector<Burst> burst_;
  std::uint32_t max_burst_;
  double fraction_, window_, origin_;
  std::uint32_t max_seen_ = 0;
  std::string label_;
};

}  // namespace hardshock
