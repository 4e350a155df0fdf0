#pragma once
// `--check`: audits for overlapping disks (and disks outside their cell or the box) at fixed
// intervals of simulated time.
#include "engine/simulation.hpp"

namespace hardshock {

class OverlapAudit : public SystemEvent {
 public:
  OverlapAudit(bool enabled, double t_first, double interval)
      : enabled_(enabled), next_(t_first), interval_(interval) {}
  double next_time() const override { return enabled_ ? next_ : Simulation::kNever; }
  void execute(Simulation& sim) override {
    next_ += interval_;
    problems_ += sim.audit();
    ++audits_;
  }
  std::size_t problems() const { return problems_; }
  std::size_t audits() const { return audits_; }
  template <class Ar>
  void serialize(Ar& ar) {  // checkpoints (io/archive.hpp)
    ar(next_, problems_, audits_);
  }

 private:
  bool enabled_;
  double next_, interval_;
  std::size_t problems_ = 0, audits_ = 0;
};

}  // namespace hardshock
