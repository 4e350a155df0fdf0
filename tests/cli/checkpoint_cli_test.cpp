// Checkpoint / restart through the `hardshock` binary (HARDSHOCK_BIN): runs killed with SIGKILL
// at several moments and resumed (with other --jobs) until done write fields.h5 and
// snapshots.h5 byte-identical to an uninterrupted run, and the same summary.json but for the
// wall-clock keys; SIGTERM and SIGINT stop cleanly (exit 143 / 130, a checkpoint, no final
// outputs) within a moment; bad --resume input is one line on stderr, exit 2, nothing written.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../checkpoint_helpers.hpp"

namespace fs = std::filesystem;

namespace {

using hardshock::testing::fresh_test_dir;
using hardshock::testing::physics_of;
using hardshock::testing::slurp;

// A small shock ensemble (~1 s uninterrupted): two realizations on two threads, snapshots and
// grids of both, the front-fraction halt (the sample-by-sample loop).
std::vector<std::string> shock_args(const std::string& interval) {
  return {"--set", "system.n=4000",
          "--set", "run.thermalize=1",
          "--set", "run.piston_displacement=40",
          "--set", "run.realizations=2",
          "--set", "run.stop_front_fraction=0.9",
          "--set", "sampling.snapshot_realizations=2",
          "--set", "sampling.grid_times=[0.3, 1.2]",
          "--set", "run.checkpoint_interval=" + interval};
}

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

class CheckpointCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = fresh_test_dir("hardshock_ckcli_"); }
  void TearDown() override { fs::remove_all(dir_); }

  // Starts `hardshock ARGS` in dir_ (stdout, stderr to files).
  pid_t spawn(const std::vector<std::string>& args) const {
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (::chdir(dir_.c_str()) != 0) ::_exit(126);
      const int in = ::open("/dev/null", O_RDONLY);
      const int out = ::open((dir_ / "stdout.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open((dir_ / "stderr.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(in, 0);
      ::dup2(out, 1);
      ::dup2(err, 2);
      std::vector<std::string> all = cat({HARDSHOCK_BIN}, args);
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(HARDSHOCK_BIN, argv.data());
      ::_exit(127);
    }
    return pid;
  }
  // Exit code (128 + signal if killed), or -1 if still running after `seconds`.
  static int wait_for(pid_t pid, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid)
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (std::chrono::steady_clock::now() > until) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  int run(const std::vector<std::string>& args) const { return wait_for(spawn(args), 600); }
  std::string err() const { return slurp(dir_ / "stderr.txt"); }
  std::set<std::string> listing() const {
    std::set<std::string> s;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      if (name != "stdout.txt" && name != "stderr.txt")
        s.insert(fs::relative(e.path(), dir_).string());
    }
    return s;
  }
  bool has_partial(const fs::path& run) const {
    if (!fs::exists(run / "checkpoint")) return false;
    for (const auto& e : fs::directory_iterator(run / "checkpoint"))
      if (e.path().filename().string().rfind("partial_", 0) == 0) return true;
    return false;
  }
  void expect_same_outputs(const fs::path& a, const fs::path& b) const {
    for (const char* f : {"fields.h5", "snapshots.h5", "config.toml"})
      EXPECT_TRUE(slurp(a / f) == slurp(b / f)) << f << " differs";
    EXPECT_EQ(physics_of(nlohmann::json::parse(slurp(a / "summary.json"))),
              physics_of(nlohmann::json::parse(slurp(b / "summary.json"))));
    EXPECT_FALSE(fs::exists(b / "checkpoint")) << "a completed run removes its checkpoint";
  }

  fs::path dir_;
};

