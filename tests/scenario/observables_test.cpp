// The observables in the equilibrium and cooling scenarios (observe/registry.cpp, driven by
// observe/observable_set): the exact identity g(d+) = collision frequency / Boltzmann's in an
// elastic hard-disk gas at eta = 0.4, Maxwell-Boltzmann bin by bin and a2 in the same run,
// DIR/observables.h5, and that observables only read the run (every other output unchanged).
// Units: lengths lambda1 (g(r) in diameters d), speeds u_rms1 (c in v_T), times tau1.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "../observe/synthetic_gas.hpp"
#include "equilibrium_helpers.hpp"
#include "io/atomic_file.hpp"
#include "io/hdf5.hpp"
#include "scenario/cooling.hpp"
#include "scenario/equilibrium.hpp"
#include "scenario/summary_stats.hpp"
#include "theory/eos.hpp"
#include "theory/maxwell.hpp"

namespace fs = std::filesystem;
using namespace hardshock;
using namespace hardshock::testing;
using synthetic::t2_mean;
using synthetic::t2_sd;

namespace {

class ObservablesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("hardshock_observables_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::vector<double> read(const fs::path& file, const std::string& name) {
  auto f = io::h5::File::open_read(file);
  return f.open_dataset(name).read<double>().data;
}

// The summary without wall-clock keys and without the observables' own keys.
nlohmann::json without_observables(nlohmann::json s) {
  s = without_wall_clock(std::move(s));
  for (auto* o : {&s, &s["per_realization"]})  // the summary, and its per-realization table
    for (auto it = o->begin(); it != o->end();)
      if (it.key().rfind("pair_correlation", 0) == 0 ||
          it.key().rfind("velocity_distribution", 0) == 0)
        it = o->erase(it);
      else
        ++it;
  return s;
}

// A cooling run: the equilibrium config's keys (all set explicitly) under scenario "cooling".
Config cooling_config(std::int64_t n, double eta, double eps, double duration,
                      std::int64_t realizations) {
  EqParams p;
  p.n = n;
  p.eta = eta;
  p.model = "restitution";
  p.restitution = eps;
  p.duration = duration;
  p.realizations = realizations;
  p.thermalize = 10;
  Config cfg = equilibrium_config(p);
  cfg.set("scenario=cooling");
  cfg.validate();
  return cfg;
}

RunOptions jobs2(const Config& cfg) {
  RunOptions opt;
  opt.jobs = 2;
  opt.end_realization = cfg.integer("run.realizations");
  return opt;
}

}  // namespace

TEST_F(ObservablesTest, ContactValueEqualsTheCollisionFrequencyRatioAtEta04) {
  // Elastic hard disks in equilibrium: the collision frequency is g(d+) times Boltzmann's, an
  // exact identity. Both numbers come from the same 8 realizations of N = 2000 at eta = 0.4:
  // the contact value from g(r) (quadratic fit over 5 bins of 0.02 d, extrapolated to d), the
  // ratio from the collision count. Measured: 2.2889 +- 0.0043 vs 2.2865 +- 0.0012.
  EqParams p;
  p.eta = 0.4;
  p.n = 2000;
  p.thermalize = 20;
  p.duration = 200;
  p.realizations = 8;
  p.sampling = 0.5;
  Config cfg = equilibrium_config(p);
  cfg.set("observe.list=pair_correlation, velocity_distribution");
  cfg.set("observe.pair_correlation.interval=0.5");
  cfg.set("observe.velocity_distribution.interval=0");  // = sampling.interval
  nlohmann::json s;
  {
    io::OutputDir dir(dir_);
    s = run_equilibrium(cfg, jobs2(cfg), dir);
    dir.keep();
  }
  const double g = s.at("pair_correlation_contact"), g_se = s.at("pair_correlation_contact_stderr");
  const double w = s.at("collision_frequency_ratio"),
               w_se = s.at("collision_frequency_ratio_stderr");
  const double se = std::hypot(g_se, w_se);
  EXPECT_NEAR(g, w, 4 * se) << "g(d+) from g(r) = " << g << " +- " << g_se
                            << ", collision frequency ratio = " << w << " +- " << w_se;
  // And against the equation of state: Kolafa-Rottner (accurate to ~1e-4 in Z) and Henderson
  // (off by |b2_H - g_KR|).
  const double kr = theory::dense_contact_value(p.eta), henderson = theory::enskog_b2(p.eta);
  EXPECT_NEAR(g, kr, 4 * g_se + 1e-4 / (2 * p.eta))
      << "g(d+) = " << g << " +- " << g_se << " vs Kolafa-Rottner " << kr;
  EXPECT_NEAR(g, henderson, 4 * g_se + std::abs(henderson - kr))
      << "g(d+) = " << g << " +- " << g_se << " vs Henderson " << henderson;

  // The same run's velocities: Maxwell-Boltzmann bin by bin (|c| < 2.5), t = (f - f_MB)/se with
  // R - 1 = 7 degrees of freedom, the mean t^2 against the Student t moments.
  const fs::path h5 = dir_ / "observables.h5";
  ASSERT_TRUE(fs::exists(h5));
  const double nu = static_cast<double>(p.realizations - 1);
  for (const std::string axis : {"component", "speed"}) {
    const std::string grp = "velocity_distribution/" + axis;
    const auto c = read(h5, grp + "/c"), f = read(h5, grp + "/density"),
               f_se = read(h5, grp + "/density_stderr"), mb = read(h5, grp + "/maxwell_bin_mean");
    double chi2 = 0, m = 0;
    for (std::size_t b = 0; b < c.size(); ++b) {
      if (std::abs(c[b]) > 2.5) continue;
      chi2 += (f[b] - mb[b]) * (f[b] - mb[b]) / (f_se[b] * f_se[b]);
      m += 1;
    }
    const double tol = 4 * t2_sd(nu) / std::sqrt(m);
    EXPECT_NEAR(chi2 / m, t2_mean(nu), tol)
        << axis << ": chi2/dof " << chi2 / m << ", expected " << t2_mean(nu) << " +- " << tol;
  }
  // a2: -1/N at fixed energy and zero momentum (the kurtosis 2 (N - 1)/N), within 4 SE; and,
  // sampled at the same times as the kurtosis of a gas whose T is constant, exactly K/2 - 1.
  const double a2 = s.at("velocity_distribution_a2"),
               a2_se = s.at("velocity_distribution_a2_stderr");
  const double micro = -1.0 / static_cast<double>(p.n);
  EXPECT_NEAR(a2, micro, 4 * a2_se) << "a2 = " << a2 << " +- " << a2_se << " vs " << micro;
  const double k = s.at("velocity_kurtosis");
  EXPECT_NEAR(a2, k / 2 - 1, 1e-9) << "a2 " << a2 << " vs kurtosis/2 - 1 = " << k / 2 - 1;

  // The file: provenance, one group per observable, units.
  auto f = io::h5::File::open_read(h5);
  EXPECT_TRUE(f.has_attr("hardshock_version"));
  EXPECT_EQ(f.attr_string("scenario"), "equilibrium");
  EXPECT_EQ(f.open_dataset("pair_correlation/g").attr_string("units"), "-");
  EXPECT_EQ(f.open_group("pair_correlation").attr<std::int64_t>("realizations").at(0), 8);
}

