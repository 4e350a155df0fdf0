#include "observe/cooling_collapse.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace hardshock {

CollapseGuard::CollapseGuard(std::uint32_t max_burst, double window_fraction, double time_origin)
    : max_burst_(max_burst),
      fraction_(window_fraction),
      window_(window_fraction),
      origin_(time_origin) {}

void CollapseGuard::set_mean_free_time(double tau) {
  if (tau > 0 && tau < std::numeric_limits<double>::infinity()) window_ = fraction_ * tau;
}

void CollapseGuard::grow_bits(std::size_t disk) {
  kept_.resize(std::max(disk / 64 + 1, 2 * kept_.size()), 0);
}

void CollapseGuard::close_bursts(double now) {
  // A burst with now - start > window can never grow again (later impacts are no earlier), so
  // dropping it changes nothing: its disk's next collision begins a new burst either way. The
  // list is in start order but windows can differ (the mean free time changes), so a closed
  // burst behind an open one stays until that one closes; count() treats it as closed.
  while (head_ < bursts_.size()) {
    const Burst& b = bursts_[head_];
    if (!(now - b.start > b.window)) break;
    if (b.disk != kSuperseded) {
      flip(b.disk);
      --open_;
    }
    ++head_;
  }
  if (head_ == bursts_.size()) {
    bursts_.clear();
    head_ = 0;
  } else if (head_ > 1024 && 2 * head_ > bursts_.size()) {
    bursts_.erase(bursts_.begin(), bursts_.begin() + static_cast<std::ptrdiff_t>(head_));
    head_ = 0;
  }
}

void CollapseGuard::count(std::int32_t disk, const PairImpact& p) {
  Burst* b = nullptr;
  if (kept(disk))
    for (std::size_t k = bursts_.size(); b == nullptr; --k)
      if (bursts_[k - 1].disk == disk) b = &bursts_[k - 1];
  if (b != nullptr && p.time - b->start <= b->window) {
    ++b->count;
  } else {
    if (b != nullptr) {
      b->disk = kSuperseded;
    } else {
      flip(disk);
      ++open_;
    }
    bursts_.push_back({p.time, window_, disk, 1});
    b = &bursts_.back();
  }
  if (b->count > max_seen_) max_seen_ = b->count;
  if (b->count > max_burst_) {
    char buf[512];
    const double t = p.time - origin_;
    std::snprintf(
        buf, sizeof buf,
        "inelastic collapse detected at t = %.6g tau1, x = %.4g, y = %.4g lambda1, disks %d and %d "
        "(%s%s%u collisions of disk %d within %.3g tau1, eps = %.3g): the run stopped and wrote "
        "nothing; use collision.model = \"tc\" (Luding & McNamara 1998) or a larger restitution",
        t, p.x, p.y, static_cast<int>(p.i), static_cast<int>(p.j), label_.c_str(),
        label_.empty() ? "" : ", ", static_cast<unsigned>(b->count), static_cast<int>(disk),
        p.time - b->start, p.restitution);
    InelasticCollapseError e(buf);
    e.time = t;
    e.i = p.i;
    e.j = p.j;
    throw e;
  }
}

void CollapseGuard::on_pair(const PairImpact& p) {
  close_bursts(p.time);
  count(p.i, p);
  count(p.j, p);
}

}  // namespace hardshock
