// Fast checks of the equilibrium scenario (label "unit"; the long versions are in
// equilibrium_validate.cpp). Small elastic gases in periodic boxes against kinetic theory and
// exact identities, with tolerances from the ensemble statistics; energy bookkeeping with
// dissipation; the overlap audit; reproducibility across seeds, jobs and realization ranges.
// Units: lengths lambda1, speeds u_rms1, times tau1; T = u_rms^2/2 (T1 = 1/2).
#include "scenario/equilibrium.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "equilibrium_helpers.hpp"
#include "scenario/summary_stats.hpp"
#include "theory/eos.hpp"

using namespace hardshock;
using namespace hardshock::testing;

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();

// |Z_Henderson - Z_true| bound: deviation from the accurate Kolafa-Rottner EOS plus its own
// accuracy (see equilibrium_validate.cpp for the numbers).
double henderson_z_model_error(double eta) {
  const double zkr = theory::kolafa_rottner_z(eta);
  return std::abs(henderson_z(eta) - zkr) + 1e-4 * (zkr - 1);
}
}  // namespace

TEST(EquilibriumSmall, ContactValueEosVirialIdentityAndKurtosis) {
  EqParams p;
  p.eta = 0.3;
  p.n = 1000;
  p.thermalize = 20;
  p.duration = 200;
  p.realizations = 8;
  p.sampling = 0.5;
  p.seed = 3;
  const auto runs = run_each(equilibrium_config(p));

  const Stat ratio = stat_of_key(runs, "collision_frequency_ratio");
  const double b2 = henderson_b2(p.eta);
  const double tol_ratio = 4 * ratio.se + henderson_z_model_error(p.eta) / (2 * p.eta);
  EXPECT_NEAR(ratio.mean, b2, tol_ratio)
      << "omega/omega_B = " << ratio.mean << " +- " << ratio.se << " vs Henderson b2 " << b2;
  const Stat z = stat_of_key(runs, "compressibility");
  const double zh = henderson_z(p.eta);
  EXPECT_NEAR(z.mean, zh, 4 * z.se + henderson_z_model_error(p.eta))
      << "Z = " << z.mean << " +- " << z.se << " vs Henderson " << zh;

  // Z - 1 = 2 eta g: exact up to the sampling of <|g_n|> over the run's collisions
  // (equilibrium_helpers.hpp); 4 x (2 x Rayleigh sd) per realization, 4 se for the mean.
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const double c = runs[k].at("collisions").get<double>();
    const double res = virial_identity_residual(runs[k]);
    EXPECT_LE(std::abs(res), 8 * kRayleighRelSd / std::sqrt(c))
        << "realization " << k << ": relative residual " << res << " over " << c << " collisions";
  }
  const Stat res = stat_of(runs, virial_identity_residual);
  EXPECT_NEAR(res.mean, 0.0, 4 * res.se) << "mean residual " << res.mean << " +- " << res.se;

  const Stat kurt = stat_of_key(runs, "velocity_kurtosis");
  const double expected_kurt = 2.0 * (p.n - 1) / p.n;  // microcanonical, zero momentum
  EXPECT_NEAR(kurt.mean, expected_kurt, 4 * kurt.se)
      << "kurtosis " << kurt.mean << " +- " << kurt.se;

  // One collision per disk per tau1 by the choice of units, on average b2_true/b2_H ~ 1.
  const Stat coll = stat_of_key(runs, "collisions");
  const double expected_coll = 0.5 * p.n * p.duration * ratio.mean / b2;
  EXPECT_NEAR(coll.mean, expected_coll, 1e-9 * expected_coll + 1.0);
}

TEST(EquilibriumSmall, AuditFindsNoOverlapAndEnergyIsConserved) {
  EqParams p;
  p.eta = 0.5;
  p.n = 500;
  p.thermalize = 5;
  p.duration = 200;
  p.realizations = 1;
  p.sampling = 0.5;
  RunOptions opt;
  opt.check = true;
  const nlohmann::json s = run_equilibrium(equilibrium_config(p), opt);
  EXPECT_EQ(s.at("overlap_problems").get<double>(), 0.0);
  const double c = s.at("collisions").get<double>();
  EXPECT_GT(c, 0.5 * p.n * p.duration * 0.9);
  // Worst-case linear accumulation of a few ulps per collision of pair energy ~2T over E = N T.
  EXPECT_LT(std::abs(s.at("energy_residual").get<double>()), 8 * kEps * c / (0.5 * p.n) + 1e-14);
  EXPECT_LT(s.at("max_momentum_per_disk").get<double>(), 1e-12);
}

TEST(EquilibriumSmall, DissipatedEnergyBalancesTheKineticEnergyLost) {
  // Inelastic gases cool; the summary's energy_residual = (E1 - E0 + dissipated)/E0 must stay
  // at round-off whatever the rule.
  struct Rule {
    const char* model;
    double eps, threshold;
  };
  for (const Rule r :
       {Rule{"restitution", 0.8, 0.0}, Rule{"activated", 0.5, 1.5}, Rule{"tc", 0.7, 0.0}}) {
    EqParams p;
    p.eta = 0.1;
    p.n = 800;
    p.thermalize = 1;
    p.duration = 5;
    p.realizations = 1;
    p.model = r.model;
    p.restitution = r.eps;
    p.threshold = r.threshold;
    const nlohmann::json s = run_equilibrium(equilibrium_config(p), RunOptions{});
    const double diss = s.at("energy_dissipated").get<double>();
    EXPECT_GT(diss, 0.0) << r.model;
    EXPECT_GT(s.at("activated_collisions").get<double>(), 0.0) << r.model;
    EXPECT_LT(std::abs(s.at("energy_residual").get<double>()), 1e-12)
        << r.model << ": residual " << s.at("energy_residual").get<double>() << " with " << diss
        << " dissipated";
    EXPECT_LT(s.at("temperature").get<double>(), 0.5) << r.model << " did not cool";
  }
}

