// Validation of the equilibrium scenario against kinetic theory and exact identities (label
// "validate", `make validate`; minutes). Elastic disks, periodic square box, lattice start,
// ensembles of independent realizations. Units: lengths lambda1, speeds u_rms1, times tau1,
// T = u_rms^2/2 (T1 = 1/2). Every comparison prints the measured value, its standard error
// and the expected value; tolerances are 4 standard errors of the ensemble mean plus, where a
// model (not an identity) is the reference, that model's documented error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>

#include "equilibrium_helpers.hpp"
#include "scenario/equilibrium.hpp"
#include "scenario/summary_stats.hpp"
#include "theory/eos.hpp"

using namespace hardshock;
using namespace hardshock::testing;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Model error of Henderson's EOS (and so of b2 = (Z_H - 1)/(2 eta)) at density eta, as a bound
// on |Z_H - Z_true|. Henderson (Mol. Phys. 30, 971 (1975)) has the exact second virial
// coefficient and nearly the third (its eta^2 coefficient is 25/8 = 3.125 against the exact
// 4 B3/B2^2 = 4 (4/3 - sqrt(3)/pi) = 3.12802), so its error is ~0.003 eta^2 at low density
// (4e-7 at eta = 0.012, 3e-5 at 0.1) and grows to +0.14% at eta = 0.4 (5e-3 in the contact
// value, several standard errors of these runs) and +2.2% at 0.65, where it is too stiff. We take
// the deviation from the accurate hard-disk EOS of Kolafa & Rottner (Mol. Phys. 104, 3435 (2006),
// exact virial coefficients B2..B7 and MD up to the hexatic transition; theory/eos.hpp) plus that
// reference's own accuracy, 1e-4 (Z - 1).
double henderson_z_model_error(double eta) {
  const double zkr = theory::kolafa_rottner_z(eta);
  return std::abs(henderson_z(eta) - zkr) + 1e-4 * (zkr - 1);
}

// Microcanonical (fixed E, zero total momentum) kurtosis of one disk's peculiar speed:
// velocities uniform on a sphere in 2(N - 1) dimensions give <u^4>/<u^2>^2 = 2 m/(m + 2),
// m = 2(N - 1), i.e. 2 (N - 1)/N (the 2D Maxwellian's 2 for N -> infinity).
double microcanonical_kurtosis(double n) {
  return 2 * (n - 1) / n;
}

void report(const char* what, double eta, double measured, double se, double expected, double tol) {
  std::printf("  [eta %.3f] %-28s measured %.7f +- %.2e  expected %.7f  |diff| %.2e  tol %.2e\n",
              eta, what, measured, se, expected, std::abs(measured - expected), tol);
}

}  // namespace

// ------------------------------------------------------------------ density series

struct DensityCase {
  double eta;
  double thermalize;  // tau1: the square-lattice start must melt and forget its speeds
};

class EquilibriumDensity : public ::testing::TestWithParam<DensityCase> {};

