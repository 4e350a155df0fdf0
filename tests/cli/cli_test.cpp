// The `hardshock` binary (HARDSHOCK_BIN) end to end: bad input of every kind gives exit code 2,
// exactly one line on stderr naming the key (or option), the value and what is allowed, and
// leaves nothing behind; `hardshock config` round-trips; the help texts list every option; a
// tiny run writes DIR/config.toml and DIR/summary.json and re-running the written config
// reproduces the physics exactly.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "io/hdf5.hpp"
#include "scenario/summary_stats.hpp"

namespace fs = std::filesystem;
using hardshock::allowed_range;
using hardshock::find_key;

namespace {

struct Result {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string quote(const std::string& s) {
  std::string r = "'";
  for (char c : s) r += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return r + "'";
}

std::size_t count_lines(const std::string& s) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

// One bad input: what the one-line message must contain.
struct Bad {
  std::string name;
  std::vector<std::string> args;  // after `run`; a file "bad.toml" holds `file` if non-empty
  std::string file;
  std::vector<std::string> must;  // substrings of the message
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("hardshock_cli_" + std::to_string(::getpid()) + "_" +
                                        info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `hardshock ARGS` (each argument quoted) in dir_, capturing stdout and stderr.
  Result run(const std::vector<std::string>& args) const {
    std::string cmd = "cd " + quote(dir_.string()) + " && " + quote(HARDSHOCK_BIN);
    for (const auto& a : args) cmd += " " + quote(a);
    cmd += " >" + quote((dir_ / "stdout.txt").string()) + " 2>" +
           quote((dir_ / "stderr.txt").string()) + " </dev/null";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "stdout.txt");
    r.err = slurp(dir_ / "stderr.txt");
    fs::remove(dir_ / "stdout.txt");
    fs::remove(dir_ / "stderr.txt");
    return r;
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  // Everything in dir_ (recursively), relative paths.
  std::set<std::string> listing() const {
    std::set<std::string> s;
    for (const auto& e : fs::recursive_directory_iterator(dir_))
      s.insert(fs::relative(e.path(), dir_).string());
    return s;
  }

  void check_bad(const Bad& bad);

  fs::path dir_;
};

// A tiny equilibrium run: every key that matters set explicitly, so changes of the defaults do
// not change it. 200 disks, 3 tau1.
std::vector<std::string> tiny_run_sets() {
  return {"--set", "scenario=equilibrium",
          "--set", "system.n=200",
          "--set", "system.packing_fraction=0.1",
          "--set", "system.aspect_ratio=1",
          "--set", "collision.model=activated",
          "--set", "collision.threshold=1.5",
          "--set", "collision.restitution=0.9",
          "--set", "boundary.x=periodic",
          "--set", "boundary.y=periodic",
          "--set", "run.thermalize=1",
          "--set", "run.duration=2",
          "--set", "run.realizations=2",
          "--set", "sampling.interval=0.1",
          "--set", "run.seed=17"};
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

nlohmann::json physics_of(nlohmann::json s) {
  s = hardshock::without_wall_clock(std::move(s));              // top level and per realization
  if (s.contains("provenance")) s["provenance"].erase("date");  // the day it was written
  return s;
}

std::string range_of(const std::string& key) {
  const auto* k = find_key(key);
  return k ? allowed_range(*k) : "<no such key " + key + ">";
}

std::vector<Bad> bad_inputs() {
  std::vector<Bad> b;
  auto set_case = [&](const std::string& name, const std::string& key, const std::string& value,
                      std::vector<std::string> extra_args = {},
                      std::vector<std::string> must = {}) {
    std::vector<std::string> args = {"--set", key + "=" + value};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    if (must.empty()) must = {key, value, "allowed", range_of(key)};
    b.push_back({name, args, "", must});
  };
  // Unknown keys, in a file and with --set: the key, and where the allowed keys are listed.
  b.push_back({"unknown key in file",
               {"bad.toml"},
               "[system]\nn = 100\nbogus_key = 3\n",
               {"system.bogus_key", "hardshock config"}});
  b.push_back({"unknown top-level key in file",
               {"bad.toml"},
               "frobnicate = true\n",
               {"frobnicate", "hardshock config"}});
  b.push_back({"unknown key with --set",
               {"--set", "system.bogus_key=3"},
               "",
               {"system.bogus_key", "hardshock config"}});
  // Wrong types: key, value and the expected type.
  b.push_back({"string for an integer in file",
               {"bad.toml"},
               "[system]\nn = \"many\"\n",
               {"system.n", "many", "an integer"}});
  b.push_back({"real for an integer with --set",
               {"--set", "system.n=1.5"},
               "",
               {"system.n", "1.5", "an integer"}});
  b.push_back({"word for a number with --set",
               {"--set", "system.packing_fraction=abc"},
               "",
               {"system.packing_fraction", "abc", "a number"}});
  b.push_back({"bool for a number in file",
               {"bad.toml"},
               "[collision]\nrestitution = true\n",
               {"collision.restitution", "true", "a number"}});
  // Ranges.
  set_case("eta = 0", "system.packing_fraction", "0");
  set_case("eta < 0", "system.packing_fraction", "-0.1");
  set_case("eta = 0.9 (above close packing)", "system.packing_fraction", "0.9");
  set_case("eps = 0", "collision.restitution", "0");
  set_case("eps = 1.5", "collision.restitution", "1.5");
  set_case("u* < 0", "collision.threshold", "-1");
  set_case("N = 0", "system.n", "0");
  set_case("N < 0", "system.n", "-5");
  set_case("unknown model", "collision.model", "superelastic");
  set_case("unknown boundary", "boundary.x", "sticky");
  set_case("unknown boundary y", "boundary.y", "open");
  set_case("unknown scenario", "scenario", "explosion");
  // Files.
  b.push_back({"missing file", {"does_not_exist.toml"}, "", {"does_not_exist.toml"}});
  b.push_back({"malformed TOML", {"bad.toml"}, "[system\nn = = 3\n", {"bad.toml", "TOML", "line"}});
  // Options.
  b.push_back({"unknown option", {"--frobnicate"}, "", {"--frobnicate", "--help"}});
  b.push_back({"--jobs 0", {"--jobs", "0"}, "", {"--jobs", "0", "allowed", "[1, 1024]"}});
  b.push_back({"--jobs not a number", {"--jobs", "many"}, "", {"--jobs", "many", "allowed"}});
  b.push_back({"--thermal-cache a file",
               {"--thermal-cache", "bad.toml"},
               "scenario = \"shock\"\n",
               {"--thermal-cache", "bad.toml", "not a directory", "allowed"}});
  b.push_back({"--set without =", {"--set", "system.n"}, "", {"--set", "system.n", "KEY=VALUE"}});
  b.push_back({"--jobs without value", {"--jobs"}, "", {"--jobs", "value"}});
  b.push_back({"two config files", {"a.toml", "b.toml"}, "", {"b.toml"}});
  b.push_back({"bad realizations range",
               {"--set", "run.realizations=2", "--realizations-range", "1:5"},
               "",
               {"--realizations-range", "1:5", "allowed"}});
  return b;
}

}  // namespace

// Runs one bad input twice: with a fresh nested --out directory (must not be created) and with
// an existing one holding a file (must survive untouched).
void Cli::check_bad(const Bad& bad) {
  SCOPED_TRACE(bad.name);
  if (!bad.file.empty()) write("bad.toml", bad.file);
  const fs::path fresh = dir_ / "out" / "nested";
  fs::create_directories(dir_ / "keep");
  write("keep/precious.txt", "mine\n");
  const auto before = listing();
  for (const fs::path& out : {fresh, dir_ / "keep"}) {
    // --out first, so that an option missing its value is the last argument.
    const Result r = run(concat({"run", "--out", out.string()}, bad.args));
    EXPECT_EQ(r.code, 2) << "stderr: " << r.err;
    EXPECT_EQ(count_lines(r.err), 1u) << "stderr must be exactly one line, got:\n" << r.err;
    EXPECT_FALSE(r.err.empty() || r.err.back() != '\n') << "stderr: " << r.err;
    for (const auto& m : bad.must)
      EXPECT_NE(r.err.find(m), std::string::npos) << "message lacks '" << m << "': " << r.err;
    EXPECT_EQ(r.out, "") << "nothing on stdout for bad input";
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "the --out directory was created";
    EXPECT_EQ(listing(), before) << "files were created or removed";
    EXPECT_EQ(slurp(dir_ / "keep" / "precious.txt"), "mine\n");
  }
  fs::remove(dir_ / "bad.toml");
}

TEST_F(Cli, BadInputExitsTwoWithOneLineAndWritesNothing) {
  for (const Bad& bad : bad_inputs()) check_bad(bad);
}

// (Found failing: from_node() in io/config.cpp reports a non-number list element without the
// value.)
TEST_F(Cli, WrongTypeInsideAListNamesTheValue) {
  check_bad({"word in a list of numbers in file",
             {"bad.toml"},
             "[sampling]\nsnapshot_times = [1.0, \"soon\"]\n",
             {"sampling.snapshot_times", "soon", "a list of numbers"}});
}

// 0.74 is below the schema bound, but a square lattice in a 30:1 box of 1000 disks holds only
// 178 x 5 = 890 sites: the cross-key check rejects it and must still say what is allowed.
// (Found failing: Config::validate() says "lower it" but gives no allowed range.)
TEST_F(Cli, PackingFractionTheLatticeCannotHoldSaysWhatIsAllowed) {
  check_bad({"eta = 0.74 that the lattice cannot hold",
             {"--set", "system.packing_fraction=0.74", "--set", "system.n=1000", "--set",
              "system.aspect_ratio=30"},
             "",
             {"system.packing_fraction", "0.74", "allowed"}});
}

TEST_F(Cli, ConfigCommandOutputIsAValidCompleteConfig) {
  const Result r = run({"config"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const fs::path dumped = write("dumped.toml", r.out);
  // Parses back to exactly the defaults, every key included.
  const hardshock::Config loaded = hardshock::Config::load(dumped.string());
  EXPECT_EQ(loaded.to_toml(false), hardshock::Config().to_toml(false));
  EXPECT_NO_THROW(loaded.validate());
  for (const auto& k : hardshock::config_schema()) {
    const auto leaf = k.name.substr(k.name.find('.') + 1);
    EXPECT_NE(r.out.find(leaf + " = "), std::string::npos)
        << "key " << k.name << " missing from `hardshock config`";
    EXPECT_NE(r.out.find(allowed_range(k)), std::string::npos)
        << "range of " << k.name << " not documented";
  }
  // And the binary accepts it as a config file (tiny overrides so that it finishes at once).
  const Result run_it = run(
      concat(concat({"run", dumped.string()}, tiny_run_sets()), {"--out", (dir_ / "o").string()}));
  EXPECT_EQ(run_it.code, 0) << run_it.err;
  EXPECT_TRUE(fs::exists(dir_ / "o" / "summary.json"));
  // `config` takes no arguments.
  const Result extra = run({"config", "--bogus"});
  EXPECT_EQ(extra.code, 2);
  EXPECT_EQ(count_lines(extra.err), 1u) << extra.err;
}

TEST_F(Cli, HelpTextsExitZeroAndMentionEveryOption) {
  for (const char* flag : {"--help", "-h"}) {
    const Result top = run({flag});
    EXPECT_EQ(top.code, 0) << flag;
    for (const char* word : {"run", "config", "theory", "export-xyz", "--version"})
      EXPECT_NE(top.out.find(word), std::string::npos)
          << "`hardshock " << flag << "` does not mention " << word;
  }
  // Every command the top-level help lists is one the binary knows.
  const Result top = run({"--help"});
  std::istringstream lines(top.out);
  std::string line;
  bool in_commands = false;
  int commands = 0;
  while (std::getline(lines, line)) {
    if (line == "commands:") {
      in_commands = true;
      continue;
    }
    if (in_commands && line.empty()) break;
    std::smatch m;
    if (in_commands && std::regex_match(line, m, std::regex("^  ([a-z][a-z-]*)\\b.*"))) {
      ++commands;
      const Result probe = run({m[1].str(), "--definitely-not-an-option"});
      EXPECT_EQ(probe.err.find("command '" + m[1].str() + "' is unknown"), std::string::npos)
          << "help lists command " << m[1] << " that the binary does not know";
    }
  }
  EXPECT_GE(commands, 4);

  for (const char* flag : {"--help", "-h"}) {
    const Result rh = run({"run", flag});
    EXPECT_EQ(rh.code, 0) << flag;
    EXPECT_EQ(rh.err, "");
    for (const char* opt :
         {"--set", "--out", "--check", "--jobs", "--realizations-range", "--help", "-h"})
      EXPECT_NE(rh.out.find(opt), std::string::npos)
          << "`hardshock run " << flag << "` does not mention " << opt;
  }
  // Conversely, every option that `run --help` documents is accepted by the parser: with a bad
  // key after it, the error is about the key, not the option.
  // Option lines of the help: "  --name [ARG]   text"; an ARG (upper case) means it takes a value.
  const Result rh = run({"run", "--help"});
  std::map<std::string, bool> documented;  // option -> takes a value
  {
    std::istringstream in(rh.out);
    std::string l;
    const std::regex opt_line("^\\s+(?:-[a-z], )?(--[a-z][a-z-]*)( [A-Z][A-Z0-9:=_.]*)?\\s.*");
    while (std::getline(in, l)) {
      std::smatch m;
      if (std::regex_match(l, m, opt_line) && !documented.count(m[1].str()))
        documented[m[1].str()] = m[2].matched;
    }
  }
  EXPECT_GE(documented.size(), 6u);
  for (const auto& [opt, takes_value] : documented) {
    if (opt == "--help") continue;
    std::vector<std::string> args = {"run", opt};
    if (opt == "--set")
      args.push_back("system.n=10");
    else if (opt == "--out")
      args.push_back((dir_ / "never").string());
    else if (opt == "--jobs")
      args.push_back("1");
    else if (opt == "--realizations-range")
      args.push_back("0:1");
    else if (takes_value)
      args.push_back("1");
    args.insert(args.end(), {"--set", "no.such_key=1"});
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << opt;
    EXPECT_NE(r.err.find("no.such_key"), std::string::npos)
        << "documented option " << opt << " rejected: " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "never"));
  }
}

TEST_F(Cli, TinyRunWritesConfigAndSummaryAndRerunReproducesIt) {
  const fs::path out = dir_ / "runs" / "tiny";
  const Result r =
      run(concat(concat({"run"}, tiny_run_sets()), {"--out", out.string(), "--jobs", "2"}));
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "config.toml"));
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "summary.json"));
  for (const char* key : {"collisions", "activated_collisions", "energy_dissipated", "wall_seconds",
                          "collisions_per_second", "engine_collisions_per_second",
                          "sampling_fraction", "temperature", "compressibility",
                          "collision_frequency_ratio", "velocity_kurtosis", "activated_fraction"}) {
    ASSERT_TRUE(s.contains(key)) << "summary.json lacks " << key;
    EXPECT_TRUE(s[key].is_number()) << key;
  }
  // Sanity of the physics in the file: 200 disks for 2 tau1 is ~200 collisions per realization;
  // eps = 0.9 above u* = 1.5 dissipates.
  EXPECT_GT(s["collisions"].get<double>(), 100.0);
  EXPECT_GT(s["activated_collisions"].get<double>(), 0.0);
  EXPECT_GT(s["energy_dissipated"].get<double>(), 0.0);
  // stdout carries the same summary.
  EXPECT_EQ(physics_of(nlohmann::json::parse(r.out)), physics_of(s));
  // The written config is the resolved one (seed included) and reproduces the run exactly.
  const std::string written = slurp(out / "config.toml");
  EXPECT_NE(written.find("seed = 17"), std::string::npos) << written;
  const fs::path again = dir_ / "again";
  const Result r2 = run({"run", (out / "config.toml").string(), "--out", again.string()});
  ASSERT_EQ(r2.code, 0) << r2.err;
  const nlohmann::json s2 = nlohmann::json::parse(slurp(again / "summary.json"));
  EXPECT_EQ(physics_of(s2), physics_of(s))
      << "re-running the written config.toml changed the physics";
  EXPECT_EQ(slurp(again / "config.toml"), written);
  // The same run with the overlap audit on passes it (exit 0, no problems).
  const fs::path checked = dir_ / "checked";
  const Result r3 =
      run(concat(concat({"run"}, tiny_run_sets()), {"--out", checked.string(), "--check"}));
  ASSERT_EQ(r3.code, 0) << r3.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(checked / "summary.json")).value("overlap_problems", -1.0),
            0.0);
  // No temporaries left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(Cli, VersionAndUnknownCommand) {
  const Result v = run({"--version"});
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("hardshock"), std::string::npos);
  const Result u = run({"frobnicate"});
  EXPECT_EQ(u.code, 2);
  EXPECT_EQ(count_lines(u.err), 1u) << u.err;
  EXPECT_NE(u.err.find("frobnicate"), std::string::npos);
  const Result none = run({});
  EXPECT_EQ(none.code, 2) << "no command is a usage error";
}