TEST_F(ObservablesTest, ObservablesOnlyReadTheRun) {
  // With observe.list = "none" and with the default observables, every other output is the
  // same: the equilibrium summary, and the cooling summary and cooling.h5.
  EqParams p;
  p.eta = 0.3;
  p.n = 500;
  p.thermalize = 5;
  p.duration = 20;
  p.realizations = 3;
  p.model = "restitution";
  p.restitution = 0.95;
  Config with = equilibrium_config(p), none = with;
  none.set("observe.list=none");
  with.set("observe.pair_correlation.interval=0.3");  // samples between the other events' times
  EXPECT_EQ(without_observables(run_equilibrium(with, jobs2(with))),
            without_observables(run_equilibrium(none, jobs2(none))));

  Config cw = cooling_config(800, 0.2, 0.8, 10, 2), cn = cw;
  cn.set("observe.list=none");
  nlohmann::json sw, sn;
  {
    io::OutputDir dir(dir_ / "with");
    sw = run_cooling(cw, jobs2(cw), dir);
    dir.keep();
  }
  {
    io::OutputDir dir(dir_ / "none");
    sn = run_cooling(cn, jobs2(cn), dir);
    dir.keep();
  }
  EXPECT_EQ(without_observables(sw), without_observables(sn));
  EXPECT_TRUE(sw.contains("velocity_distribution_a2_stderr"));
  EXPECT_TRUE(sw.contains("pair_correlation_contact_stderr"));
  EXPECT_TRUE(fs::exists(dir_ / "with" / "observables.h5"));
  EXPECT_FALSE(fs::exists(dir_ / "none" / "observables.h5"));
  for (const char* ds : {"temperature", "temperature_stderr", "temperature_coarse", "local_time",
                         "collisions_per_disk", "energy_dissipated"})
    EXPECT_EQ(read(dir_ / "with" / "cooling.h5", ds), read(dir_ / "none" / "cooling.h5", ds)) << ds;
  auto f = io::h5::File::open_read(dir_ / "with" / "observables.h5");
  EXPECT_EQ(f.attr_string("scenario"), "cooling");
  EXPECT_TRUE(f.is_group("pair_correlation"));
  EXPECT_TRUE(f.is_group("velocity_distribution"));
}

TEST_F(ObservablesTest, BadObservableKeysAreConfigErrorsBeforeAnyRun) {
  EqParams p;
  p.n = 200;
  p.eta = 0.3;
  p.realizations = 1;
  Config cfg = equilibrium_config(p);
  cfg.set("observe.list=pair_correlation");
  cfg.set("observe.pair_correlation.r_max=50");  // beyond half the box (~13 d)
  try {
    run_equilibrium(cfg, RunOptions{});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("observe.pair_correlation.r_max"), std::string::npos)
        << e.what();
  }
  Config unknown = equilibrium_config(p);
  unknown.set("observe.list=pair_correlation, vorticityy");
  EXPECT_THROW(run_equilibrium(unknown, RunOptions{}), ConfigError);
  Config wide = equilibrium_config(p);
  wide.set("observe.list=pair_correlation");
  wide.set("observe.pair_correlation.bin_width=0.9");  // fewer bins than the contact fit needs
  EXPECT_THROW(run_equilibrium(wide, RunOptions{}), ConfigError);
}
