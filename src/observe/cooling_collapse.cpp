#include "observe/cooling_collapse.hpp"

#include <cstdio>
#include <limits>

namespace hardshock {

CollapseGuard::CollapseGuard(std::size_t n, std::uint32_t max_burst, double window_fraction,
                             double time_origin)
    : burst_(n, Burst{-std::numeric_limits<double>::infinity(), 0}),
      max_burst_(max_burst),
      fraction_(window_fraction),
      window_(window_fraction),
      origin_(time_origin) {}

void CollapseGuard::set_mean_free_time(double tau) {
  if (tau > 0 && tau < std::numeric_limits<double>::infinity()) window_ = fraction_ * tau;
}

void CollapseGuard::count(std::int32_t disk, const PairImpact& p) {
  const auto k = static_cast<std::size_t>(disk);
  Burst& b = burst_[k];
  if (p.time - b.start <= window_) {
    ++b.count;
  } else {
    b.start = p.time;
    b.count = 1;
  }
  if (b.count > max_seen_) max_seen_ = b.count;
  if (b.count > max_burst_) {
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
}

void CollapseGuard::on_pair(const PairImpact& p) {
  count(p.i, p);
  count(p.j, p);
}

}  // namespace hardshock
