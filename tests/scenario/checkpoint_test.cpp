// Checkpoints in the scenarios (scenario/checkpoint.hpp), in process: saving never changes the
// outputs, a stop saves the realizations in progress and a resume from them writes the same
// files, finished realizations are taken from their files (shock, equilibrium, cooling), and a
// damaged or foreign checkpoint file is refused. Every scenario's checkpoints come from the one
// driver (scenario/driver.hpp), a collapsed realization included.
#include "scenario/checkpoint.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../checkpoint_helpers.hpp"
#include "io/archive.hpp"
#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "observe/cooling_collapse.hpp"
#include "scenario/cooling.hpp"
#include "scenario/equilibrium.hpp"
#include "scenario/shock.hpp"

namespace hardshock {
namespace {

namespace fs = std::filesystem;

using testing::fresh_test_dir;
using testing::physics_of;
using testing::shock_run;
using testing::slurp;

// observe: observe.list (the observable plugins, e.g. "vorticity").
Config small_shock(const std::string& observe = "default") {
  Config c;
  c.set("observe.list=" + observe);
  c.set("system.n=2000");
  c.set("run.thermalize=1");
  c.set("run.piston_displacement=20");
  c.set("run.realizations=3");
  c.set("sampling.snapshot_realizations=2");
  c.set("sampling.grid_times=[0.2, 0.6]");
  c.validate();
  return c;
}

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fresh_test_dir("hardshock_ckpt_");
    request_stop(0);
  }
  void TearDown() override {
    request_stop(0);
    fs::remove_all(root_);
  }
  // A Checkpoint in DIR/checkpoint, saving at every canonical point.
  std::unique_ptr<Checkpoint> checkpoint(const fs::path& dir, const Config& cfg,
                                         double interval = 1e-9) {
    fs::create_directories(Checkpoint::dir_of(dir));
    return std::make_unique<Checkpoint>(Checkpoint::dir_of(dir), interval, cfg.string("scenario"),
                                        Checkpoint::run_identity(cfg.to_toml(false)));
  }
  // A run stopped at its 5th canonical point and resumed writes the files the uninterrupted
  // run writes.
  void stop_and_resume(const Config& c) {
    RunOptions opt;
    opt.jobs = 2;
    // The uninterrupted run, checkpointed (saving only finished realizations), counts its
    // canonical points: one at the piston start and one per regrid, per realization.
    std::atomic<int> points{0};
    {
      auto ck = checkpoint(root_ / "plain", c, 1e9);
      ck->on_canonical_point([&] { ++points; });
      opt.checkpoint = ck.get();
      shock_run(c, root_ / "plain", opt);
    }
    const int total = points.exchange(0);
    const int stop_at = 5;
    ASSERT_GT(total, 2 * stop_at) << "too few canonical points for a stop in the middle";
    // The stop: requested at the run's 5th canonical point (a moment of the run's own progress:
    // past the thermalization, far from the end, on any machine), where that realization saves
    // although the interval is never reached, and stops.
    const fs::path dir = root_ / "ck";
    auto ck = checkpoint(dir, c, 1e9);
    ck->on_canonical_point([&] {
      if (++points == stop_at) request_stop(SIGTERM);
    });
    opt.checkpoint = ck.get();
    try {
      shock_run(c, dir, opt);
      ADD_FAILURE() << "the run did not stop";
    } catch (const StopRequested& e) {
      EXPECT_EQ(e.signal, SIGTERM);
    }
    request_stop(0);
    EXPECT_FALSE(fs::exists(dir / "fields.h5")) << "a stopped run writes no final outputs";
    int partial = 0;
    for (const auto& e : fs::directory_iterator(Checkpoint::dir_of(dir)))
      partial += e.path().filename().string().rfind("partial_", 0) == 0;
    EXPECT_GE(partial, 1) << "the stop saved no realization in progress";
    // The resume, on another thread count, continues the saved realizations from their canonical
    // points (so it passes fewer of them than the whole run) and writes the same files.
    const int before = points.exchange(0);
    ck->on_canonical_point([&] { ++points; });
    opt.jobs = 1;
    shock_run(c, dir, opt);
    RecordProperty("canonical_points", total);
    RecordProperty("points_before_stop", before);
    RecordProperty("points_after_resume", points.load());
    EXPECT_LT(points.load(), total) << "the resume started every realization over";
    EXPECT_GE(before + points.load(), total) << "points before the stop + after the resume";
    for (const char* f : {"fields.h5", "snapshots.h5"})
      EXPECT_EQ(slurp(root_ / "plain" / f), slurp(dir / f)) << f;
  }
  fs::path root_;
};