TEST(EquilibriumSmall, ActivatedFractionAtUnitRestitution) {
  EqParams p;
  p.eta = 0.05;
  p.n = 1000;
  p.thermalize = 10;
  p.duration = 100;
  p.realizations = 8;
  p.sampling = 1.0;
  p.model = "activated";
  p.restitution = 1.0;
  p.threshold = 1.5;
  RunOptions opt;
  opt.jobs = 2;
  const nlohmann::json s = run_equilibrium(equilibrium_config(p), opt);
  const double t = s.at("temperature").get<double>();
  const double y = p.threshold * p.threshold / (2 * 2 * t);  // u_rms^2 = 2 T
  const double f = s.at("activated_fraction").get<double>();
  const double se = s.at("activated_fraction_stderr").get<double>();
  // PHYSICS.md: exp(-y); finite-N microcanonical tail allowance y^2/(2N) relative.
  EXPECT_NEAR(f, std::exp(-y), 4 * se + std::exp(-y) * y * y / (2.0 * p.n))
      << "activated fraction " << f << " +- " << se << " vs exp(-y) = " << std::exp(-y);
  EXPECT_EQ(s.at("energy_dissipated").get<double>(), 0.0);
  EXPECT_NEAR(s.at("activated_fraction").get<double>(),
              s.at("activated_collisions").get<double>() / s.at("collisions").get<double>(), 1e-12);
}

TEST(EquilibriumSmall, EnsembleEqualsItsRealizationsRunOneByOne) {
  EqParams p;
  p.eta = 0.2;
  p.n = 400;
  p.thermalize = 5;
  p.duration = 10;
  p.realizations = 4;
  const Config cfg = equilibrium_config(p);
  RunOptions two;
  two.jobs = 2;
  const nlohmann::json all = run_equilibrium(cfg, two);
  const auto singles = run_each(cfg);
  EXPECT_EQ(all.at("realizations").get<int>(), 4);
  for (const char* key :
       {"collisions", "compressibility", "collision_frequency_ratio", "velocity_kurtosis"}) {
    // The ensemble reduction is in realization order: bit-identical to reducing the singles.
    const Stat st = stat_of_key(singles, key);
    EXPECT_EQ(all.at(key).get<double>(), st.mean) << key;
    EXPECT_NEAR(all.at(std::string(key) + "_stderr").get<double>(), st.se,
                1e-12 * std::abs(st.mean))
        << key;
  }
  double total = 0;
  for (const auto& r : singles) total += r.at("collisions").get<double>();
  EXPECT_EQ(all.at("collisions_total").get<double>(), total);
}

TEST(EquilibriumSmall, SameSeedSameSummaryDifferentSeedDifferent) {
  EqParams p;
  p.eta = 0.2;
  p.n = 500;
  p.thermalize = 5;
  p.duration = 10;
  p.realizations = 3;
  p.model = "activated";
  p.restitution = 0.9;
  p.threshold = 2.0;
  const Config cfg = equilibrium_config(p);
  RunOptions one, two;
  two.jobs = 2;
  nlohmann::json a = run_equilibrium(cfg, one), b = run_equilibrium(cfg, two),
                 c = run_equilibrium(cfg, one);
  for (auto* j : {&a, &b, &c}) *j = without_wall_clock(*j);
  EXPECT_EQ(a, c);
  EXPECT_EQ(a, b) << "jobs 1 vs 2";
  p.seed = 2;
  const nlohmann::json d = run_equilibrium(equilibrium_config(p), one);
  EXPECT_NE(a.at("compressibility"), d.at("compressibility"));
}

// Options that only observe the run (the overlap audit of `--check`, and the progress line that
// `hardshock run` switches on whenever stderr is a terminal) must not change its physics: the
// config alone determines the summary. (Found failing: every system event synchronises all
// disks, which re-rounds their positions, and may trigger a clock rebase, so an extra observer
// changes the trajectory at round-off level and, the dynamics being chaotic, the results.)
TEST(EquilibriumSmall, ObserversDoNotChangeThePhysics) {
  EqParams p;
  p.eta = 0.2;
  p.n = 400;
  p.thermalize = 3;
  p.duration = 80;  // past the engine's clock rebase (64 tau1)
  p.realizations = 1;
  p.sampling = 0.5;
  const Config cfg = equilibrium_config(p);
  auto physics = [](const nlohmann::json& s) { return without_wall_clock(s); };
  RunOptions plain, checked, progress;
  checked.check = true;
  progress.progress = ProgressMode::Lines;
  const nlohmann::json a = physics(run_equilibrium(cfg, plain));
  const nlohmann::json b = physics(run_equilibrium(cfg, checked));
  const nlohmann::json c = physics(run_equilibrium(cfg, progress));
  EXPECT_EQ(b.at("overlap_problems").get<double>(), 0.0);
  EXPECT_EQ(a.at("compressibility"), b.at("compressibility")) << "--check changed the run";
  EXPECT_EQ(a.at("collisions"), b.at("collisions")) << "--check changed the run";
  EXPECT_EQ(a.at("compressibility"), c.at("compressibility"))
      << "the progress line changed the run";
  EXPECT_EQ(a.at("collisions"), c.at("collisions")) << "the progress line changed the run";
}
