#include "engine/lattice_start.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hardshock {

std::vector<Disk> lattice_start(const SystemGeometry& g, Rng& rng) {
  const LatticeSites lat = lattice_sites(g);
  if (lat.nx == 0) throw std::invalid_argument("lattice_start: the disks do not fit on a lattice");
  const std::size_t sites = lat.nx * lat.ny;
  // A random subset of the sites (partial Fisher–Yates), so a sparse gas starts uniform.
  std::vector<std::size_t> order(sites);
  for (std::size_t k = 0; k < sites; ++k) order[k] = k;
  for (std::size_t k = 0; k < g.n; ++k) std::swap(order[k], order[k + rng.below(sites - k)]);
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(g.n));
  const double ax = g.lx / lat.nx, ay = g.ly / lat.ny;
  std::vector<Disk> disks(g.n);
  double px = 0, py = 0;
  for (std::size_t k = 0; k < g.n; ++k) {
    Disk& a = disks[k];
    a.x = (static_cast<double>(order[k] % lat.nx) + 0.5) * ax;
    a.y = (static_cast<double>(order[k] / lat.nx) + 0.5) * ay;
    const double phi = rng.angle();
    a.vx = std::cos(phi);
    a.vy = std::sin(phi);
    a.t = 0;
    a.count = 0;
    a.cell = -1;
    px += a.vx;
    py += a.vy;
  }
  if (g.n > 1) {
    px /= static_cast<double>(g.n);
    py /= static_cast<double>(g.n);
    double v2 = 0;
    for (auto& a : disks) {
      a.vx -= px;
      a.vy -= py;
      v2 += a.vx * a.vx + a.vy * a.vy;
    }
    const double scale = std::sqrt(static_cast<double>(g.n) / v2);
    for (auto& a : disks) {
      a.vx *= scale;
      a.vy *= scale;
    }
  }
  return disks;
}

}  // namespace hardshock
