// hardshock batch: every run of a plan writes what `hardshock run` (or a sweep point) writes,
// shared trajectories or not; finished runs are kept; bad plans exit 2 and write nothing.
#include "cli/batch_command.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../checkpoint_helpers.hpp"
#include "cli/run_command.hpp"
#include "cli/sweep_command.hpp"

namespace hardshock {
namespace {
namespace fs = std::filesystem;

using testing::fresh_test_dir;
using testing::physics_of;
using testing::slurp;

int batch(const std::vector<std::string>& args, std::string* err_text = nullptr) {
  std::ostringstream out, err;
  const int rc = batch_command(args, out, err);
  if (err_text) *err_text = err.str();
  return rc;
}

nlohmann::json summary_of(const fs::path& dir) {
  return nlohmann::json::parse(slurp(dir / "summary.json"));
}

class BatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fresh_test_dir("hardshock_batch_");
    std::ofstream(root_ / "base.toml")
        << "scenario = \"shock\"\n[system]\nn = 1500\n[collision]\nrestitution = 0.9\n"
           "threshold = 10.0\n[piston]\nspeed = 20.0\n[run]\nthermalize = 1.0\n"
           "realizations = 2\n[sampling]\nsnapshot_realizations = 1\n";
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path plan(const std::string& text) {
    std::ofstream(root_ / "plan") << text;
    return root_ / "plan";
  }
  void expect_same(const fs::path& a, const fs::path& b) {
    for (const char* f : {"config.toml", "fields.h5", "snapshots.h5"})
      EXPECT_TRUE(slurp(a / f) == slurp(b / f)) << f << " of " << b << " differs from " << a;
    nlohmann::json sa = physics_of(summary_of(a)), sb = physics_of(summary_of(b));
    sa.erase("provenance");  // (its config hash is in config.toml, compared above)
    sb.erase("provenance");
    EXPECT_EQ(sa, sb) << b;
  }
  fs::path root_;
};

TEST_F(BatchTest, EveryRunWritesWhatItWritesAloneAndFinishedRunsAreKept) {
  const std::string base = (root_ / "base.toml").string();
  // Two runs of one trajectory class (the second a sweep point, the first with a snapshot),
  // and one of another class.
  const std::vector<std::vector<std::string>> runs = {
      {"--set", "run.piston_displacement=14", "--set", "sampling.snapshot_times=[0.3, 0.4]"},
      {"--set", "run.piston_displacement=10", "--set", "sampling.interval=0.04"},
      {"--set", "run.piston_displacement=10", "--set", "piston.speed=14"},
  };
  std::string text = "# a plan\n\n";
  for (std::size_t q = 0; q < runs.size(); ++q) {
    text += base;
    for (const auto& a : runs[q]) text += " '" + a + "'";  // quoted as a shell would
    text += " --out " + (root_ / "batch" / std::to_string(q)).string() + "  # run " +
            std::to_string(q) + "\n";
  }
  std::string err;
  ASSERT_EQ(batch({plan(text).string(), "--jobs", "2", "--progress=off"}, &err), 0) << err;
  EXPECT_NE(err.find("one trajectory per realization for " + (root_ / "batch" / "0").string() +
                     ", " + (root_ / "batch" / "1").string()),
            std::string::npos)
      << err;
  for (std::size_t q = 0; q < runs.size(); ++q) {
    std::vector<std::string> args = {base, "--out", (root_ / "alone" / std::to_string(q)).string(),
                                     "--progress=off"};
    args.insert(args.end(), runs[q].begin(), runs[q].end());
    std::ostringstream out, e;
    ASSERT_EQ(run_command(args, out, e), 0) << e.str();
    expect_same(root_ / "alone" / std::to_string(q), root_ / "batch" / std::to_string(q));
  }
  // Again: every run is kept, nothing rewritten.
  const auto t0 = fs::last_write_time(root_ / "batch" / "1" / "summary.json");
  ASSERT_EQ(batch({(root_ / "plan").string(), "--progress=off"}, &err), 0);
  EXPECT_NE(err.find("already holds this run; kept"), std::string::npos) << err;
  EXPECT_EQ(fs::last_write_time(root_ / "batch" / "1" / "summary.json"), t0);
}

TEST_F(BatchTest, ASweepFindsThePointsABatchMade) {
  const std::string base = (root_ / "base.toml").string();
  const fs::path sweep_out = root_ / "sweep";
  // The points as the sweep resolves them (--vary piston.speed=V, scenario = shock).
  std::string text;
  for (const char* v : {"14", "20"})
    text += base + " --set run.piston_displacement=10 --set piston.speed=" + v +
            " --set scenario=shock --out " +
            (sweep_out / ("piston.speed=" + std::string(v))).string() + "\n";
  ASSERT_EQ(batch({plan(text).string(), "--progress=off"}), 0);
  std::ostringstream out, err;
  ASSERT_EQ(sweep_command({base, "--set", "run.piston_displacement=10", "--vary",
                           "piston.speed=14,20", "--out", sweep_out.string()},
                          out, err),
            0);
  EXPECT_EQ(err.str().find("running"), std::string::npos) << err.str();
  // And a sweep's own point is the batch's.
  std::ostringstream out2, err2;
  ASSERT_EQ(sweep_command({base, "--set", "run.piston_displacement=10", "--vary", "piston.speed=14",
                           "--out", (root_ / "own").string()},
                          out2, err2),
            0);
  expect_same(root_ / "own" / "piston.speed=14", sweep_out / "piston.speed=14");
}

// A group in which a realization collapses is made again run by run alone: the run that
// collapses alone exits 3 and writes nothing, the one that ends before the collapse is written
// as alone; a run of another scenario in the plan runs alone too.
TEST_F(BatchTest, ACollapsedGroupIsMadeAgainRunByRunAlone) {
  // eps = 0.3 gas compressed at the piston collapses near 0.3 tau1 after the piston starts
  // (Cli.InelasticCollapseStopsWithItsOwnExitCodeAndWritesNothing); 0.1 tau1 ends before it.
  const std::string gas =
      "--set system.n=3000 --set run.thermalize=5 --set collision.model=restitution --set "
      "collision.restitution=0.3";
  const std::vector<std::string> eq = {"--set", "scenario=equilibrium", "--set", "system.n=400",
                                       "--set", "run.duration=2"};
  std::string text = gas + " --set run.piston_displacement=30 --out " +
                     (root_ / "batch" / "long").string() + "\n" + gas +
                     " --set run.piston_displacement=2 --out " +
                     (root_ / "batch" / "short").string() + "\n";
  for (const auto& w : eq) text += w + " ";
  text += "--out " + (root_ / "batch" / "eq").string() + "\n";
  std::string err;
  EXPECT_EQ(batch({plan(text).string(), "--jobs", "2", "--progress=off"}, &err), 3) << err;
  EXPECT_NE(err.find((root_ / "batch" / "long").string() + ": "), std::string::npos) << err;
  EXPECT_NE(err.find("inelastic collapse"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(root_ / "batch" / "long"));
  std::vector<std::string> args = {"--set",         "system.n=3000",
                                   "--set",         "run.thermalize=5",
                                   "--set",         "collision.model=restitution",
                                   "--set",         "collision.restitution=0.3",
                                   "--set",         "run.piston_displacement=2",
                                   "--out",         (root_ / "alone" / "short").string(),
                                   "--progress=off"};
  std::ostringstream out, e;
  ASSERT_EQ(run_command(args, out, e), 0) << e.str();
  expect_same(root_ / "alone" / "short", root_ / "batch" / "short");
  std::vector<std::string> eq_args = eq;
  eq_args.insert(eq_args.end(), {"--out", (root_ / "alone" / "eq").string(), "--progress=off"});
  ASSERT_EQ(run_command(eq_args, out, e), 0) << e.str();
  EXPECT_EQ(slurp(root_ / "alone" / "eq" / "config.toml"),
            slurp(root_ / "batch" / "eq" / "config.toml"));
  nlohmann::json a = physics_of(summary_of(root_ / "alone" / "eq")),
                 b = physics_of(summary_of(root_ / "batch" / "eq"));
  a.erase("provenance");
  b.erase("provenance");
  EXPECT_EQ(a, b);
}

TEST_F(BatchTest, BadPlansExitTwoWithOneLineAndWriteNothing) {
  const std::string base = (root_ / "base.toml").string();
  const std::string good =
      base + " --set run.piston_displacement=10 --out " + (root_ / "out" / "good").string() + "\n";
  struct Case {
    std::string plan, expect;
  };
  const std::vector<Case> cases = {
      {good + base + " --set run.piston_displacement=10\n", "line 2: no --out DIR"},
      {good + base + " --check --out " + (root_ / "out" / "x").string() + "\n",
       "line 2: option --check is unknown: allowed CONFIG.toml, --set KEY=VALUE, --out DIR"},
      {good + base + " --set run.piston_displacement=10 --set piston.speed=-3 --out " +
           (root_ / "out" / "x").string() + "\n",
       "line 2: config key 'piston.speed'"},
      {good + base + " --set run.piston_displacement=10 --set run.checkpoint_interval=60 --out " +
           (root_ / "out" / "x").string() + "\n",
       "line 2: config key 'run.checkpoint_interval' = 60"},
      {good + good, "line 2: option --out = " + (root_ / "out" / "good").string() +
                        " is the --out of line 1: allowed one run per directory"},
      {good + base + " --set run.piston_displacement=12 --out " +
           (root_ / "out" / "good").string() + "/\n",
       "is the --out of line 1"},
      // Found only as a run builds its observables: checked before the first run all the same.
      {good + base + " --set run.piston_displacement=10 --set observe.list=vortcity --out " +
           (root_ / "out" / "x").string() + "\n",
       "line 2: config key 'observe.list' = \"vortcity\""},
      {good + base + " --set 'piston.speed=3 --out x\n", "line 2: a quote ' is not closed"},
      {"# nothing\n", "holds no runs"},
  };
  for (const Case& c : cases) {
    std::string err;
    EXPECT_EQ(batch({plan(c.plan).string(), "--progress=off"}, &err), 2) << c.plan;
    EXPECT_NE(err.find(c.expect), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_FALSE(fs::exists(root_ / "out")) << c.plan;
  }
  std::string err;
  EXPECT_EQ(batch({(root_ / "missing").string()}, &err), 2);
  EXPECT_NE(err.find("cannot be read"), std::string::npos) << err;
  EXPECT_EQ(batch({}, &err), 2);
  EXPECT_NE(err.find("no PLAN given"), std::string::npos) << err;
  // A finished run of another config is replaced only with --overwrite.
  ASSERT_EQ(batch({plan(good).string(), "--progress=off"}), 0);
  const std::string other =
      base + " --set run.piston_displacement=8 --out " + (root_ / "out" / "good").string() + "\n";
  EXPECT_EQ(batch({plan(other).string(), "--progress=off"}, &err), 2);
  EXPECT_NE(err.find("holds a finished run of another config"), std::string::npos) << err;
  ASSERT_EQ(batch({plan(other).string(), "--progress=off", "--overwrite"}, &err), 0) << err;
  EXPECT_NE(slurp(root_ / "out" / "good" / "config.toml").find("piston_displacement = 8.0"),
            std::string::npos);
}

}  // namespace
}  // namespace hardshock
