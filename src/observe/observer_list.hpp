#pragma once
// Several CollisionObservers behind the engine's one observer slot, called in list order.
#include <initializer_list>
#include <utility>
#include <vector>

#include "engine/simulation.hpp"

namespace hardshock {

class ObserverList : public CollisionObserver {
 public:
  ObserverList(std::initializer_list<CollisionObserver*> observers) : list_(observers) {}
  explicit ObserverList(std::vector<CollisionObserver*> observers) : list_(std::move(observers)) {}
  void on_pair(const PairImpact& impact) override {
    for (CollisionObserver* o : list_) o->on_pair(impact);
  }
  /// The first member's table (the engine prefetches one).
  PerDisk per_disk() const override {
    for (const CollisionObserver* o : list_)
      if (const PerDisk t = o->per_disk(); t.base != nullptr) return t;
    return {};
  }

 private:
  std::vector<CollisionObserver*> list_;
};

}  // namespace hardshock
