// The thermal cache (scenario/thermal_cache.hpp), in process: a shock run restoring its
// realizations' thermalized states writes the files a run without the cache writes, byte for
// byte; entries are shared by configs that differ only after the thermalization and by no
// others; a damaged entry is recomputed; a --check run thermalizes (its audit covers that phase).
#include "scenario/thermal_cache.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "../checkpoint_helpers.hpp"
#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "scenario/shock.hpp"

namespace hardshock {
namespace {

namespace fs = std::filesystem;

using testing::fresh_test_dir;
using testing::physics_of;
using testing::shock_run;
using testing::slurp;

constexpr int kRealizations = 3;

Config small_shock(double up) {
  Config c;
  c.set("system.n=2000");
  c.set("run.thermalize=2");
  c.set("piston.speed=" + std::to_string(up));
  c.set("run.piston_displacement=20");
  c.set("run.realizations=" + std::to_string(kRealizations));
  c.set("sampling.snapshot_realizations=2");
  c.set("sampling.grid_times=[0.2, 0.6]");
  c.validate();
  return c;
}

// Entry file -> inode: a hit reads its entry, a miss writes it anew (a rename: a new inode).
std::map<std::string, ino_t> entries(const fs::path& dir) {
  std::map<std::string, ino_t> m;
  if (!fs::exists(dir)) return m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    struct stat st {};
    ::stat(e.path().c_str(), &st);
    m[fs::relative(e.path(), dir).string()] = st.st_ino;
  }
  return m;
}

class ThermalCacheTest : public ::testing::Test {
 protected:
  void SetUp() override { root_ = fresh_test_dir("hardshock_thermal_"); }
  void TearDown() override { fs::remove_all(root_); }
  void expect_same_run(const fs::path& a, const fs::path& b, const nlohmann::json& sa,
                       const nlohmann::json& sb) {
    for (const char* f : {"fields.h5", "snapshots.h5"})
      EXPECT_EQ(slurp(a / f), slurp(b / f)) << f << " of " << b << " differs from " << a;
    EXPECT_EQ(physics_of(sa), physics_of(sb));
  }
  fs::path root_;
};

TEST_F(ThermalCacheTest, RestoredRealizationsWriteTheSameFilesAsThermalizedOnes) {
  const Config fast = small_shock(20), slow = small_shock(12);
  const auto ref_fast = shock_run(fast, root_ / "plain_fast");
  const auto ref_slow = shock_run(slow, root_ / "plain_slow");
  ThermalCache cache(root_ / "cache");
  RunOptions opt;
  opt.jobs = 2;
  opt.thermal_cache = &cache;
  // The first run fills the cache (one entry per realization) and is itself unchanged.
  const auto s_slow = shock_run(slow, root_ / "cached_slow", opt);
  expect_same_run(root_ / "plain_slow", root_ / "cached_slow", ref_slow, s_slow);
  const auto filled = entries(cache.dir());
  ASSERT_EQ(filled.size(), static_cast<std::size_t>(kRealizations));
  // Another piston speed: the same thermal class, so every realization is restored (no entry
  // is written again), and the outputs are those of the run that thermalized.
  ASSERT_EQ(ThermalCache::thermal_class(fast), ThermalCache::thermal_class(slow));
  const auto s_fast = shock_run(fast, root_ / "cached_fast", opt);
  EXPECT_EQ(entries(cache.dir()), filled) << "a realization thermalized instead of restoring";
  expect_same_run(root_ / "plain_fast", root_ / "cached_fast", ref_fast, s_fast);
  // The kinetic energy the run's energy balance starts from came through the cache.
  EXPECT_EQ(s_fast.at("energy_residual"), ref_fast.at("energy_residual"));
}

TEST_F(ThermalCacheTest, ADamagedEntryIsRecomputedAndReplaced) {
  const Config c = small_shock(20);
  const auto ref = shock_run(c, root_ / "plain");
  ThermalCache cache(root_ / "cache");
  RunOptions opt;
  opt.thermal_cache = &cache;
  shock_run(c, root_ / "fill", opt);
  const auto filled = entries(cache.dir());
  ASSERT_EQ(filled.size(), static_cast<std::size_t>(kRealizations));
  const fs::path victim = cache.dir() / filled.begin()->first;
  std::string bytes = slurp(victim);
  bytes[bytes.size() / 2] ^= 0x5a;  // the checksum catches it
  std::ofstream(victim, std::ios::binary) << bytes;
  const auto s = shock_run(c, root_ / "again", opt);
  expect_same_run(root_ / "plain", root_ / "again", ref, s);
  const auto now = entries(cache.dir());
  EXPECT_NE(now.at(filled.begin()->first), filled.begin()->second) << "the entry was not replaced";
  EXPECT_EQ(slurp(victim).size(), bytes.size());
}

TEST_F(ThermalCacheTest, TheClassIgnoresOnlyWhatComesAfterTheThermalization) {
  const Config base = small_shock(20);
  const std::uint64_t k = ThermalCache::thermal_class(base);
  for (const char* after :
       {"piston.speed=5", "run.duration=3", "run.piston_displacement=30", "run.realizations=7",
        "run.stop_front_fraction=0.5", "run.checkpoint_interval=60", "sampling.interval=0.1",
        "sampling.snapshot_times=[]", "observe.list=vorticity", "neighbour.regrid_interval=0.3",
        "hydro.cfl=0.3", "cooling.clustering_threshold=0.1"}) {
    Config c = base;
    c.set(after);
    EXPECT_EQ(ThermalCache::thermal_class(c), k) << after << " changed the thermal class";
  }
  for (const char* before :
       {"system.n=2001", "system.packing_fraction=0.013", "system.aspect_ratio=9",
        "collision.restitution=0.9", "collision.threshold=9", "collision.model=elastic",
        "run.thermalize=3", "run.seed=2", "neighbour.cell_occupancy=3", "boundary.y=periodic",
        "collapse.collisions=999"}) {
    Config c = base;
    c.set(before);
    EXPECT_NE(ThermalCache::thermal_class(c), k) << before << " kept the thermal class";
  }
}

TEST_F(ThermalCacheTest, ACheckedRunThermalizesItsRealizations) {
  // --check audits the thermalization as well: it neither reads nor fills the cache.
  ThermalCache cache(root_ / "cache");
  RunOptions opt;
  opt.thermal_cache = &cache;
  opt.check = true;
  shock_run(small_shock(20), root_ / "checked", opt);
  EXPECT_TRUE(entries(cache.dir()).empty()) << "a --check run used the cache";
}

}  // namespace
}  // namespace hardshock