TEST_F(CheckpointCli, KilledRunsResumeToIdenticalOutputs) {
  const auto args = shock_args("0.001");
  ASSERT_EQ(run(cat(cat({"run"}, args), {"--jobs", "2", "--out", "ref"})), 0) << err();
  // Kill moments: as soon as the first partial state appears, then after growing delays.
  const double delays[] = {0.0, 0.25, 0.4, 0.6, 0.8, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0, 60.0};
  int killed = 0, code = -1;
  for (std::size_t i = 0; i < std::size(delays) && code != 0; ++i) {
    const std::string jobs = i % 3 == 2 ? "1" : "2";
    const pid_t pid =
        spawn(i == 0 ? cat(cat({"run"}, args), {"--jobs", "2", "--out", "b"})
                     : std::vector<std::string>{"run", "--resume", "b", "--jobs", jobs});
    if (i == 0) {
      while ((code = wait_for(pid, 0.002)) < 0 && !has_partial(dir_ / "b")) {
      }
    } else {
      code = wait_for(pid, delays[i]);
    }
    if (code < 0) {
      ::kill(pid, SIGKILL);
      const int k = wait_for(pid, 10);
      if (k == 0) {
        code = 0;  // it finished in the moment between the deadline and the kill
        continue;
      }
      EXPECT_EQ(k, 128 + SIGKILL);
      ++killed;
      // Killed while writing the final outputs, some may exist already: the checkpoint stays
      // until every output is written, so the resume completes them.
      EXPECT_TRUE(fs::exists(dir_ / "b" / "checkpoint" / "config.toml"));
    } else {
      EXPECT_EQ(code, 0) << err();
    }
  }
  ASSERT_EQ(code, 0) << "never finished";
  EXPECT_GE(killed, 3);
  expect_same_outputs(dir_ / "ref", dir_ / "b");
}

