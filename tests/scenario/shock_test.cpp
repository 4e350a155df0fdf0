// Fast checks of the shock scenario: energy bookkeeping, determinism across thread counts,
// the output layout, and a coarse elastic-Hugoniot sanity check.
#include "scenario/shock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "io/hdf5.hpp"
#include "scenario/setup.hpp"
#include "scenario/shock_ensemble.hpp"
#include "stats/line_fit.hpp"
#include "theory/shock.hpp"

namespace hardshock {
namespace {

namespace fs = std::filesystem;

Config small_shock(double up, const std::string& model) {
  Config c;
  c.set("scenario=shock");
  c.set("system.n=3000");
  c.set("collision.model=" + model);
  c.set("piston.speed=" + std::to_string(up));
  c.set("run.piston_displacement=0");
  c.set("run.duration=" + std::to_string(20.0 / (1.6 * up + 1)));
  c.set("run.thermalize=2");
  c.validate();
  return c;
}

// Runs c into a fresh directory `name` under the temporary directory and keeps what it wrote.
fs::path run_kept(const Config& c, const std::string& name, const RunOptions& opt = {}) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  io::OutputDir out(dir);
  run_shock(c, opt, out);
  out.keep();
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ShockScenario, EnergyBookkeepingToRoundOff) {
  // Work done by the piston = change of kinetic energy + energy dissipated.
  Config c = small_shock(20, "activated");
  c.set("collision.restitution=0.8");
  const fs::path dir = fs::temp_directory_path() / "hardshock_shock_energy";
  fs::remove_all(dir);
  io::OutputDir out(dir);
  RunOptions opt;
  opt.check = true;
  const auto s = run_shock(c, opt, out);
  EXPECT_GT(s["energy_dissipated"].get<double>(), 0.0);
  EXPECT_LT(std::abs(s["energy_residual"].get<double>()), 1e-12)
      << "relative residual " << s["energy_residual"];
  EXPECT_EQ(s["overlap_problems"].get<double>(), 0.0);
  fs::remove_all(dir);
}

TEST(ShockScenario, ThreadCountDoesNotChangeOutputs) {
  Config c = small_shock(10, "activated");
  c.set("run.realizations=3");
  c.set("collision.threshold=3");
  std::string fields[2], snaps[2];
  for (unsigned jobs : {1u, 2u}) {
    RunOptions opt;
    opt.jobs = jobs;
    const fs::path dir = run_kept(c, "hardshock_shock_jobs" + std::to_string(jobs), opt);
    fields[jobs - 1] = slurp(dir / "fields.h5");
    snaps[jobs - 1] = slurp(dir / "snapshots.h5");
    fs::remove_all(dir);
  }
  EXPECT_FALSE(fields[0].empty());
  EXPECT_TRUE(fields[0] == fields[1]) << "fields.h5 differs between --jobs 1 and --jobs 2";
  EXPECT_TRUE(snaps[0] == snaps[1]) << "snapshots.h5 differs between --jobs 1 and --jobs 2";
}

TEST(ShockScenario, FieldsLayout) {
  Config c = small_shock(5, "elastic");
  c.set("run.realizations=2");
  c.set("sampling.grid_times=[1.0]");
  const fs::path dir = run_kept(c, "hardshock_shock_layout");
  auto f = io::h5::File::open_read(dir / "fields.h5");
  const auto t = f.open_dataset("piston_frame/time").read<double>();
  const auto x = f.open_dataset("piston_frame/x").read<double>();
  for (const char* name :
       {"density", "temperature", "pressure", "velocity_x", "velocity_y", "packing_fraction",
        "sound_speed", "count", "activated_collisions", "energy_dissipated"}) {
    for (const std::string grp : {"piston_frame/", "lab_frame/"}) {
      const auto ds = f.open_dataset(grp + name);
      ASSERT_EQ(ds.shape().size(), 2u) << name;
      EXPECT_EQ(ds.shape()[0], t.data.size());
      EXPECT_EQ(ds.shape()[1], x.data.size());
      EXPECT_TRUE(ds.has_attr("units")) << name;
      EXPECT_TRUE(f.exists(grp + name + "_stderr")) << name;
    }
  }
  EXPECT_TRUE(f.has_attr("config"));
  EXPECT_TRUE(f.exists("shock/front_position"));
  EXPECT_TRUE(f.exists("grid/realization_0/0/density"));
  // Ahead of the shock the gas is at rest at the initial density: the far strips at t = 0.
  const auto rho = f.open_dataset("piston_frame/density").read<double>();
  EXPECT_NEAR(rho.data[x.data.size() / 2], 1.0, 0.5);
  fs::remove_all(dir);
}

TEST(ShockScenario, ElasticPistonRoughlyOnTheHugoniot) {
  // Coarse (small box, short run; the validate label holds the tight test). Tolerance: 4
  // standard errors of the ensemble's D (about 0.2 each with 6 realizations: the fit over a
  // short trajectory is noisy), plus 2% for the formation transient inside the fit window.
  Config c = small_shock(5, "elastic");
  c.set("run.realizations=6");
  const fs::path dir = fs::temp_directory_path() / "hardshock_shock_hug";
  fs::remove_all(dir);
  io::OutputDir out(dir);
  RunOptions opt;
  opt.jobs = 2;
  const auto s = run_shock(c, opt, out);
  const auto th = theory::elastic_shock(5.0, 0.012);
  const double se = s["shock_speed_stderr"].get<double>();
  EXPECT_NEAR(s["shock_speed"].get<double>(), th.shock_speed, 4 * se + 0.02 * th.shock_speed)
      << "stderr " << se;
  fs::remove_all(dir);
}

TEST(ShockFront, InterpolatesTheHalfPistonSpeedCrossing) {
  const std::vector<double> u = {10, 10, 10, 6, 0, 0}, n = {5, 5, 5, 5, 5, 5};
  // Crossing of u = 5 between strip centres 3.5 (u = 6) and 4.5 (u = 0): 3.5 + 1/6, width 0.5.
  EXPECT_NEAR(shock_front(u, n, 10.0, 0.5), (3.5 + 1.0 / 6.0) * 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(shock_front({0, 0}, {5, 5}, 10.0, 0.5)));
}

}  // namespace
}  // namespace hardshock

