// analysis/events: the excess-variance floor of a planar zone of uniform hard-disk fluid,
// -S0(eta) / (disks in the strip), against its formula on a hand-made density field, and against
// the transverse sampler's own estimator on synthetic independent disks (whose S0 is 1).
#include "analysis/events.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/rng.hpp"
#include "observe/transverse_sampler.hpp"
#include "theory/eos.hpp"

using namespace hardshock;
using namespace hardshock::analysis;

TEST(ExcessVarianceFloor, IsMinusS0OverTheStripsDisksAveragedOverTheZone) {
  // Two samples, strips at x = 0.25, 0.75, ..., density 2 rho1 before x = 1, 4 rho1 from 1 to 2,
  // rho1 (not shocked) beyond; the front at 1.5 then at 2.5 (strips whose centre lies before it).
  XtField rho;
  rho.t = {0.0, 1.0};
  for (int j = 0; j < 8; ++j) rho.x.push_back(0.25 + 0.5 * j);
  for (int i = 0; i < 2; ++i)
    for (double x : rho.x) rho.v.push_back(x < 1 ? 2.0 : x < 2 ? 4.0 : 1.0);
  const double eta1 = 0.05, n1 = 100;
  const auto f = excess_variance_floor(rho, {1.5, 2.5}, eta1, n1);
  auto term = [&](double r) { return -theory::helfand_s0(eta1 * r) / (r * n1); };
  EXPECT_NEAR(f[0], (2 * term(2) + term(4)) / 3, 1e-15);  // x = 0.25, 0.75 | 1.25
  EXPECT_NEAR(f[1], (2 * term(2) + 2 * term(4) + term(1)) / 5, 1e-15);
  EXPECT_TRUE(std::isnan(excess_variance_floor(rho, {NAN, NAN}, eta1, n1)[0]));
}

TEST(ExcessVarianceFloor, MatchesTheSamplersEstimatorOnIndependentDisks) {
  // Strips of N = 200 independent disks in 16 cells: the sampler's excess variance with S0 = 1
  // (eta per disk 0: Poisson) averages to -1/N, the floor's formula with S0 = 1.
  Rng rng(11);
  const int strips = 4000, ny = 16, per = 200;
  double sum = 0, sum2 = 0;
  for (int s = 0; s < strips; ++s) {
    std::vector<double> c(ny, 0.0);
    for (int i = 0; i < per; ++i) c[static_cast<std::size_t>(rng.uniform() * ny)] += 1;
    const double ev = transverse_excess_variance(c, 0.0);
    sum += ev;
    sum2 += ev * ev;
  }
  const double mean = sum / strips, se = std::sqrt((sum2 / strips - mean * mean) / (strips - 1));
  EXPECT_NEAR(mean, -1.0 / per, 4 * se)
      << "mean excess variance " << mean << " +- " << se << " vs -S0/N = " << -1.0 / per;
}