TEST_F(CheckpointTest, ShockSavingCheckpointsDoesNotChangeOutputs) {
  // Without and with an observable plugin (in done_K.bin through ShockRealization::serialize).
  for (const char* observe : {"default", "vorticity"}) {
    const Config c = small_shock(observe);
    const fs::path root = root_ / observe;
    const auto ref = shock_run(c, root / "plain");
    auto ck = checkpoint(root / "ck", c);
    RunOptions opt;
    opt.jobs = 2;
    opt.checkpoint = ck.get();
    const auto s = shock_run(c, root / "ck", opt);
    for (const char* f : {"fields.h5", "snapshots.h5"})
      EXPECT_EQ(slurp(root / "plain" / f), slurp(root / "ck" / f)) << f;
    EXPECT_EQ(physics_of(ref), physics_of(s));
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(
          fs::exists(Checkpoint::dir_of(root / "ck") / ("done_" + std::to_string(k) + ".bin")));
      EXPECT_FALSE(
          fs::exists(Checkpoint::dir_of(root / "ck") / ("partial_" + std::to_string(k) + ".bin")));
    }
    // Everything from the done files: the same again.
    const auto again = shock_run(c, root / "ck2", opt);
    EXPECT_EQ(slurp(root / "plain" / "fields.h5"), slurp(root / "ck2" / "fields.h5"));
    EXPECT_EQ(physics_of(ref), physics_of(again));
  }
}

TEST_F(CheckpointTest, ShockStopSavesPartialStatesAndResumeIsIdentical) {
  stop_and_resume(small_shock());
}

TEST_F(CheckpointTest, ShockObservablePluginsAreSavedAndResumeIdentically) {
  stop_and_resume(small_shock("vorticity"));
}

TEST_F(CheckpointTest, ForeignOrDamagedCheckpointFilesAreRefused) {
  Config c = small_shock();
  c.set("run.realizations=1");
  const fs::path dir = root_ / "ck";
  {
    auto ck = checkpoint(dir, c);
    RunOptions opt;
    opt.checkpoint = ck.get();
    shock_run(c, dir, opt);
  }
  // Another config: its identity differs.
  Config other = c;
  other.set("run.seed=2");
  {
    auto ck = checkpoint(dir, other);
    RunOptions opt;
    opt.checkpoint = ck.get();
    io::OutputDir out(root_ / "other");
    EXPECT_THROW(run_shock(other, opt, out), io::ArchiveError);
  }
  // A flipped byte.
  const fs::path f = Checkpoint::dir_of(dir) / "done_0.bin";
  std::string b = slurp(f);
  b[b.size() / 2] ^= 1;
  std::ofstream(f, std::ios::binary | std::ios::trunc) << b;
  auto ck = checkpoint(dir, c);
  RunOptions opt;
  opt.checkpoint = ck.get();
  io::OutputDir out(root_ / "damaged");
  EXPECT_THROW(run_shock(c, opt, out), io::ArchiveError);
}

TEST_F(CheckpointTest, EquilibriumKeepsFinishedRealizations) {
  Config c;
  c.set("scenario=equilibrium");
  c.set("system.n=300");
  c.set("system.aspect_ratio=1");
  c.set("boundary.x=periodic");
  c.set("boundary.y=periodic");
  c.set("run.thermalize=1");
  c.set("run.duration=2");
  c.set("run.realizations=3");
  c.validate();
  const auto ref = run_equilibrium(c, RunOptions{});
  auto ck = checkpoint(root_ / "ck", c);
  RunOptions opt;
  opt.jobs = 2;
  opt.checkpoint = ck.get();
  EXPECT_EQ(physics_of(run_equilibrium(c, opt)), physics_of(ref));
  // Realization 1 lost (killed before it finished), 0 and 2 kept: the same summary.
  fs::remove(Checkpoint::dir_of(root_ / "ck") / "done_1.bin");
  EXPECT_EQ(physics_of(run_equilibrium(c, opt)), physics_of(ref));
  EXPECT_TRUE(fs::exists(Checkpoint::dir_of(root_ / "ck") / "done_1.bin"));
}