TEST(ShockSpeedFit, WindowIsTheLastThirdOfTheSamplesTakenBeforeTheFarWall) {
  const double nan = std::nan("");
  const double lx = 100;
  // A front at 20 t, sampled every 0.5: first beyond lx - 2 = 98 at sample 10 (x = 100).
  std::vector<double> lab;
  for (int k = 0; k < 15; ++k) lab.push_back(10.0 * k);
  bool reached = false;
  EXPECT_EQ(hardshock::fit_window(lab, lx, reached), 6u);  // 2/3 of the 10 samples before x > 98
  EXPECT_TRUE(reached);
  EXPECT_TRUE(std::isnan(lab[10]) && std::isnan(lab[14]));
  EXPECT_EQ(lab[9], 90.0);
  // A run halted early (run.stop_front_fraction): 12 of 30 planned samples taken, the rest NaN.
  // The window is the last third of the 12 taken, not of the 30 planned.
  std::vector<double> halted(30, nan);
  for (int k = 0; k < 12; ++k) halted[k] = 5.0 * k;
  EXPECT_EQ(hardshock::fit_window(halted, lx, reached), 8u);
  EXPECT_FALSE(reached);
  std::vector<double> t(30);
  for (int k = 0; k < 30; ++k) t[k] = 0.5 * k;
  EXPECT_NEAR(hardshock::stats::fit_line(t, halted, 8, t.size()).slope, 10.0,
              1e-12);  // exact on a straight line
}

namespace hardshock {
namespace {

// run.stop_front_fraction: each realization halts at the first sample at which its front (lab
// frame: the distance from the piston plus the piston's path) has passed that fraction of Lx,
// and takes no sample after it.
TEST(ShockScenario, AHaltedRealizationStopsAtTheFirstSampleBeyondTheLine) {
  Config c;
  c.set("system.n=2000");
  c.set("run.thermalize=1");
  c.set("piston.speed=20");
  c.set("run.piston_displacement=30");
  c.set("run.stop_front_fraction=0.5");
  c.set("run.realizations=3");
  c.validate();
  const double lx = geometry_from(c).lx, line = 0.5 * lx;
  const fs::path dir = run_kept(c, "hardshock_shock_halt");
  auto f = io::h5::File::open_read(dir / "fields.h5");
  const auto front = f.open_dataset("shock/front_position_per_realization").read<double>().data;
  const auto piston = f.open_dataset("shock/piston_position").read<double>().data;
  const std::size_t samples = piston.size();
  ASSERT_EQ(front.size(), 3 * samples);
  for (std::size_t r = 0; r < 3; ++r) {
    std::size_t taken = 0;  // one past the last sample with a front
    for (std::size_t s = 0; s < samples; ++s)
      if (std::isfinite(front[r * samples + s])) taken = s + 1;
    ASSERT_GT(taken, 1u) << "realization " << r;
    ASSERT_LT(taken, samples) << "realization " << r << " did not halt";
    const double last = front[r * samples + taken - 1] + piston[taken - 1];
    EXPECT_GT(last, line) << "realization " << r << " halted at sample " << taken - 1
                          << " with its front at " << last << " lambda1, before the line at "
                          << line;
    for (std::size_t s = 0; s + 1 < taken; ++s) {
      const double x = front[r * samples + s] + piston[s];
      EXPECT_FALSE(x > line) << "realization " << r << " went on past sample " << s
                             << " with its front at " << x << " lambda1, beyond the line at "
                             << line;
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hardshock