// Collision frequency over Boltzmann (= contact value g) vs Henderson's b2, compressibility vs
// Henderson's Z, the exact virial identity Z - 1 = 2 eta g per realization, the kurtosis, and
// conservation, at eta = 0.012 (the paper's gas), 0.1 and 0.4.
TEST_P(EquilibriumDensity, HendersonContactValueAndEosVirialIdentityKurtosis) {
  const DensityCase dc = GetParam();
  EqParams p;
  p.eta = dc.eta;
  p.n = 4000;
  p.thermalize = dc.thermalize;
  p.duration = 300;     // 6e5 collisions per realization (N/2 per tau1)
  p.realizations = 16;  // enough for the standard error itself to be reliable (4 se ~ p = 1e-3)
  p.sampling = 1.0;
  p.seed = 11;
  const auto runs = run_each(equilibrium_config(p));
  const double eta = dc.eta;

  // Collision frequency ratio = g(eta) exactly (Enskog, equilibrium); Henderson's b2 models g.
  const Stat ratio = stat_of_key(runs, "collision_frequency_ratio");
  const double b2 = henderson_b2(eta);
  const double tol_ratio = 4 * ratio.se + henderson_z_model_error(eta) / (2 * eta);
  report("collision_frequency_ratio", eta, ratio.mean, ratio.se, b2, tol_ratio);
  EXPECT_NEAR(ratio.mean, b2, tol_ratio)
      << "collision frequency / omega_B = " << ratio.mean << " +- " << ratio.se << ", Henderson b2("
      << eta << ") = " << b2;

  const Stat z = stat_of_key(runs, "compressibility");
  const double zh = henderson_z(eta);
  const double tol_z = 4 * z.se + henderson_z_model_error(eta);
  report("compressibility", eta, z.mean, z.se, zh, tol_z);
  EXPECT_NEAR(z.mean, zh, tol_z) << "Z = " << z.mean << " +- " << z.se << ", Henderson Z(" << eta
                                 << ") = " << zh;

  // The identity per realization: its residual is the sampling error of <|g_n|> over the run's
  // C collisions (equilibrium_helpers.hpp), relative sd 0.5227/sqrt(C) for independent impacts.
  // Successive impacts of a disk share its speed, which inflates that by a factor measured at
  // 1.3-1.5 for these runs; we allow 2, and 4 such standard deviations.
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const double res = virial_identity_residual(runs[k]);
    const double c = runs[k].at("collisions").get<double>();
    const double tol = 4 * 2 * kRayleighRelSd / std::sqrt(c);
    EXPECT_LE(std::abs(res), tol) << "realization " << k
                                  << ": (Z - 1 - 2 eta ratio)/(Z - 1) = " << res << " over " << c
                                  << " collisions, allowed " << tol;
  }
  // And with no inflation assumption: the ensemble mean of the residual is zero within 4 se.
  const Stat res = stat_of(runs, virial_identity_residual);
  report("virial identity residual", eta, res.mean, res.se, 0.0, 4 * res.se);
  EXPECT_NEAR(res.mean, 0.0, 4 * res.se)
      << "mean relative residual of Z - 1 = 2 eta g: " << res.mean << " +- " << res.se;

  const Stat kurt = stat_of_key(runs, "velocity_kurtosis");
  const double k_expected = microcanonical_kurtosis(static_cast<double>(p.n));
  report("velocity_kurtosis", eta, kurt.mean, kurt.se, k_expected, 4 * kurt.se);
  EXPECT_NEAR(kurt.mean, k_expected, 4 * kurt.se) << "kurtosis " << kurt.mean << " +- " << kurt.se;

  for (const auto& r : runs) {
    // Elastic, periodic: E and P conserved to round-off; T = E/N = 1/2 exactly from the start.
    EXPECT_NEAR(r.at("temperature").get<double>(), 0.5, 1e-12);
    EXPECT_LT(std::abs(r.at("energy_residual").get<double>()), 1e-11);
    EXPECT_LT(r.at("max_momentum_per_disk").get<double>(), 1e-12);
    EXPECT_EQ(r.at("energy_dissipated").get<double>(), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Henderson, EquilibriumDensity,
                         ::testing::Values(DensityCase{0.012, 20.0}, DensityCase{0.1, 30.0},
                                           DensityCase{0.4, 100.0}),
                         [](const auto& info) {
                           return "eta" +
                                  std::to_string(static_cast<int>(info.param.eta * 1000 + 0.5));
                         });

// Dense fluid, eta = 0.65 (below the liquid-hexatic coexistence at 0.700): Henderson is 2.2%
// too stiff here, so compare with the accurate dense EOS of Kolafa & Rottner (theory/eos.hpp),
// whose MD-based accuracy we take as 1e-4 (Z - 1); plus, for the finite box, an O(1/N)
// finite-size allowance of (Z - 1)/N.
TEST(EquilibriumDense, CompressibilityAndContactValueAgainstKolafaRottner) {
  const double eta = 0.65;
  ASSERT_LE(eta, theory::kDenseEosEtaMax);
  const double zkr = theory::kolafa_rottner_z(eta);
  ASSERT_TRUE(std::isfinite(zkr));
  EqParams p;
  p.eta = eta;
  p.n = 4000;
  p.thermalize = 500;  // the square lattice must melt: ~500 collisions per disk
  p.duration = 300;
  p.realizations = 12;
  p.sampling = 1.0;
  p.seed = 12;
  const auto runs = run_each(equilibrium_config(p));
  const double model = 1e-4 * (zkr - 1) + (zkr - 1) / static_cast<double>(p.n);

  const Stat z = stat_of_key(runs, "compressibility");
  const double tol_z = 4 * z.se + model;
  report("compressibility (KR)", eta, z.mean, z.se, zkr, tol_z);
  EXPECT_NEAR(z.mean, zkr, tol_z) << "Z = " << z.mean << " +- " << z.se << ", Kolafa-Rottner "
                                  << zkr;

  const Stat ratio = stat_of_key(runs, "collision_frequency_ratio");
  const double g = theory::dense_contact_value(eta);
  const double tol_g = 4 * ratio.se + model / (2 * eta);
  report("collision_frequency_ratio", eta, ratio.mean, ratio.se, g, tol_g);
  EXPECT_NEAR(ratio.mean, g, tol_g)
      << "omega/omega_B = " << ratio.mean << " +- " << ratio.se << ", KR contact value " << g;
  // Henderson is measurably wrong here: the test can tell the two EOS apart.
  EXPECT_GT(std::abs(z.mean - henderson_z(eta)), 4 * z.se);

  const Stat res = stat_of(runs, virial_identity_residual);
  report("virial identity residual", eta, res.mean, res.se, 0.0, 4 * res.se);
  EXPECT_NEAR(res.mean, 0.0, 4 * res.se);
  const Stat kurt = stat_of_key(runs, "velocity_kurtosis");
  EXPECT_NEAR(kurt.mean, microcanonical_kurtosis(static_cast<double>(p.n)), 4 * kurt.se)
      << "kurtosis " << kurt.mean << " +- " << kurt.se;
}

// ------------------------------------------------------------------ conservation

// Over 1e7 elastic collisions with the overlap audit on (`--check`): no overlap, no disk outside
// its cell, and the energy conserved to round-off. Bound: every collision changes its pair's
// energy (~2T = 1) by a few ulps; in the worst case these add up linearly, 8 eps C (2T) / E,
// E = N T; plus the summation error of E itself.
TEST(EquilibriumConservation, EnergyToRoundOffOverTenMillionCollisionsWithAudit) {
  EqParams p;
  p.eta = 0.4;
  p.n = 2000;
  p.thermalize = 10;
  p.duration = 10050;  // N/2 collisions per tau1: just over 1e7
  p.realizations = 1;
  p.sampling = 1.0;  // the audit runs every sampling interval
  RunOptions opt;
  opt.check = true;
  const nlohmann::json s = run_equilibrium(equilibrium_config(p), opt);
  const double c = s.at("collisions").get<double>();
  ASSERT_GE(c, 1e7);
  EXPECT_EQ(s.at("overlap_problems").get<double>(), 0.0);
  const double e = 0.5 * static_cast<double>(p.n);
  const double bound = 8 * kEps * c * 1.0 / e + 4 * kEps * std::log2(static_cast<double>(p.n));
  const double residual = s.at("energy_residual").get<double>();
  std::printf("  energy residual %.3e over %.0f collisions (bound %.3e)\n", residual, c, bound);
  EXPECT_LT(std::abs(residual), bound)
      << "relative energy drift " << residual << " over " << c << " collisions";
  EXPECT_LT(s.at("max_momentum_per_disk").get<double>(), 1e-12);
}

// ------------------------------------------------------------------ activation statistics

// With collision.model = activated and eps = 1 the dynamics stays elastic but the impacts with
// |g_n| >= u* are counted. PHYSICS.md: their fraction is exp(-y), y = u*^2 / (2 u_rms^2); exact
// in equilibrium at any density (the contact pair distribution factorises, the impact speed is
// Rayleigh distributed). Allowance for the finite microcanonical system: the tail of the pair
// energy distribution is suppressed by ~ exp(-y^2/(2N)), i.e. a relative y^2/(2N).
TEST(EquilibriumActivation, ActivatedFractionIsExpMinusY) {
  for (const double ustar : {1.5, 2.5}) {
    EqParams p;
    p.eta = 0.1;
    p.n = 4000;
    p.thermalize = 20;
    p.duration = 100;
    p.realizations = 8;
    p.sampling = 1.0;
    p.model = "activated";
    p.restitution = 1.0;
    p.threshold = ustar;
    p.seed = 13;
    RunOptions opt;
    opt.jobs = 2;
    const nlohmann::json s = run_equilibrium(equilibrium_config(p), opt);
    const double t = s.at("temperature").get<double>();
    const double y = ustar * ustar / (2 * 2 * t);  // u_rms^2 = 2 T
    const double expected = std::exp(-y);
    const double f = s.at("activated_fraction").get<double>();
    const double se = s.at("activated_fraction_stderr").get<double>();
    const double tol = 4 * se + expected * y * y / (2.0 * p.n);
    std::printf(
        "  [u* %.1f] activated fraction %.6f +- %.1e, exp(-y) = %.6f (y = %.4f), tol %.1e\n", ustar,
        f, se, expected, y, tol);
    EXPECT_NEAR(f, expected, tol) << "u* = " << ustar << ": fraction " << f << " +- " << se
                                  << " vs exp(-y) = " << expected;
    EXPECT_GT(s.at("activated_collisions").get<double>(), 1000.0);
    EXPECT_EQ(s.at("energy_dissipated").get<double>(), 0.0);  // eps = 1: counted, not dissipated
    EXPECT_NEAR(t, 0.5, 1e-12);
  }
}

// ------------------------------------------------------------------ determinism

TEST(EquilibriumDeterminism, SameSeedGivesIdenticalSummaryForAnyJobs) {
  EqParams p;
  p.eta = 0.2;
  p.n = 2000;
  p.thermalize = 10;
  p.duration = 50;
  p.realizations = 3;
  p.model = "activated";
  p.restitution = 0.9;
  p.threshold = 2.0;
  p.seed = 5;
  const Config cfg = equilibrium_config(p);
  RunOptions one, two;
  two.jobs = 2;
  nlohmann::json a = run_equilibrium(cfg, one);
  nlohmann::json b = run_equilibrium(cfg, two);
  nlohmann::json a2 = run_equilibrium(cfg, one);
  for (auto* j : {&a, &b, &a2}) *j = without_wall_clock(*j);
  EXPECT_EQ(a, a2) << "same seed, same jobs: summaries differ";
  EXPECT_EQ(a, b) << "same seed, jobs 1 vs 2: summaries differ";
  p.seed = 6;
  nlohmann::json c = run_equilibrium(equilibrium_config(p), one);
  EXPECT_NE(a.at("collisions"), c.at("collisions")) << "a different seed gave the same run";
}
