// The lattice start (engine/lattice_start.hpp): every disk inside the walls and no two closer
// than a diameter, zero total momentum and u_rms = 1 to round-off (T = T1 = 1/2), a random subset
// of the sites that depends on the seed.
#include "engine/lattice_start.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>

namespace hardshock {
namespace {

TEST(LatticeStart, NoOverlapsZeroMomentumUnitRmsSpeed) {
  for (const double eta : {0.012, 0.3, 0.6}) {
    const SystemGeometry g = make_geometry(500, eta, 2.0);
    Rng rng(7);
    const auto d = lattice_start(g, rng);
    ASSERT_EQ(d.size(), g.n);
    double px = 0, py = 0, v2 = 0;
    for (const auto& a : d) {
      EXPECT_GE(a.x, 0.5 * g.diameter) << "eta " << eta;
      EXPECT_LE(a.x, g.lx - 0.5 * g.diameter) << "eta " << eta;
      EXPECT_GE(a.y, 0.5 * g.diameter) << "eta " << eta;
      EXPECT_LE(a.y, g.ly - 0.5 * g.diameter) << "eta " << eta;
      px += a.vx;
      py += a.vy;
      v2 += a.vx * a.vx + a.vy * a.vy;
    }
    EXPECT_NEAR(px, 0.0, 1e-12) << "eta " << eta;
    EXPECT_NEAR(py, 0.0, 1e-12) << "eta " << eta;
    EXPECT_NEAR(v2 / static_cast<double>(g.n), 1.0, 1e-13)
        << "eta " << eta << ": <v^2> is u_rms1^2";
    double closest2 = 1e300;
    for (std::size_t i = 0; i < d.size(); ++i)
      for (std::size_t j = i + 1; j < d.size(); ++j)
        closest2 = std::min(closest2, std::pow(d[i].x - d[j].x, 2) + std::pow(d[i].y - d[j].y, 2));
    EXPECT_GE(std::sqrt(closest2), g.diameter) << "eta " << eta << ": two disks overlap";
  }
}

TEST(LatticeStart, TheSitesDependOnTheSeedAndAreReproducible) {
  const SystemGeometry g = make_geometry(200, 0.05, 1.0);
  Rng a(1), b(1), c(2);
  const auto da = lattice_start(g, a), db = lattice_start(g, b), dc = lattice_start(g, c);
  std::size_t same = 0, moved = 0;
  for (std::size_t k = 0; k < g.n; ++k) {
    same += da[k].x == db[k].x && da[k].y == db[k].y && da[k].vx == db[k].vx;
    moved += da[k].x != dc[k].x || da[k].y != dc[k].y;
  }
  EXPECT_EQ(same, g.n) << "same seed, another start";
  EXPECT_GT(moved, g.n / 2) << "another seed, mostly the same sites";
}

}  // namespace
}  // namespace hardshock
