#include "observe/cooling_collapse.hpp"

#include <cstdio>
#include <limits>
#include <stdexcept>

namespace hardshock {

CollapseGuard::CollapseGuard(std::size_t n, std::uint32_t max_burst, double window_fraction,
                             double time_origin, Window window)
    : max_burst_(max_burst),
      fraction_(window_fraction),
      window_(window_fraction),
      origin_(time_origin),
      mode_(window),
      last_time_(-std::numeric_limits<double>::infinity()) {
  if (window == Window::kFollowsMeanFreeTime)
    burst_.assign(n, kFree);
  else
    open_.assign(kMinPlaces, kFree);
}

void CollapseGuard::set_mean_free_time(double tau) {
  if (mode_ == Window::kFixed)
    throw std::logic_error(
        "CollapseGuard::set_mean_free_time: this guard's window is fixed (build it with "
        "Window::kFollowsMeanFreeTime)");
  if (tau > 0 && tau < std::numeric_limits<double>::infinity()) window_ = fraction_ * tau;
}

CollapseGuard::Burst& CollapseGuard::open_burst(std::int32_t disk, double now) {
  Burst& b = place_of(disk);
  if (b.disk == disk) return b;
  if (!spill_.empty()) [[unlikely]]
    if (Burst* s = find_spilled(disk, now)) return *s;
  // A new burst, begun empty at now (count() makes it {now, 1}, as it restarts a closed one).
  // It takes its place if that holds a closed burst (a free place's start is -inf: closed).
  if (!open_at(b, now)) {
    b = Burst{now, 0, disk};
    return b;
  }
  return spill(disk, now);
}

CollapseGuard::Burst* CollapseGuard::find_spilled(std::int32_t disk, double now) {
  // Closed bursts leave the list as they are met (see spill: dropping them changes nothing).
  for (std::size_t k = 0; k < spill_.size();) {
    if (spill_[k].disk == disk) return &spill_[k];
    if (!open_at(spill_[k], now)) {
      spill_[k] = spill_.back();
      spill_.pop_back();
    } else {
      ++k;
    }
  }
  return nullptr;
}

CollapseGuard::Burst& CollapseGuard::spill(std::int32_t disk, double now) {
  spill_.push_back(Burst{now, 0, disk});
  if (spill_.size() <= kMaxSpill) return spill_.back();
  // Too many open bursts share places: twice the places, with the open bursts only (open_at:
  // a closed burst stays closed at every later impact, so dropping it changes nothing; a free
  // place's start is -inf, closed).
  std::vector<Burst> open;
  for (const std::vector<Burst>* from : {&open_, &spill_})
    for (const Burst& o : *from)
      if (open_at(o, now)) open.push_back(o);
  std::size_t places = open_.size();
  do {
    places *= 2;
    open_.assign(places, kFree);
    spill_.clear();
    for (const Burst& o : open) {
      Burst& to = place_of(o.disk);
      if (to.disk == kEmpty)
        to = o;
      else
        spill_.push_back(o);
    }
  } while (2 * spill_.size() > kMaxSpill);
  Burst& b = place_of(disk);
  return b.disk == disk ? b : *find_spilled(disk, now);
}

void CollapseGuard::count(Burst& b, std::int32_t disk, const PairImpact& p) {
  if (open_at(b, p.time)) {
    ++b.count;
  } else {
    b.start = p.time;
    b.count = 1;
  }
  if (b.count > max_seen_) max_seen_ = b.count;
  if (b.count > max_burst_) [[unlikely]]
    collapsed(b, disk, p);
}

void CollapseGuard::collapsed(const Burst& b, std::int32_t disk, const PairImpact& p) const {
  char buf[512];
  const double t = p.time - origin_;
  std::snprintf(
      buf, sizeof buf,
      "inelastic collapse detected at t = %.6g tau1, x = %.4g, y = %.4g lambda1, disks %d and %d "
      "(%s%s%u collisions of disk %d within %.3g tau1, eps = %.3g): the run stopped and wrote "
      "nothing; use collision.model = \"tc\" (Luding & McNamara 1998) or a larger restitution",
      t, p.x, p.y, static_cast<int>(p.i), static_cast<int>(p.j), label_.c_str(),
      label_.empty() ? "" : ", ", static_cast<unsigned>(b.count), static_cast<int>(disk),
      p.time - b.start, p.restitution);
  InelasticCollapseError e(buf);
  e.time = t;
  e.i = p.i;
  e.j = p.j;
  throw e;
}

void CollapseGuard::on_pair(const PairImpact& p) {
  if (mode_ == Window::kFollowsMeanFreeTime) {
    count(burst_[static_cast<std::size_t>(p.i)], p.i, p);
    count(burst_[static_cast<std::size_t>(p.j)], p.j, p);
    return;
  }
  // Dropping closed bursts is exact only for impacts in time order.
  if (p.time < last_time_) [[unlikely]]
    throw std::logic_error("CollapseGuard::on_pair: impacts out of time order");
  last_time_ = p.time;
  count(open_burst(p.i, p.time), p.i, p);
  count(open_burst(p.j, p.time), p.j, p);
}

}  // namespace hardshock
