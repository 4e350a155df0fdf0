// TransverseSampler: the excess variance and the power spectrum of one strip's cell counts on
// gases whose expectation is known exactly (an ideal gas, uniform or with an imposed sinusoidal
// density, placed disk by disk: multinomial cell counts), the S0(eta) correction on a real
// equilibrium hard-disk fluid from the engine, and the zone logic of a full sample.
#include "observe/transverse_sampler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <vector>

#include "engine/lattice_start.hpp"
#include "physics/initial_state.hpp"
#include "synthetic_gas.hpp"

using namespace hardshock;
using std::numbers::pi;
using synthetic::MeanSe;

namespace {

// Probabilities p_j that a disk falls into cell j of ny along [0, ly) for the density
// 1 + a cos(2 pi k y / ly): p_j = 1/ny + a/(2 pi k) [sin(2 pi k y_{j+1}/ly) - sin(2 pi k y_j/ly)].
std::vector<double> cell_probabilities(std::size_t ny, double a, int k) {
  std::vector<double> p(ny);
  for (std::size_t j = 0; j < ny; ++j) {
    const double y0 = static_cast<double>(j) / static_cast<double>(ny);
    const double y1 = static_cast<double>(j + 1) / static_cast<double>(ny);
    p[j] = 1.0 / static_cast<double>(ny) +
           a / (2 * pi * k) * (std::sin(2 * pi * k * y1) - std::sin(2 * pi * k * y0));
  }
  return p;
}

// y of a disk drawn from the density 1 + a cos(2 pi k y / ly) (rejection).
double modulated_y(Rng& rng, double ly, double a, int k) {
  for (;;) {
    const double y = ly * rng.uniform();
    if (rng.uniform() * (1 + a) < 1 + a * std::cos(2 * pi * k * y / ly)) return y;
  }
}

// Cell counts of n disks drawn from that density into ny cells.
std::vector<double> modulated_counts(Rng& rng, std::size_t n, std::size_t ny, double a, int k) {
  std::vector<double> c(ny, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double y = modulated_y(rng, 1.0, a, k);
    c[std::min(ny - 1, static_cast<std::size_t>(y * static_cast<double>(ny)))] += 1;
  }
  return c;
}

// Hard-disk compressibility from PHYSICS.md's Helfand EOS: S0 = kT dn/dp = 1 / d(eta Z)/d eta
// with Z = 1 / (1 - eta)^2, d(eta Z)/d eta = (1 + eta) / (1 - eta)^3.
double helfand_s0(double eta) {
  return (1 - eta) * (1 - eta) * (1 - eta) / (1 + eta);
}

// The same from Henderson's Z = (1 + eta^2/8)/(1 - eta)^2, the more accurate EOS:
// d(eta Z)/d eta = (1 + 3 eta^2/8)/(1 - eta)^2 + 2 (eta + eta^3/8)/(1 - eta)^3.
double henderson_s0(double eta) {
  const double a = 1 - eta;
  return 1 / ((1 + 3 * eta * eta / 8) / (a * a) + 2 * (eta + eta * eta * eta / 8) / (a * a * a));
}

}  // namespace

TEST(TransverseExcessVariance, IdealGasUniformAndModulatedMatchTheirExactExpectation) {
  // n disks placed independently with cell probabilities p_j (multinomial counts): with S0 = 1
  // (eta_per_disk = 0, an ideal gas) the estimator var(c)/mean^2 - 1/mean has the exact mean
  //   ny sum_j (p_j - 1/ny)^2 - (ny/n) sum_j p_j^2,
  // that is -1/n for a uniform gas (the population variance over ny cells misses one of ny
  // degrees of freedom: a bias of -S0/n, about 6 SE here, pinned rather than hidden) and about
  // a^2/2 (less the cell averaging) for a modulation of relative amplitude a. The spectrum has
  // the exact mean |P_k|^2 + (1 - |P_k|^2)/n per mode, P_k = sum_j p_j exp(2 pi i k j/ny).
  constexpr std::size_t kNy = 32, kDisks = 1280, kStripsHere = 2000;
  Rng rng(21);
  for (const double a : {0.0, 0.5}) {
    const int k0 = 4;
    const auto p = cell_probabilities(kNy, a, k0);
    double dev2 = 0, p2 = 0;
    for (double q : p) {
      dev2 += (q - 1.0 / kNy) * (q - 1.0 / kNy);
      p2 += q * q;
    }
    const double n = kDisks;
    const double expected = kNy * dev2 - (kNy / n) * p2;
    MeanSe ev;
    std::vector<MeanSe> spec(kNy / 2);
    for (std::size_t s = 0; s < kStripsHere; ++s) {
      const auto c = modulated_counts(rng, kDisks, kNy, a, k0);
      ev.add(transverse_excess_variance(c, 0.0));
      std::vector<double> one(kNy / 2, 0.0);
      add_transverse_spectrum(c, one);
      for (std::size_t m = 0; m < one.size(); ++m) spec[m].add(one[m]);
    }
    EXPECT_NEAR(ev.mean(), expected, 4 * ev.se())
        << "amplitude " << a << ": mean excess variance " << ev.mean() << " vs exact " << expected
        << ", 4 SE = " << 4 * ev.se();
    for (std::size_t m = 1; m <= kNy / 2; ++m) {
      double re = 0, im = 0;
      for (std::size_t j = 0; j < kNy; ++j) {
        re += p[j] * std::cos(2 * pi * static_cast<double>(m * j) / kNy);
        im += p[j] * std::sin(2 * pi * static_cast<double>(m * j) / kNy);
      }
      const double pk2 = re * re + im * im;
      const double want = pk2 + (1 - pk2) / n;
      EXPECT_NEAR(spec[m - 1].mean(), want, 4 * spec[m - 1].se())
          << "amplitude " << a << ", mode " << m << ": " << spec[m - 1].mean() << " vs exact "
          << want << ", 4 SE = " << 4 * spec[m - 1].se();
    }
  }
}

