// Job-array ensembles: partial runs (--realizations-range) merged = one run, byte for byte, for
// every scenario (scenario/driver.hpp merge_parts; MPI ranks merge the same way).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "scenario/summary_stats.hpp"

namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int sh(const std::string& cmd) {
  return std::system((cmd + " >/dev/null 2>&1").c_str());
}

TEST(Merge, PartialEnsemblesMergeIntoTheOneRunFiles) {
  const fs::path dir = fs::temp_directory_path() / "hardshock_merge_test";
  fs::remove_all(dir);
  const std::string hs = HARDSHOCK_BIN;
  const std::string a =
      " --set system.n=2000 --set run.thermalize=1 --set run.piston_displacement=20 --set "
      "run.realizations=4"
      " --set sampling.snapshot_realizations=2 --set sampling.grid_times=[0.5] --set "
      "'sampling.snapshot_times=[0.2,0.6]'";
  // Without and with an observable plugin (its group /vorticity merges from the parts' files).
  for (const std::string plugins : {"", " --set observe.list=vorticity"}) {
    const fs::path d = dir / (plugins.empty() ? "plain" : "plugins");
    const std::string b = a + plugins;
    ASSERT_EQ(sh(hs + " run" + b + " --jobs 2 --out " + (d / "all").string()), 0);
    ASSERT_EQ(sh(hs + " run" + b + " --realizations-range 0:1 --out " + (d / "p0").string()), 0);
    ASSERT_EQ(sh(hs + " run" + b + " --realizations-range 1:4 --out " + (d / "p1").string()), 0);
    // Order of the partial directories does not matter.
    ASSERT_EQ(sh(hs + " merge " + (d / "p1").string() + " " + (d / "p0").string() + " --out " +
                 (d / "merged").string()),
              0)
        << plugins;
    for (const char* f : {"fields.h5", "snapshots.h5"}) {
      const std::string one = slurp(d / "all" / f), merged = slurp(d / "merged" / f);
      EXPECT_FALSE(one.empty()) << f;
      EXPECT_TRUE(one == merged) << f << plugins
                                 << ": differs between one run and the merge of its parts";
    }
  }
  const fs::path pl = dir / "plain";
  // Overlapping parts and parts of different configs are refused.
  EXPECT_NE(sh(hs + " merge " + (pl / "p1").string() + " " + (pl / "all").string() + " --out " +
               (pl / "bad").string()),
            0);
  ASSERT_EQ(sh(hs + " run" + a + " --set run.seed=7 --realizations-range 0:1 --out " +
               (pl / "other").string()),
            0);
  EXPECT_EQ(WEXITSTATUS(
                std::system((hs + " merge " + (pl / "p1").string() + " " + (pl / "other").string() +
                             " --out " + (pl / "bad2").string() + " >/dev/null 2>&1")
                                .c_str())),
            2);
  EXPECT_FALSE(fs::exists(pl / "bad2" / "fields.h5"));
  fs::remove_all(dir);
}

// A summary without what differs between a merge and one run by design: the wall clock, the
// provenance (its date), the realization range of a run and the parts of a merge.
nlohmann::json physics_of(const fs::path& summary) {
  nlohmann::json s = hardshock::without_wall_clock(nlohmann::json::parse(slurp(summary)));
  for (const char* k : {"provenance", "realizations_range", "merged_from"}) s.erase(k);
  return s;
}

TEST(Merge, EquilibriumAndCoolingPartsMergeIntoTheOneRunFiles) {
  const fs::path dir = fs::temp_directory_path() / "hardshock_merge_eq_cool_test";
  fs::remove_all(dir);
  const std::string hs = HARDSHOCK_BIN;
  struct Case {
    const char* name;
    std::string args;
    std::vector<const char*> files;
  };
  const Case cases[] = {
      {"equilibrium",
       " --set scenario=equilibrium --set system.n=400 --set system.packing_fraction=0.2"
       " --set run.thermalize=1 --set run.duration=2 --set run.realizations=3",
       {"observables.h5"}},
      {"cooling",
       " --set scenario=cooling --set system.n=400 --set system.packing_fraction=0.1"
       " --set collision.restitution=0.9 --set run.thermalize=1 --set run.duration=4"
       " --set sampling.interval=0.5 --set run.realizations=3",
       {"cooling.h5", "observables.h5"}},
  };
  for (const Case& c : cases) {
    const fs::path d = dir / c.name;
    ASSERT_EQ(sh(hs + " run" + c.args + " --jobs 2 --out " + (d / "all").string()), 0) << c.name;
    ASSERT_EQ(sh(hs + " run" + c.args + " --realizations-range 0:1 --out " + (d / "p0").string()),
              0);
    ASSERT_EQ(sh(hs + " run" + c.args + " --realizations-range 1:3 --out " + (d / "p1").string()),
              0);
    ASSERT_EQ(sh(hs + " merge " + (d / "p1").string() + " " + (d / "p0").string() + " --out " +
                 (d / "merged").string()),
              0)
        << c.name;
    for (const char* f : c.files) {
      const std::string one = slurp(d / "all" / f), merged = slurp(d / "merged" / f);
      EXPECT_FALSE(one.empty()) << c.name << " " << f;
      EXPECT_TRUE(one == merged) << c.name << " " << f
                                 << ": differs between one run and the merge of its parts";
    }
    EXPECT_EQ(physics_of(d / "all" / "summary.json"), physics_of(d / "merged" / "summary.json"))
        << c.name;
    // A part twice is refused: its realizations would count twice.
    EXPECT_NE(sh(hs + " merge " + (d / "p0").string() + " " + (d / "p0").string() + " --out " +
                 (d / "twice").string()),
              0)
        << c.name;
    EXPECT_FALSE(fs::exists(d / "twice" / "summary.json"));
  }
  fs::remove_all(dir);
}

}  // namespace