TEST_F(CheckpointTest, CoolingKeepsFinishedRealizations) {
  Config c;
  c.set("scenario=cooling");
  c.set("system.n=300");
  c.set("system.packing_fraction=0.05");
  c.set("system.aspect_ratio=1");
  c.set("boundary.x=periodic");
  c.set("boundary.y=periodic");
  c.set("collision.model=restitution");
  c.set("collision.restitution=0.9");
  c.set("run.thermalize=1");
  c.set("run.duration=2");
  c.set("run.realizations=3");
  c.validate();
  nlohmann::json ref;
  {
    io::OutputDir out(root_ / "plain");
    ref = run_cooling(c, RunOptions{}, out);
    out.keep();
  }
  auto ck = checkpoint(root_ / "ck", c);
  RunOptions opt;
  opt.jobs = 2;
  opt.checkpoint = ck.get();
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) fs::remove(Checkpoint::dir_of(root_ / "ck") / "done_0.bin");
    io::OutputDir out(root_ / "ck");
    EXPECT_EQ(physics_of(run_cooling(c, opt, out)), physics_of(ref)) << "pass " << pass;
    out.keep();
    EXPECT_EQ(slurp(root_ / "plain" / "cooling.h5"), slurp(root_ / "ck" / "cooling.h5"))
        << "pass " << pass;
  }
}

TEST_F(CheckpointTest, ACollapsedRealizationIsKeptAndReportedAgainOnResume) {
  // eta = 0.25, eps = 0.2: realization 0 collapses within a few tau1 (tests/scenario/cooling_test
  // LowEpsGasCollapsesAndTcPreventsIt); on one thread the later ones are skipped.
  Config c;
  c.set("scenario=cooling");
  c.set("system.n=1000");
  c.set("system.packing_fraction=0.25");
  c.set("system.aspect_ratio=1");
  c.set("boundary.x=periodic");
  c.set("boundary.y=periodic");
  c.set("collision.model=restitution");
  c.set("collision.restitution=0.2");
  c.set("run.thermalize=1");
  c.set("run.duration=20");
  c.set("sampling.interval=1");
  c.set("run.realizations=3");
  c.validate();
  auto ck = checkpoint(root_ / "ck", c);
  RunOptions opt;
  opt.checkpoint = ck.get();
  std::string first, again;
  for (std::string* msg : {&first, &again}) {
    io::OutputDir out(root_ / "ck");
    try {
      run_cooling(c, opt, out);
      ADD_FAILURE() << "no collapse at eps = 0.2";
    } catch (const InelasticCollapseError& e) {
      *msg = e.what();
    }
    EXPECT_TRUE(fs::exists(Checkpoint::dir_of(root_ / "ck") / "collapsed_0.bin"));
    for (const char* f : {"done_1.bin", "done_2.bin", "collapsed_1.bin", "partial_0.bin"})
      EXPECT_FALSE(fs::exists(Checkpoint::dir_of(root_ / "ck") / f)) << f;
    EXPECT_FALSE(fs::exists(root_ / "ck" / "cooling.h5"));
  }
  EXPECT_NE(first.find("realization 0"), std::string::npos) << first;
  EXPECT_EQ(first, again) << "the resumed run reports the kept collapse";
  // The kept message is what the resume reports: a collapsed file of another message is taken.
  const fs::path f = Checkpoint::dir_of(root_ / "ck") / "collapsed_0.bin";
  ck->save_collapse(0, "kept message");
  io::OutputDir out(root_ / "ck");
  try {
    run_cooling(c, opt, out);
    ADD_FAILURE() << "the kept collapse was not reported";
  } catch (const InelasticCollapseError& e) {
    EXPECT_EQ(std::string(e.what()), "kept message");
  }
  EXPECT_TRUE(fs::exists(f));
}

}  // namespace
}  // namespace hardshock
