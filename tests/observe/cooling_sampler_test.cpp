// CoolingSampler on synthetic gases with a known answer: the peculiar temperature and kurtosis
// of a Maxwellian, and the coarse-grained temperature of a gas with a cell-by-cell flow (the
// flow's energy is in the global temperature, not in the coarse one).
#include "observe/cooling_sampler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "observe/cooling_collapse.hpp"
#include "synthetic_gas.hpp"

using namespace hardshock;
using synthetic::MeanSe;

TEST(CoolingSampler, MaxwellianTemperatureAndKurtosisOfADiskSet) {
  // 40000 disks at T = 1.7 drifting at (-2, 1): T within 4 SE (SE = T/sqrt(N), |u|^2/2T is
  // Exp(1)) and kurtosis 2 within 4 SE (SE = 2/sqrt(N): Var(X^2 - 4X) = 4 for X ~ Exp(1)).
  constexpr std::size_t kN = 40000;
  const double temperature = 1.7;
  synthetic::Normal normal(23);
  std::vector<Disk> d;
  for (std::size_t i = 0; i < kN; ++i) {
    const auto [vx, vy] = synthetic::maxwellian(normal, temperature);
    d.push_back(synthetic::disk(0.0, 0.0, vx - 2.0, vy + 1.0));
  }
  const double se_t = temperature / std::sqrt(kN), se_k = 2.0 / std::sqrt(kN);
  EXPECT_NEAR(CoolingSampler::temperature_of(d), temperature, 4 * se_t) << "4 SE = " << 4 * se_t;
  EXPECT_NEAR(CoolingSampler::kurtosis_of(d), 2.0, 4 * se_k) << "4 SE = " << 4 * se_k;
  // Equal speeds about the mean: kurtosis 1.
  std::vector<Disk> ring;
  for (int i = 0; i < 360; ++i) {
    const double a = 2 * std::numbers::pi * i / 360.0;
    ring.push_back(synthetic::disk(0.0, 0.0, 5.0 + 0.4 * std::cos(a), -1.0 + 0.4 * std::sin(a)));
  }
  EXPECT_NEAR(CoolingSampler::kurtosis_of(ring), 1.0, 1e-12);
  EXPECT_NEAR(CoolingSampler::temperature_of(ring), 0.5 * 0.4 * 0.4, 1e-12);
}

TEST(CoolingSampler, CoarseTemperatureRemovesTheCellFlowAndIsUnbiased) {
  // A 32 x 32 box with 4096 disks and coarse cells of 4 disks (side 1): four disks per cell, the
  // cell moving with its own random flow U_c (sd 1.5 per component) plus thermal velocities at
  // T = 0.5. The coarse temperature sum_c sum_i |u_i - <u>_c|^2 / (2 sum_c (m_c - 1)) is T within
  // 4 SE, SE = T / sqrt(sum_c (m_c - 1)) (chi-square with 2 (m_c - 1) degrees of freedom per
  // cell; with m_c in place of m_c - 1 it would be 25% low, 14 SE). The global temperature adds
  // the flow's energy: T + <|U_c - <U>|^2>/2 within 4 sqrt((T^2 + 2 T E_flow) / N).
  constexpr std::size_t kSide = 32, kPerCell = 4;
  const double temperature = 0.5;
  synthetic::Normal normal(31);
  std::vector<Disk> d;
  std::vector<std::pair<double, double>> flow;
  for (std::size_t iy = 0; iy < kSide; ++iy)
    for (std::size_t ix = 0; ix < kSide; ++ix) {
      const double fx = 1.5 * normal(), fy = 1.5 * normal();
      flow.emplace_back(fx, fy);
      for (std::size_t i = 0; i < kPerCell; ++i) {
        const auto [vx, vy] = synthetic::maxwellian(normal, temperature);
        d.push_back(synthetic::disk(
            static_cast<double>(ix) + 0.25 + 0.5 * static_cast<double>(i % 2),
            static_cast<double>(iy) + 0.25 + 0.5 * static_cast<double>(i / 2), fx + vx, fy + vy));
      }
    }
  const std::size_t n = d.size();
  double fx = 0, fy = 0;
  for (const auto& [a, b] : flow) {
    fx += a / static_cast<double>(flow.size());
    fy += b / static_cast<double>(flow.size());
  }
  double flow_energy = 0;
  for (const auto& [a, b] : flow)
    flow_energy +=
        0.5 * ((a - fx) * (a - fx) + (b - fy) * (b - fy)) / static_cast<double>(flow.size());
  Simulation sim(std::move(d), synthetic::kTinyDiameter,
                 synthetic::box(static_cast<double>(kSide), static_cast<double>(kSide)),
                 ElasticRule{});
  CoolingSampler sampler(0.0, {0.0}, kSide, kSide, n, static_cast<double>(kPerCell));
  CollapseGuard guard(n, 1000, 1e-6, 0.0, CollapseGuard::Window::kFollowsMeanFreeTime);
  sampler.set_guard(&guard, 0.5);
  sampler.execute(sim);
  ASSERT_TRUE(sampler.done());
  const CoolingRecord& r = sampler.record();
  ASSERT_EQ(r.temperature_coarse.size(), 1u);
  const double se_coarse =
      temperature / std::sqrt(static_cast<double>(kSide * kSide * (kPerCell - 1)));
  EXPECT_NEAR(r.temperature_coarse[0], temperature, 4 * se_coarse)
      << "coarse T " << r.temperature_coarse[0] << " vs " << temperature << ", 4 SE "
      << 4 * se_coarse;
  const double global = temperature + flow_energy;
  const double se_global = std::sqrt((temperature * temperature + 2 * temperature * flow_energy) /
                                     static_cast<double>(n));
  EXPECT_NEAR(r.temperature[0], global, 4 * se_global)
      << "global T " << r.temperature[0] << " vs T + flow " << global << ", 4 SE " << 4 * se_global;
  EXPECT_EQ(r.time[0], 0.0);
  EXPECT_EQ(r.collisions[0], 0.0);
  // The guard's window follows the mean free time tau1 sqrt(T1/T) of the sampled temperature.
  EXPECT_NEAR(guard.window(), 1e-6 * std::sqrt(0.5 / r.temperature[0]), 1e-18);
}