// ---------------------------------------------------------------- one consistent CLI

namespace {
// A tiny shock run: 600 disks, the piston 4 lambda1 in; snapshots as given.
std::vector<std::string> tiny_shock(const std::string& out, const std::string& snapshots) {
  return {"run",
          "--set",
          "system.n=600",
          "--set",
          "run.thermalize=1",
          "--set",
          "run.piston_displacement=4",
          "--set",
          "sampling.snapshot_times=" + snapshots,
          "--out",
          out};
}
std::set<std::string> tree(const fs::path& d) {
  std::set<std::string> s;
  for (const auto& e : fs::recursive_directory_iterator(d)) {
    const std::string n = e.path().filename().string();
    if (n != "stdout.txt" && n != "stderr.txt") s.insert(fs::relative(e.path(), d).string());
  }
  return s;
}
}  // namespace

TEST_F(Cli, EverySubcommandHelpExitsZero) {
  for (const char* cmd : {"run", "sweep", "analyze", "report", "merge", "config", "theory",
                          "export-xyz", "export-gsd", "hydro", "compare"}) {
    const Result r = run({cmd, "--help"});
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.err;
    EXPECT_NE(r.out.find("usage: hardshock"), std::string::npos) << cmd << ": " << r.out;
  }
}

TEST_F(Cli, RepeatedVaryIsRejectedNotDropped) {
  std::ofstream(dir_ / "c.toml") << "scenario = \"shock\"\n";
  const auto before = tree(dir_);
  const Result r = run(
      {"sweep", "c.toml", "--vary", "bogus.key=1", "--vary", "piston.speed=abc", "--out", "sw"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("--vary"), std::string::npos) << r.err;
  EXPECT_EQ(tree(dir_), before);
}

TEST_F(Cli, ScenariosBringTheirDefaultsAndExplicitKeysWin) {
  const Result c = run({"config", "--scenario", "cooling"});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("[boundary]\n# "), std::string::npos);
  EXPECT_NE(c.out.find("x = \"periodic\""), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("model = \"restitution\""), std::string::npos) << c.out;
  const Result s = run({"config", "--scenario", "shock"});
  EXPECT_NE(s.out.find("x = \"wall\""), std::string::npos) << s.out;
  const Result bad = run({"config", "--scenario", "bogus"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(count_lines(bad.err), 1u) << bad.err;
  EXPECT_NE(bad.err.find("scenario"), std::string::npos) << bad.err;
  // `run --set scenario=cooling` alone runs (periodic box), and writes the resolved defaults.
  const Result r = run({"run", "--set", "scenario=cooling", "--set", "system.n=400", "--set",
                        "run.thermalize=1", "--set", "run.duration=0.5", "--set",
                        "sampling.interval=0.25", "--out", "cool", "--progress=off"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string cfg = slurp(dir_ / "cool" / "config.toml");
  EXPECT_NE(cfg.find("x = \"periodic\""), std::string::npos) << cfg;
  // An explicit value still wins, with the same one-line error when it is not allowed.
  const Result w =
      run({"run", "--set", "boundary.x=wall", "--set", "scenario=cooling", "--out", "never"});
  EXPECT_EQ(w.code, 2);
  EXPECT_EQ(count_lines(w.err), 1u) << w.err;
  EXPECT_NE(w.err.find("boundary.x"), std::string::npos) << w.err;
  EXPECT_FALSE(fs::exists(dir_ / "never"));
}

TEST_F(Cli, ExportsNeedFramesAndSnapshotFiles) {
  ASSERT_EQ(run(tiny_shock("none", "[]")).code, 0);
  const auto before = tree(dir_);
  for (const char* cmd : {"export-xyz", "export-gsd"}) {
    const Result e = run({cmd, "none/snapshots.h5", "out.file"});
    EXPECT_EQ(e.code, 2) << cmd << ": " << e.err;
    EXPECT_EQ(count_lines(e.err), 1u) << e.err;
    EXPECT_NE(e.err.find("no snapshot frames"), std::string::npos) << e.err;
    // A file of another kind: the one-line bad-input message too.
    const Result f = run({cmd, "none/fields.h5", "out.file"});
    EXPECT_EQ(f.code, 2) << cmd << ": " << f.err;
    EXPECT_EQ(count_lines(f.err), 1u) << f.err;
    EXPECT_NE(f.err.find("none/fields.h5"), std::string::npos) << f.err;
  }
  EXPECT_EQ(tree(dir_), before);
  // With frames: extended XYZ whose header OVITO and ASE read (species, radius, lattice).
  ASSERT_EQ(run(tiny_shock("some", "[0.1]")).code, 0);
  ASSERT_EQ(run({"export-xyz", "some/snapshots.h5", "s.xyz"}).code, 0);
  std::ifstream in(dir_ / "s.xyz");
  std::string n, header, first;
  std::getline(in, n);
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(n, "600");
  EXPECT_NE(header.find("Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3"), std::string::npos)
      << header;
  const auto d = nlohmann::json::parse(slurp(dir_ / "some" / "summary.json"))["diameter"];
  std::istringstream row(first);
  std::string species;
  double x, y, z, radius;
  row >> species >> x >> y >> z >> radius;
  EXPECT_EQ(species, "D");
  EXPECT_DOUBLE_EQ(radius, 0.5 * d.get<double>());
}

TEST_F(Cli, GsdExportReadsBackWithPythonGsd) {
  if (std::system("/usr/bin/python3 -c 'import gsd.hoomd, h5py' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3-gsd is not installed (scripts/install-deps.sh installs it)";
  ASSERT_EQ(run(tiny_shock("some", "[0.1, 0.2]")).code, 0);
  const Result e = run({"export-gsd", "some/snapshots.h5", "s.gsd"});
  ASSERT_EQ(e.code, 0) << e.err;
  const std::string check =
      "cd " + quote(dir_.string()) +
      " && /usr/bin/python3 -c \"import gsd.hoomd, json; t = gsd.hoomd.open('s.gsd', 'rb'); "
      "f = t[0]; print(json.dumps([len(t), int(f.particles.N), float(f.particles.diameter[0]), "
      "int(f.configuration.dimensions), f.particles.types]))\" > gsd.json";
  ASSERT_EQ(std::system(check.c_str()), 0);
  const auto g = nlohmann::json::parse(slurp(dir_ / "gsd.json"));
  const double d = nlohmann::json::parse(slurp(dir_ / "some" / "summary.json"))["diameter"];
  EXPECT_EQ(g[0], 2);
  EXPECT_EQ(g[1], 600);
  EXPECT_NEAR(g[2].get<double>(), d, 1e-6 * d);  // GSD stores float32
  EXPECT_EQ(g[3], 2);
  EXPECT_EQ(g[4], nlohmann::json::array({"D"}));
}

TEST_F(Cli, AFinishedRunIsNotOverwrittenWithoutOverwrite) {
  ASSERT_EQ(run(concat(concat({"run"}, tiny_run_sets()), {"--out", "d", "--progress=off"})).code,
            0);
  const std::string summary = slurp(dir_ / "d" / "summary.json");
  const Result r = run(concat(concat({"run"}, tiny_run_sets()),
                              {"--set", "run.seed=18", "--out", "d", "--progress=off"}));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "d" / "summary.json"), summary);
  const Result o = run(concat(concat({"run"}, tiny_run_sets()),
                              {"--set", "run.seed=18", "--out", "d", "--overwrite"}));
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_NE(slurp(dir_ / "d" / "summary.json"), summary);
  // merge --out is protected the same way.
  const Result m = run({"merge", "d", "--out", "d"});
  EXPECT_EQ(m.code, 2) << m.err;
  EXPECT_NE(m.err.find("--overwrite"), std::string::npos) << m.err;
}

TEST_F(Cli, InelasticCollapseStopsWithItsOwnExitCodeAndWritesNothing) {
  // The case that ran forever: eps = 0.3 gas compressed at the piston collapses (near 0.3 tau1
  // after the piston starts; the run would last 1.5 tau1, so the collapse does not hang on one
  // trajectory's timing).
  const Result r = run({"run", "--set", "system.n=3000", "--set", "run.thermalize=5", "--set",
                        "run.piston_displacement=30", "--set", "collision.model=restitution",
                        "--set", "collision.restitution=0.3", "--out", "col"});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
  for (const char* word : {"inelastic collapse", "t = ", "x = ", "tc", "restitution"})
    EXPECT_NE(r.err.find(word), std::string::npos) << word << ": " << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "col"));
}

TEST_F(Cli, ProgressLinesOffATerminalAndProvenanceInTheSummary) {
  // stderr is a file here: --progress=auto prints plain lines every 30 s (how many depends on
  // the machine's speed, so none or some; never terminal control); lines:0 prints one at every
  // check.
  const Result quiet =
      run(concat(concat({"run"}, tiny_run_sets()), {"--out", "pq", "--progress=auto"}));
  ASSERT_EQ(quiet.code, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find('\r'), std::string::npos) << "no terminal control off a terminal";
  std::istringstream lines(quiet.err);
  for (std::string line; std::getline(lines, line);)
    EXPECT_EQ(line.rfind("hardshock progress: ", 0), 0u) << "not a progress line: " << line;
  const Result a =
      run(concat(concat({"run"}, tiny_run_sets()), {"--out", "p", "--progress=lines:0"}));
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.err.find("hardshock progress: "), std::string::npos) << a.err;
  EXPECT_NE(a.err.find("realizations "), std::string::npos) << a.err;
  EXPECT_EQ(a.err.find('\r'), std::string::npos) << "no terminal control off a terminal";
  const Result off =
      run(concat(concat({"run"}, tiny_run_sets()), {"--out", "q", "--progress=off"}));
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_EQ(off.err, "");
  EXPECT_EQ(physics_of(nlohmann::json::parse(a.out)), physics_of(nlohmann::json::parse(off.out)))
      << "progress lines changed the run";
  const Result bad = run({"run", "--progress=sometimes", "--out", "never"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--progress"), std::string::npos) << bad.err;
  // Provenance: the build and a hash of the resolved config, as --version prints them.
  const auto s = nlohmann::json::parse(slurp(dir_ / "p" / "summary.json"));
  ASSERT_TRUE(s.contains("provenance")) << s.dump();
  const auto& p = s["provenance"];
  for (const char* k : {"version", "commit", "dirty", "build_type", "compiler", "config_hash"})
    EXPECT_TRUE(p.contains(k) && p[k].is_string()) << k;
  EXPECT_EQ(p["config_hash"].get<std::string>().size(), 16u);
  const Result v = run({"--version"});
  EXPECT_NE(v.out.find(p["commit"].get<std::string>()), std::string::npos) << v.out;
  // Every scenario reports the thermalized gas's kurtosis (2 for a Maxwellian).
  EXPECT_TRUE(s.contains("thermalized_velocity_kurtosis"));
  EXPECT_TRUE(s.contains("thermalized_velocity_kurtosis_sampling_stderr"));
}

namespace {
// Every dataset under g (recursively) that lacks the attribute `attr`.
void datasets_without(const hardshock::io::h5::Group& g, const std::string& path,
                      const std::string& attr, std::vector<std::string>& out) {
  for (const auto& child : g.children()) {
    const std::string p = path + "/" + child;
    if (g.is_group(child))
      datasets_without(g.open_group(child), p, attr, out);
    else if (!g.open_dataset(child).has_attr(attr))
      out.push_back(p);
  }
}
}  // namespace

TEST_F(Cli, EveryDatasetHasUnitsAndEveryFileItsProvenance) {
  namespace h5 = hardshock::io::h5;
  ASSERT_EQ(run({"run", "--set", "system.n=600", "--set", "run.thermalize=1", "--set",
                 "run.piston_displacement=10", "--set", "run.realizations=2", "--set",
                 "sampling.snapshot_times=[0.1]", "--set", "sampling.grid_times=[0.1]", "--out",
                 "u", "--progress=off"})
                .code,
            0);
  ASSERT_EQ(run({"analyze", "u"}).code, 0);
  const std::string hash = nlohmann::json::parse(slurp(dir_ / "u" / "summary.json"))
                               .at("provenance")
                               .at("config_hash")
                               .get<std::string>();
  for (const auto& [file, attr] : std::vector<std::pair<std::string, std::string>>{
           {"fields.h5", "units"}, {"analysis.h5", "units"}, {"snapshots.h5", "unit"}}) {
    const auto f = h5::File::open_read(dir_ / "u" / file);
    std::vector<std::string> missing;
    datasets_without(f, "", attr, missing);
    EXPECT_TRUE(missing.empty()) << file << ": no " << attr << " on " << missing.size()
                                 << " datasets, e.g. " << (missing.empty() ? "" : missing[0]);
  }
  for (const char* file : {"fields.h5", "analysis.h5"}) {
    const auto f = h5::File::open_read(dir_ / "u" / file);
    for (const char* a : {"hardshock_version", "hardshock_commit", "hardshock_dirty", "build_type",
                          "compiler", "config_hash"})
      EXPECT_TRUE(f.has_attr(a)) << file << " lacks " << a;
    EXPECT_EQ(f.attr_string("config_hash"), hash) << file;
  }
  const auto snap = h5::File::open_read(dir_ / "u" / "snapshots.h5");
  EXPECT_EQ(snap.open_group("h5md/creator").attr_string("config_hash"), hash);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "u" / "analysis.json"))["provenance"]["config_hash"],
            hash);
}
