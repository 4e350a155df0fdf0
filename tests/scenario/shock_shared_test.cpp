// Shared trajectories (scenario/shock.hpp run_shock_groups): shock runs of one trajectory class
// made on one trajectory per realization write, each, the files they write alone, byte for byte;
// the class holds every key a trajectory depends on and none of the others.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "../checkpoint_helpers.hpp"
#include "io/config.hpp"
#include "scenario/shock.hpp"
#include "scenario/thermal_cache.hpp"

namespace hardshock {
namespace {

namespace fs = std::filesystem;

using testing::fresh_test_dir;
using testing::physics_of;
using testing::shock_run;
using testing::slurp;

Config small_shock(const std::vector<std::string>& sets) {
  Config c;
  c.set("system.n=2000");
  c.set("run.thermalize=2");
  c.set("piston.speed=20");
  c.set("collision.restitution=0.9");
  c.set("run.realizations=3");
  c.set("sampling.snapshot_realizations=2");
  for (const auto& s : sets) c.set(s);
  c.validate();
  return c;
}

class SharedShockTest : public ::testing::Test {
 protected:
  void SetUp() override { root_ = fresh_test_dir("hardshock_shared_"); }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

// Three runs of one class that end differently (a duration, a shorter piston path with fewer
// realizations, a halt on the front with stop_front_fraction) and observe differently (sampling
// interval, snapshots, grids, an observable), against each run alone.
TEST_F(SharedShockTest, EveryRunOfAGroupWritesWhatItWritesAlone) {
  const std::vector<Config> cfgs = {
      small_shock(
          {"run.piston_displacement=0", "run.duration=1.2", "sampling.snapshot_times=[0.5]"}),
      small_shock({"run.piston_displacement=12", "sampling.interval=0.03", "observe.list=vorticity",
                   "run.realizations=2"}),
      small_shock({"run.piston_displacement=30", "run.stop_front_fraction=0.5",
                   "sampling.grid_times=[0.2]"}),
  };
  std::vector<SharedShockRun> group;
  std::vector<nlohmann::json> alone;
  for (std::size_t m = 0; m < cfgs.size(); ++m) {
    alone.push_back(shock_run(cfgs[m], root_ / ("alone" + std::to_string(m))));
    group.push_back(SharedShockRun{.cfg = cfgs[m], .out = root_ / ("shared" + std::to_string(m))});
  }
  // The halting run halts before its end, and after the others' ends: the drive outlives them.
  const double halted = alone[2]["end_time"].get<double>();
  ASSERT_LT(halted, 1.5 - 0.1) << "the stop_front_fraction run did not halt";
  ASSERT_GT(halted, 0.6);
  ASSERT_EQ(shock_trajectory_class(cfgs[0]), shock_trajectory_class(cfgs[2]));
  std::map<fs::path, nlohmann::json> shared;
  RunOptions opt;
  opt.jobs = 2;
  const auto collapsed = run_shock_groups(
      {group}, opt, [&](const SharedShockRun& r, io::OutputDir& dir, nlohmann::json s) {
        shared[r.out] = std::move(s);
        dir.keep();
      });
  EXPECT_TRUE(collapsed.empty());
  ASSERT_EQ(shared.size(), cfgs.size());
  for (std::size_t m = 0; m < cfgs.size(); ++m) {
    const fs::path a = root_ / ("alone" + std::to_string(m)), b = group[m].out;
    for (const char* f : {"fields.h5", "snapshots.h5"})
      EXPECT_TRUE(slurp(a / f) == slurp(b / f)) << f << " of shared run " << m << " differs";
    EXPECT_EQ(physics_of(alone[m]), physics_of(shared.at(b))) << "summary of run " << m;
  }
}

// Groups of other classes in one pool, with the thermal cache: each run as alone.
TEST_F(SharedShockTest, GroupsShareOnePoolAndTheThermalCache) {
  const Config fast = small_shock({"run.piston_displacement=12"});
  const Config slow = small_shock({"run.piston_displacement=12", "piston.speed=12"});
  const Config slow_long = small_shock({"run.piston_displacement=18", "piston.speed=12"});
  ThermalCache cache(root_ / "cache");
  RunOptions opt;
  opt.jobs = 2;
  opt.thermal_cache = &cache;
  const std::vector<std::vector<SharedShockRun>> groups = {
      {{.cfg = fast, .out = root_ / "fast"}},
      {{.cfg = slow_long, .out = root_ / "slow_long"}, {.cfg = slow, .out = root_ / "slow"}}};
  std::map<fs::path, nlohmann::json> shared;
  run_shock_groups(groups, opt, [&](const SharedShockRun& r, io::OutputDir& dir, nlohmann::json s) {
    shared[r.out] = std::move(s);
    dir.keep();
  });
  for (const auto& [cfg, name] :
       {std::pair{fast, "fast"}, {slow, "slow"}, {slow_long, "slow_long"}}) {
    const auto s = shock_run(cfg, root_ / (std::string("alone_") + name));
    EXPECT_TRUE(slurp(root_ / name / "fields.h5") ==
                slurp(root_ / (std::string("alone_") + name) / "fields.h5"))
        << "fields.h5 of " << name << " differs";
    EXPECT_EQ(physics_of(s), physics_of(shared.at(root_ / name))) << name;
  }
}

TEST_F(SharedShockTest, TrajectoryClassIgnoresExactlyWhereARunEndsAndWhatItObserves) {
  const Config base = small_shock({"run.piston_displacement=12"});
  const std::string cls = shock_trajectory_class(base);
  for (const char* same :
       {"run.piston_displacement=20", "run.stop_front_fraction=0.5", "run.realizations=7",
        "run.checkpoint_interval=60", "sampling.interval=0.02", "sampling.strip_width=1",
        "sampling.snapshot_times=[0.1]", "sampling.grid_times=[0.2]", "observe.list=vorticity",
        "sampling.snapshot_realizations=1"}) {
    Config c = base;
    c.set(same);
    EXPECT_EQ(shock_trajectory_class(c), cls) << same << " changed the trajectory class";
  }
  for (const char* other :
       {"piston.speed=15", "run.seed=7", "run.thermalize=3", "collision.restitution=0.95",
        "collision.threshold=8", "system.n=2100", "system.packing_fraction=0.02",
        "neighbour.regrid_interval=0.1", "neighbour.cell_occupancy=2", "collapse.collisions=50",
        "boundary.y=periodic", "collision.model=restitution"}) {
    Config c = base;
    c.set(other);
    EXPECT_NE(shock_trajectory_class(c), cls) << other << " did not change the trajectory class";
  }
}

// A run whose end meets the regrid after its last one (duration / interval a hair below a whole
// number: 0.3 / 0.1 rounds to 2.9999999999999996, and the third regrid comes at t_th +
// 0.30000000000000004, before its stop at t_th + 0.3 + 1e-12) does not share: a longer run
// regrids there, this one alone does not.
TEST_F(SharedShockTest, ARunEndingAtARegridHasAClassOfItsOwn) {
  auto with = [](const char* duration) {
    return small_shock({"run.piston_displacement=0", std::string("run.duration=") + duration,
                        "neighbour.regrid_interval=0.1"});
  };
  EXPECT_NE(shock_trajectory_class(with("0.3")), shock_trajectory_class(with("0.5")));
  EXPECT_EQ(shock_trajectory_class(with("0.45")), shock_trajectory_class(with("0.5")));
  EXPECT_EQ(shock_trajectory_class(with("0.45")), shock_trajectory_class(with("0.25")));
}

TEST_F(SharedShockTest, AGroupOfTwoClassesIsRefused) {
  const std::vector<std::vector<SharedShockRun>> groups = {
      {{.cfg = small_shock({"run.piston_displacement=12"}), .out = root_ / "a"},
       {.cfg = small_shock({"run.piston_displacement=12", "piston.speed=15"}),
        .out = root_ / "b"}}};
  EXPECT_THROW(run_shock_groups(groups, RunOptions{}, [](auto&&...) {}), std::logic_error);
  EXPECT_FALSE(fs::exists(root_ / "a"));
}

}  // namespace
}  // namespace hardshock