TEST(TransverseExcessVariance, EquilibriumHardDiskFluidIsZeroOnceS0Corrects) {
  // An elastic hard-disk fluid at eta = 0.25 from the engine (periodic box, 16 x 16 cells of
  // L = 12.8 d, equilibrated for ~10 sound crossings of a cell, 8 snapshots ~1 crossing apart).
  // Cell counts fluctuate by S0(eta) times Poisson, S0 = (1 - eta)^3/(1 + eta) = 0.34, so the
  // raw var/mean^2 - 1/mean is about (S0 - 1)/mean = -0.013; with S0 the excess variance is
  // zero up to two known terms: the -S0/n of the ideal gas (n disks in a strip; added back
  // here) and the cells' boundary. A cell's count variance is N [S0 - (8 n_d / L) int h(r) r^2 dr]
  // (n_d disks per area, h = g - 1), whose excluded-area part (h = -1 inside d) adds at most
  // B = 8 n_d d^3 / (3 L mean) = 0.2 S0/mean at L = 12.8 d (the contact peak of g only lowers it;
  // measured about 0.08 S0/mean); Helfand's S0 is 1.7% above Henderson's. So the residual must
  // lie in [(S0_Henderson - S0)/mean, B], widened by 4 SE of the mean over strips and snapshots.
  constexpr std::size_t kN = 13400, kSide = 16, kSnapshots = 8;
  const double eta = 0.25;
  const SystemGeometry g = make_geometry(kN, eta, 1.0);
  Rng rng(8);
  const Boundaries b{.lx = g.lx, .ly = g.ly, .periodic_x = true, .periodic_y = true};
  Simulation sim(lattice_start(g, rng), g.diameter, b, ElasticRule{});
  const double cell = g.lx / kSide;  // strips and cells of the same size
  ASSERT_NEAR(cell / g.diameter, 12.8, 0.1);
  const double eta_per_disk = eta / (g.number_density * cell * (g.ly / kSide));
  const double mean_free_time = 1.0;  // the geometry's unit: lambda = 1 at u_rms = 1
  sim.run_until(100 * mean_free_time);
  MeanSe corrected, raw;
  for (std::size_t k = 0; k < kSnapshots; ++k) {
    sim.run_until(sim.time() + 10 * mean_free_time);
    std::vector<double> c(kSide * kSide, 0.0);
    for (const Disk& d : sim.disks()) {
      const auto s = std::min<std::size_t>(kSide - 1, static_cast<std::size_t>(d.x / cell));
      const auto j = std::min<std::size_t>(kSide - 1, static_cast<std::size_t>(d.y / cell));
      c[s * kSide + j] += 1;
    }
    for (std::size_t s = 0; s < kSide; ++s) {
      const std::span<const double> strip(c.data() + s * kSide, kSide);
      double n = 0;
      for (double v : strip) n += v;
      const double strip_eta = n / kSide * eta_per_disk;
      corrected.add(transverse_excess_variance(strip, eta_per_disk) + helfand_s0(strip_eta) / n);
      raw.add(transverse_excess_variance(strip, 0.0) + helfand_s0(strip_eta) / n);
    }
  }
  const double mean_count = static_cast<double>(kN) / (kSide * kSide);
  const double d3 = g.diameter * g.diameter * g.diameter;
  const double boundary = 8 * g.number_density * d3 / (3 * cell * mean_count);
  const double lower = (henderson_s0(eta) - helfand_s0(eta)) / mean_count;
  EXPECT_GT(corrected.mean(), lower - 4 * corrected.se())
      << "excess variance + S0/n of the hard-disk fluid " << corrected.mean() << " below " << lower
      << " - 4 SE (4 SE = " << 4 * corrected.se() << ")";
  EXPECT_LT(corrected.mean(), boundary + 4 * corrected.se())
      << "excess variance + S0/n of the hard-disk fluid " << corrected.mean()
      << " above the boundary term " << boundary << " + 4 SE (4 SE = " << 4 * corrected.se() << ")";
  // Without S0 the same data read as strongly ordered: the correction is what is tested.
  EXPECT_LT(raw.mean(), lower - 20 * corrected.se())
      << "raw excess variance " << raw.mean()
      << " vs (S0 - 1)/mean = " << (helfand_s0(eta) - 1) / mean_count << ", SE " << corrected.se();
}

