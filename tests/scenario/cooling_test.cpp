// scenario = "cooling" (scenario/cooling.hpp): homogeneous cooling against Haff's law
// (PHYSICS.md "Haff's law"), the inelastic collapse guard (observe/cooling_collapse.hpp) and the
// TC model that removes the collapse (Luding & McNamara 1998). Units: lengths lambda1, speeds
// u_rms1, times tau1; T/T1 with T1 = 1/2 at the start of cooling.
#include "scenario/cooling.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "io/hdf5.hpp"
#include "observe/cooling_collapse.hpp"
#include "observe/cooling_sampler.hpp"
#include "theory/haff.hpp"

namespace fs = std::filesystem;
using namespace hardshock;

namespace {

class CoolingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("hardshock_cooling_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

Config cooling_config(std::int64_t n, double eta, double eps, double duration,
                      std::int64_t realizations) {
  Config cfg;
  cfg.set("scenario=cooling");
  cfg.set("boundary.x=periodic");
  cfg.set("boundary.y=periodic");
  cfg.set("system.aspect_ratio=1.0");
  cfg.set("collision.model=restitution");
  cfg.set_value("system.n", n);
  cfg.set_value("system.packing_fraction", eta);
  cfg.set_value("collision.restitution", eps);
  cfg.set_value("run.duration", duration);
  cfg.set_value("run.realizations", realizations);
  cfg.set_value("run.thermalize", 20.0);  // Maxwellian start: the kurtosis relaxes as ~exp(-0.46 t)
  cfg.set_value("sampling.interval", 0.5);
  cfg.validate();
  return cfg;
}

RunOptions options(const Config& cfg, unsigned jobs = 2) {
  RunOptions opt;
  opt.jobs = jobs;
  opt.end_realization = cfg.integer("run.realizations");
  return opt;
}

std::vector<double> read(const fs::path& file, const std::string& name) {
  auto f = io::h5::File::open_read(file);
  return f.open_dataset(name).read<double>().data;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

// ------------------------------------------------------------------ helpers

TEST(CoolingHelpers, SampleTimesIncludeTheEnd) {
  EXPECT_EQ(cooling::sample_times(2.0, 0.5), (std::vector<double>{0, 0.5, 1.0, 1.5, 2.0}));
  EXPECT_EQ(cooling::sample_times(1.2, 0.5), (std::vector<double>{0, 0.5, 1.0, 1.2}));
}

TEST(CoolingHelpers, LocalTimeOfHaffsLaw) {
  // t' = int sqrt(T/T1) dt = ln(1 + k t)/k for Haff's law; the trapezoid is O(dt^2).
  const double eps = 0.8;
  const auto t = cooling::sample_times(50.0, 0.05);
  std::vector<double> ratio;
  for (double x : t) ratio.push_back(theory::haff_temperature_ratio(eps, x));
  const auto tl = cooling::local_time(t, ratio);
  for (std::size_t k = 0; k < t.size(); k += 100)
    EXPECT_NEAR(tl[k], theory::haff_local_time(eps, t[k]), 1e-4 * (1 + t[k]));
}

TEST(CoolingHelpers, DepartureTimeIsInterpolatedAndNullWhenNone) {
  const auto t = cooling::sample_times(20.0, 1.0);
  std::vector<double> ref(t.size(), 0.5), same = ref, drift(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) drift[k] = 0.5 * (1 + 0.01 * t[k]);  // 5% at t = 5
  EXPECT_TRUE(std::isnan(cooling::departure_time(t, same, ref)));
  EXPECT_NEAR(cooling::departure_time(t, drift, ref), 5.0, 1e-9);
  for (auto& v : drift) v = 0.5 * 0.9;  // below the reference counts too
  EXPECT_EQ(cooling::departure_time(t, drift, ref), 0.0);
  EXPECT_NEAR(cooling::interpolate({0, 1, 2}, {0, 10, 30}, 1.5), 20.0, 1e-12);
  EXPECT_TRUE(
      std::isnan(cooling::interpolate({0, 1}, {0, 1}, std::numeric_limits<double>::quiet_NaN())));
}

// ------------------------------------------------------------------ the scenario

TEST_F(CoolingTest, RequiresAPeriodicBox) {
  Config cfg = cooling_config(100, 0.1, 0.9, 1, 1);
  cfg.set("boundary.y=wall");
  io::OutputDir dir(dir_);
  EXPECT_THROW(run_cooling(cfg, options(cfg), dir), ConfigError);
}

TEST_F(CoolingTest, ElasticHandOffKeepsTheGasIntact) {
  // The cooling Simulation is rebuilt from the thermalized disks: no overlap, T1 = 1/2 exactly,
  // and with the elastic rule nothing changes afterwards.
  Config cfg = cooling_config(500, 0.2, 0.9, 5, 2);
  cfg.set("collision.model=elastic");
  io::OutputDir dir(dir_);
  const auto s = run_cooling(cfg, options(cfg), dir);
  EXPECT_EQ(s["handoff_overlap_problems"].get<double>(), 0.0);
  EXPECT_EQ(s["overlap_problems"].get<double>(), 0.0);
  EXPECT_NEAR(s["thermalized_temperature"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(s["thermalized_velocity_kurtosis"].get<double>(), 2.0, 0.15);
  EXPECT_NEAR(s["temperature_ratio"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(s["haff_temperature_ratio"].get<double>(), 1.0);
  EXPECT_TRUE(s["clustering_time"].is_null());
  EXPECT_EQ(s["energy_dissipated"].get<double>(), 0.0);
  // Enskog: one collision per disk per mean free time. The count is about Poisson: relative
  // standard error 1/sqrt(collisions) (2% for the ~2,500 here), tolerance 4 of them.
  const double se = 1.0 / std::sqrt(s["collisions"].get<double>());
  EXPECT_NEAR(s["collisions_per_disk_over_local_time"].get<double>(), 1.0, 4 * se)
      << "collisions " << s["collisions"].get<double>();
}

TEST_F(CoolingTest, FollowsHaffsLawAtEps095) {
  // N = 2000, eta = 0.1 (box 47 lambda1), eps = 0.95, 8 realizations up to t = 20 tau1.
  // Tolerance: 4 standard errors of the ensemble mean, plus 0.5% for the known slowdown of the
  // cooling by velocity correlations beyond Enskog's molecular chaos (with 40 realizations:
  // +0.5% at t = 20 at eta = 0.1, about linear in eta; gone at eta = 0.02, cooling_validate).
  // Measured here: max |T/T_Haff - 1| = 0.39% (1.6 stderr), T/T1(20) = 0.4547 +- 0.0010.
  const Config cfg = cooling_config(2000, 0.1, 0.95, 20, 8);
  io::OutputDir dir(dir_);
  const auto s = run_cooling(cfg, options(cfg), dir);
  const fs::path h5 = dir_ / "cooling.h5";
  const auto t = read(h5, "time"), T = read(h5, "temperature"), se = read(h5, "temperature_stderr");
  const auto haff = read(h5, "haff_temperature"), tl = read(h5, "local_time");
  ASSERT_EQ(t.size(), 41u);
  EXPECT_NEAR(T.front(), 1.0, 1e-12);
  double worst = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_DOUBLE_EQ(haff[k], theory::haff_temperature_ratio(0.95, t[k]));
    EXPECT_LE(std::abs(T[k] - haff[k]), 4 * se[k] + 0.005 * haff[k]) << "t = " << t[k];
    worst = std::max(worst, std::abs(T[k] / haff[k] - 1));
  }
  RecordProperty("max_relative_departure", std::to_string(worst));
  // It really cooled: T/T1 = 0.45 at t = 20 (Haff), and the local clock runs slower.
  EXPECT_NEAR(s["haff_temperature_ratio"].get<double>(), 0.4530, 1e-4);
  EXPECT_NEAR(s["temperature_ratio"].get<double>(), 0.4530, 0.01);
  EXPECT_NEAR(tl.back(), theory::haff_local_time(0.95, 20.0), 0.2);
  EXPECT_TRUE(s["clustering_time"].is_null());
  EXPECT_TRUE(s["clustering_time_local"].is_null());
  EXPECT_NEAR(s["collisions_per_disk_over_local_time"].get<double>(), 1.0, 0.01);
  EXPECT_LT(std::abs(s["energy_residual"].get<double>()), 1e-12);
  EXPECT_EQ(s["overlap_problems"].get<double>(), 0.0);
  EXPECT_GT(s["collisions"].get<double>(), 1.5e4);
  EXPECT_GT(s["collisions_per_second"].get<double>(), 0.0);
  // Units are recorded next to the data.
  auto f = io::h5::File::open_read(h5);
  EXPECT_EQ(f.open_dataset("time").attr_string("units"), "tau1");
  EXPECT_EQ(f.open_dataset("local_time").attr_string("units"), "local mean free times");
  EXPECT_EQ(f.open_dataset("temperature").attr_string("units"), "T/T1");
  EXPECT_EQ(f.open_dataset("haff_temperature").attr_string("units"), "T/T1");
  EXPECT_EQ(f.open_dataset("temperature_per_realization").shape(), (io::h5::Shape{8, 41}));
}

TEST_F(CoolingTest, OutputIsTheSameForAnyNumberOfThreads) {
  const Config cfg = cooling_config(300, 0.1, 0.9, 4, 3);
  nlohmann::json a, b;
  {
    io::OutputDir dir(dir_ / "j1");
    a = run_cooling(cfg, options(cfg, 1), dir);
    dir.keep();
  }
  {
    io::OutputDir dir(dir_ / "j3");
    b = run_cooling(cfg, options(cfg, 3), dir);
    dir.keep();
  }
  EXPECT_EQ(a["temperature_ratio"], b["temperature_ratio"]);
  EXPECT_EQ(a["collisions"], b["collisions"]);
  EXPECT_EQ(slurp(dir_ / "j1" / "cooling.h5"), slurp(dir_ / "j3" / "cooling.h5"));
}

// ------------------------------------------------------------------ inelastic collapse

namespace {
// Ten disks on a line (1D dynamics: every impact is head-on), gaps 0.3 to 0.57 d; the end disks
// move inwards at u_rms1 (a "squeeze"), or only the first one moves (a "push"). At eps = 0.3
// both collapse (McNamara & Young 1994: a row of N disks collapses below eps_c(N) -> 1 as N
// grows), at eps = 0.5 the push ends after 50 collisions.
std::vector<Disk> row_of_ten(bool squeeze) {
  std::vector<Disk> d(10);
  double x = 2.0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    d[k] = {x, 10.0, 0.0, 0.0, 0, 0, -1};
    x += 1.0 + 0.3 * (1 + 0.1 * static_cast<double>(k));
  }
  d.front().vx = 1.0;
  if (squeeze) d.back().vx = -1.0;
  return d;
}
Boundaries open_box() {
  return {.lx = 30.0, .ly = 20.0, .periodic_x = true, .periodic_y = true};
}
}  // namespace

TEST(CollapseGuard, CatchesTheCollapseOfARow) {
  // Both storages of the guard (a table of the open bursts for a fixed window, a record per
  // disk for one that follows the mean free time) stop the run at the same impact.
  for (bool squeeze : {true, false}) {
    double stopped[2] = {-1.0, -2.0};
    for (const auto window :
         {CollapseGuard::Window::kFixed, CollapseGuard::Window::kFollowsMeanFreeTime}) {
      Simulation sim(row_of_ten(squeeze), 1.0, open_box(), ConstantRestitution{0.3});
      CollapseGuard guard(10, CollapseGuard::kDefaultMaxBurst,
                          CollapseGuard::kDefaultWindowFraction, 0.0, window);
      sim.set_observer(&guard);
      try {
        sim.run_until(20.0);
        ADD_FAILURE() << "no collapse detected; collisions " << sim.counters().collisions;
      } catch (const InelasticCollapseError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("inelastic collapse detected at t = "), std::string::npos) << what;
        EXPECT_NE(what.find("use collision.model = \"tc\" (Luding & McNamara 1998)"),
                  std::string::npos)
            << what;
        EXPECT_EQ(what.find('\n'), std::string::npos);  // one line
        EXPECT_GT(e.time, 0.3);                         // the first impact
        EXPECT_LT(e.time, 20.0);
        EXPECT_EQ(std::abs(e.i - e.j), 1) << what;  // neighbours on the line
        EXPECT_GT(sim.counters().collisions, CollapseGuard::kDefaultMaxBurst);
        stopped[window == CollapseGuard::Window::kFixed ? 0 : 1] = e.time;
      }
    }
    EXPECT_EQ(stopped[0], stopped[1]) << "squeeze " << squeeze;
  }
}

TEST(CollapseGuard, QuietAboveThresholdAndForTheTcModel) {
  {
    Simulation sim(row_of_ten(false), 1.0, open_box(), ConstantRestitution{0.5});
    CollapseGuard guard(10);
    sim.set_observer(&guard);
    EXPECT_NO_THROW(sim.run_until(20.0));
    EXPECT_LT(sim.counters().collisions, 100u);
  }
  // TC model: impacts within tc of a disk's previous one are elastic, so the row cannot
  // collapse (measured: 170 to 490 collisions for tc = 1e-6 .. 1e-4, bursts of <= 4).
  for (double tc : {1e-6, 1e-5, 1e-4}) {
    for (bool squeeze : {true, false}) {
      Simulation sim(row_of_ten(squeeze), 1.0, open_box(), TcRestitution{0.3, tc});
      CollapseGuard guard(10);
      sim.set_observer(&guard);
      EXPECT_NO_THROW(sim.run_until(20.0)) << "tc = " << tc;
      EXPECT_LT(sim.counters().collisions, 2000u);
      EXPECT_LE(guard.max_burst_seen(), 10u);
      EXPECT_LT(sim.kinetic_energy(), 1.0);  // it did dissipate
    }
  }
}

TEST_F(CoolingTest, LowEpsGasCollapsesAndTcPreventsIt) {
  // eta = 0.25, eps = 0.2: the constant-eps gas collapses within a few tau1 (measured t = 2.19
  // in realization 0); the lowest-numbered collapse is reported, the same for any --jobs.
  Config cfg = cooling_config(1000, 0.25, 0.2, 20, 3);
  cfg.set_value("sampling.interval", 1.0);
  std::string msg1, msg2;
  for (unsigned jobs : {1u, 2u}) {
    io::OutputDir dir(dir_ / ("j" + std::to_string(jobs)));
    try {
      run_cooling(cfg, options(cfg, jobs), dir);
      ADD_FAILURE() << "no collapse at eps = 0.2";
    } catch (const InelasticCollapseError& e) {
      (jobs == 1 ? msg1 : msg2) = e.what();
    }
    EXPECT_FALSE(fs::exists(dir_ / ("j" + std::to_string(jobs)) / "cooling.h5"));
  }
  EXPECT_NE(msg1.find("inelastic collapse detected at t = "), std::string::npos) << msg1;
  EXPECT_NE(msg1.find("realization 0"), std::string::npos) << msg1;
  EXPECT_EQ(msg1, msg2);
  // The same gas with the TC model cools through.
  cfg.set("collision.model=tc");
  io::OutputDir dir(dir_ / "tc");
  const auto s = run_cooling(cfg, options(cfg), dir);
  EXPECT_LT(s["temperature_ratio"].get<double>(), 0.2);
  EXPECT_EQ(s["overlap_problems"].get<double>(), 0.0);
  EXPECT_LE(s["collapse_guard_max_burst"].get<double>(), 10.0);
}
