#include "physics/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "theory/eos.hpp"

namespace hardshock {

SystemGeometry make_geometry(std::size_t n, double eta, double aspect) {
  SystemGeometry g;
  g.n = n;
  g.packing_fraction = eta;
  g.aspect_ratio = aspect;
  // lambda1 = 1 and n d^2 = 4 eta / pi  =>  d = (4 eta / pi) sqrt(2 pi) b2(eta).
  const double nd2 = 4.0 * eta / std::numbers::pi;
  g.diameter = nd2 * std::sqrt(2.0 * std::numbers::pi) * theory::enskog_b2(eta);
  g.number_density = nd2 / (g.diameter * g.diameter);
  const double area = static_cast<double>(n) / g.number_density;
  g.ly = std::sqrt(area / aspect);
  g.lx = aspect * g.ly;
  return g;
}

LatticeSites lattice_sites(const SystemGeometry& g) {
  const double d = g.diameter * (1.0 + 1e-9);
  const auto nx_max = static_cast<std::size_t>(std::floor(g.lx / d));
  const auto ny_max = static_cast<std::size_t>(std::floor(g.ly / d));
  LatticeSites best{0, 0};
  double best_spacing = -1;
  for (std::size_t nx = 1; nx <= std::max<std::size_t>(1, nx_max); ++nx) {
    const std::size_t ny = (g.n + nx - 1) / nx;
    if (ny > ny_max) continue;
    const double spacing = std::min(g.lx / nx, g.ly / ny);
    if (spacing > best_spacing) {
      best_spacing = spacing;
      best = {nx, ny};
    }
  }
  return best;
}

std::size_t lattice_capacity(const SystemGeometry& g) {
  const double d = g.diameter * (1.0 + 1e-9);
  return static_cast<std::size_t>(std::floor(g.lx / d)) *
         static_cast<std::size_t>(std::floor(g.ly / d));
}

}  // namespace hardshock