TEST(TransverseSampler, ZoneIsPistonToOneStripShortOfTheFrontAndTheModulationIsFound) {
  // Piston frame, piston at rest at x = 0: the shocked gas (mean u = u_p) fills x < 5 and the
  // gas ahead (at rest) 5 <= x < 20. Strips of w = 0.5: the u_p/2 crossing is at 5.0 exactly, so
  // the zone is strips 0..8. They carry a density 1 + 0.5 cos(2 pi 4 y/ly); strip 9 (inside the
  // moving gas, next to the front) a mode-2 modulation that must not count. The sample's excess
  // variance and spectrum are the means of the per-strip values over the zone, the dominant
  // wavelength is ly/4.
  const double w = 0.5, h = 0.5, lx = 20.0, ly = 16.0, up = 2.0;
  constexpr std::size_t kPerStrip = 1280, kZone = 9;
  constexpr int kMode = 4;
  Rng rng(4);
  std::vector<Disk> disks;
  std::vector<std::vector<double>> zone_counts(kZone, std::vector<double>(32, 0.0));
  for (std::size_t s = 0; s < 40; ++s) {
    const bool moving = s < 10;
    const double a = s < kZone ? 0.5 : (s == kZone ? 0.9 : 0.0);
    const int mode = s == kZone ? 2 : kMode;
    for (std::size_t i = 0; i < kPerStrip; ++i) {
      const double x = (static_cast<double>(s) + 0.05 + 0.9 * rng.uniform()) * w;
      const double y = modulated_y(rng, ly, a, mode);
      disks.push_back(synthetic::disk(x, y, moving ? up : 0.0, 0.0));
      if (s < kZone)
        zone_counts[s][std::min<std::size_t>(31, static_cast<std::size_t>(y / h))] += 1;
    }
  }
  Simulation sim(std::move(disks), synthetic::kTinyDiameter, synthetic::box(lx, ly), ElasticRule{});
  TransverseSampler sampler(0.0, 1.0, 1, w, h, lx, ly, up, 0.5 * kPerStrip, 0.0);
  sampler.execute(sim);
  const TransverseRecord r = sampler.take();
  ASSERT_EQ(r.modes, 16u);
  EXPECT_NEAR(r.zone_width[0], 5.0, 1e-12);
  EXPECT_EQ(r.dominant_wavelength[0], ly / kMode);
  double ev = 0;
  std::vector<double> spec(r.modes, 0.0);
  for (const auto& c : zone_counts) {
    ev += transverse_excess_variance(c, 0.0);
    add_transverse_spectrum(c, spec);
  }
  EXPECT_DOUBLE_EQ(r.excess_variance[0], ev / kZone) << "mean over the 9 zone strips";
  for (std::size_t m = 0; m < r.modes; ++m)
    EXPECT_DOUBLE_EQ(r.spectrum[m], spec[m] / kZone) << "mode " << m + 1;
  // About a^2/2 = 0.125 less the cell averaging; mode 4's power about (a/2)^2.
  EXPECT_GT(r.excess_variance[0], 0.08);
  EXPECT_GT(r.spectrum[kMode - 1], 0.04);
}

TEST(TransverseSampler, NoMovingGasMeansNoZoneAndNoNumbers) {
  // Gas at rest everywhere: no strip crosses u_p/2, so nothing is recorded (NaN, zero spectrum).
  Rng rng(2);
  std::vector<Disk> disks;
  for (std::size_t i = 0; i < 4000; ++i)
    disks.push_back(synthetic::disk(20.0 * rng.uniform(), 16.0 * rng.uniform()));
  Simulation sim(std::move(disks), synthetic::kTinyDiameter, synthetic::box(20.0, 16.0),
                 ElasticRule{});
  TransverseSampler sampler(0.0, 1.0, 1, 0.5, 0.5, 20.0, 16.0, 2.0, 10.0, 0.0);
  sampler.execute(sim);
  const TransverseRecord r = sampler.take();
  EXPECT_TRUE(std::isnan(r.zone_width[0]));
  EXPECT_TRUE(std::isnan(r.excess_variance[0]));
  EXPECT_TRUE(std::isnan(r.dominant_wavelength[0]));
  for (double v : r.spectrum) EXPECT_EQ(v, 0.0);
}