TEST_F(CheckpointCli, SigtermAndSigintStopCleanlyAndResume) {
  // Saves only when stopped (the interval is never reached).
  const auto args = shock_args("1000");
  const auto r0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run(cat(cat({"run"}, args), {"--jobs", "2", "--out", "ref"})), 0) << err();
  const double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
  // Signal at 40% of an uninterrupted run's wall time: past the thermalization (a small part of
  // it), so the realizations in progress have canonical points to save at, however slow the
  // machine.
  const pid_t pid = spawn(cat(cat({"run"}, args), {"--jobs", "2", "--out", "b"}));
  std::this_thread::sleep_for(std::chrono::duration<double>(0.4 * full));
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const int code = wait_for(pid, 30);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (code == 0)
    GTEST_SKIP() << "the run finished before the signal (machine too fast for this test)";
  EXPECT_EQ(code, 143) << err();
  EXPECT_LT(took, 5.0) << "the stop took " << took << " s";
  const std::string e = err();
  EXPECT_NE(e.find("--resume b"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;
  for (const char* f : {"fields.h5", "snapshots.h5", "summary.json", "config.toml"})
    EXPECT_FALSE(fs::exists(dir_ / "b" / f)) << f;
  EXPECT_TRUE(has_partial(dir_ / "b"));
  // SIGINT on the resumed run, then resume to the end on one thread.
  const pid_t p2 = spawn({"run", "--resume", "b", "--jobs", "2"});
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ::kill(p2, SIGINT);
  const int c2 = wait_for(p2, 30);
  EXPECT_TRUE(c2 == 130 || c2 == 0) << c2 << ": " << err();
  if (c2 != 0) {
    EXPECT_TRUE(fs::exists(dir_ / "b" / "checkpoint"));
    ASSERT_EQ(run({"run", "--resume", "b", "--jobs", "1"}), 0) << err();
  }
  expect_same_outputs(dir_ / "ref", dir_ / "b");
}

// One bad input: exit 2, one line naming `must`, nothing created or removed.
#define EXPECT_BAD(ARGS, MUST)                                                       \
  do {                                                                               \
    const auto before = listing();                                                   \
    EXPECT_EQ(run(ARGS), 2) << err();                                                \
    const std::string e = err();                                                     \
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;                         \
    EXPECT_NE(e.find(MUST), std::string::npos) << "lacks '" << (MUST) << "': " << e; \
    EXPECT_EQ(listing(), before) << e;                                               \
  } while (0)

TEST_F(CheckpointCli, BadResumeInput) {
  // A finished run (its checkpoint is gone) and an unfinished one killed before any save: its
  // checkpoint holds only the resolved config and the options.
  const std::vector<std::string> eq = {"--set", "scenario=equilibrium",
                                       "--set", "system.n=200",
                                       "--set", "system.aspect_ratio=1",
                                       "--set", "boundary.x=periodic",
                                       "--set", "boundary.y=periodic",
                                       "--set", "run.thermalize=0.5",
                                       "--set", "run.duration=1",
                                       "--set", "run.realizations=2",
                                       "--set", "run.checkpoint_interval=0.5"};
  ASSERT_EQ(run(cat(cat({"run"}, eq), {"--out", "done"})), 0) << err();
  ASSERT_FALSE(fs::exists(dir_ / "done" / "checkpoint"));
  fs::create_directories(dir_ / "open" / "checkpoint");
  fs::copy_file(dir_ / "done" / "config.toml", dir_ / "open" / "checkpoint" / "config.toml");
  std::ofstream(dir_ / "open" / "checkpoint" / "run.json")
      << R"({"first_realization": 0, "end_realization": 2, "check": false})";
  fs::create_directories(dir_ / "empty");

  EXPECT_BAD((std::vector<std::string>{"run", "--resume", "nowhere"}), "nowhere");
  EXPECT_BAD((std::vector<std::string>{"run", "--resume", "empty"}), "no checkpoint");
  EXPECT_BAD((std::vector<std::string>{"run", "--resume", "done"}), "finished");
  EXPECT_BAD((std::vector<std::string>{"run", "--resume", "open", "--set", "system.n=300"}),
             "system.n");
  EXPECT_BAD(
      (std::vector<std::string>{"run", "--resume", "open", "--set", "run.checkpoint_interval=0"}),
      "run.checkpoint_interval");
  EXPECT_BAD((std::vector<std::string>{"run", "--resume", "open", "--realizations-range", "0:1"}),
             "--realizations-range");
  EXPECT_BAD((std::vector<std::string>{"run", "--resume", "open", "--check"}), "--check");
  EXPECT_BAD((std::vector<std::string>{"run", "--resume", "open", "--out", "elsewhere"}), "--out");
  EXPECT_BAD((std::vector<std::string>{"run", "--resume"}), "--resume");
  // A config file that changes the physics.
  std::ofstream(dir_ / "other.toml") << slurp(dir_ / "done" / "config.toml") << "";
  {
    std::string t = slurp(dir_ / "done" / "config.toml");
    t.replace(t.find("n = 200"), 7, "n = 201");
    std::ofstream(dir_ / "other.toml", std::ios::trunc) << t;
  }
  EXPECT_BAD((std::vector<std::string>{"run", "other.toml", "--resume", "open"}), "system.n");
  // A fresh run never overwrites a checkpoint.
  EXPECT_BAD(cat(cat({"run"}, eq), {"--out", "open"}), "--resume open");
  std::ofstream(dir_ / "open" / "checkpoint" / "run.json", std::ios::trunc) << "{broken";
  EXPECT_BAD((std::vector<std::string>{"run", "--resume", "open"}), "run.json");
  std::ofstream(dir_ / "open" / "checkpoint" / "run.json", std::ios::trunc)
      << R"({"first_realization": 0, "end_realization": 2, "check": false})";

  // Allowed: the same config file, and another cadence. The resumed run completes.
  ASSERT_EQ(
      run({"run", "done/config.toml", "--resume", "open", "--set", "run.checkpoint_interval=3"}), 0)
      << err();
  EXPECT_FALSE(fs::exists(dir_ / "open" / "checkpoint"));
  EXPECT_EQ(physics_of(nlohmann::json::parse(slurp(dir_ / "done" / "summary.json"))),
            physics_of(nlohmann::json::parse(slurp(dir_ / "open" / "summary.json"))));
  EXPECT_EQ(slurp(dir_ / "done" / "config.toml"), slurp(dir_ / "open" / "config.toml"));
}

}  // namespace
