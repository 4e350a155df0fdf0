// hardshock sweep: table, resumability and end-state registration.
#include "cli/sweep_command.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../checkpoint_helpers.hpp"

namespace hardshock {
namespace {
namespace fs = std::filesystem;

int sweep(const std::vector<std::string>& args, std::string* err_text = nullptr) {
  std::ostringstream out, err;
  const int rc = sweep_command(args, out, err);
  if (err_text) *err_text = err.str();
  return rc;
}

// A fresh directory under the temp dir holding the sweep's base config, DIR/base.toml.
fs::path fresh_sweep_dir(const char* name, const std::string& base_toml) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "base.toml") << base_toml;
  return dir;
}

TEST(Sweep, RunsEachPointOnceAndWritesTheTable) {
  const fs::path dir =
      fresh_sweep_dir("hardshock_sweep_test",
                      "scenario = \"shock\"\n[system]\nn = 2000\n[run]\nthermalize = "
                      "1.0\npiston_displacement = 12.0\n"
                      "[collision]\nthreshold = 10.0\n");
  const fs::path cfg = dir / "base.toml";
  const std::vector<std::string> args = {cfg.string(), "--vary", "piston.speed=1,12", "--out",
                                         (dir / "out").string()};
  ASSERT_EQ(sweep(args), 0);
  std::ifstream csv(dir / "out" / "sweep.csv");
  std::string provenance, header, row1, row2;
  std::getline(csv, provenance);
  EXPECT_EQ(provenance.rfind("# hardshock ", 0), 0u) << provenance;
  EXPECT_NE(provenance.find(" config_hash "), std::string::npos) << provenance;
  std::getline(csv, header);
  std::getline(csv, row1);
  std::getline(csv, row2);
  EXPECT_NE(header.find("shock_speed"), std::string::npos);
  EXPECT_NE(header.find("isothermal_pressure_ratio"), std::string::npos);
  // A weak piston (u_p = 1 = u*/10) never heats the gas to 8% of E_A: the elastic plateau.
  EXPECT_NE(row1.find("elastic_plateau"), std::string::npos) << row1;
  EXPECT_FALSE(row2.empty());
  EXPECT_TRUE(fs::exists(dir / "out" / "sweep.h5"));
  // Resumable: a second call reruns nothing (the summaries keep their timestamps).
  const auto t0 = fs::last_write_time(dir / "out" / "piston.speed=12" / "summary.json");
  std::string err;
  ASSERT_EQ(sweep(args, &err), 0);
  EXPECT_NE(err.find("already done"), std::string::npos) << err;
  EXPECT_EQ(fs::last_write_time(dir / "out" / "piston.speed=12" / "summary.json"), t0);
  fs::remove_all(dir);
}

TEST(Sweep, TheThermalCacheLeavesEveryPointUnchanged) {
  // Two points of one gas thermalize each realization once between them
  // (scenario/thermal_cache.hpp); each point's files are those of the sweep without the cache.
  const fs::path dir =
      fresh_sweep_dir("hardshock_sweep_cache_test",
                      "scenario = \"shock\"\n[system]\nn = 1500\n[run]\nthermalize = "
                      "1.0\npiston_displacement = 10.0\nrealizations = 2\n");
  const fs::path cfg = dir / "base.toml";
  auto args = [&](const char* out) {
    return std::vector<std::string>{
        cfg.string(), "--vary", "piston.speed=8,12", "--out", (dir / out).string(), "--jobs", "2"};
  };
  ASSERT_EQ(sweep(args("plain")), 0);
  auto cached = args("cached");
  cached.insert(cached.end(), {"--thermal-cache", (dir / "cache").string()});
  ASSERT_EQ(sweep(cached), 0);
  std::size_t entries = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir / "cache"))
    entries += e.is_regular_file();
  EXPECT_EQ(entries, 2u) << "one entry per realization, shared by the two points";
  for (const char* point : {"piston.speed=8", "piston.speed=12"})
    for (const char* f : {"fields.h5", "snapshots.h5"})
      EXPECT_EQ(testing::slurp(dir / "plain" / point / f),
                testing::slurp(dir / "cached" / point / f))
          << point << "/" << f;
  EXPECT_EQ(testing::slurp(dir / "plain" / "sweep.h5"),
            testing::slurp(dir / "cached" / "sweep.h5"));
  fs::remove_all(dir);
}

TEST(Sweep, BadVaryIsAOneLineError) {
  std::string err;
  EXPECT_EQ(sweep({"--vary", "piston.speed"}, &err), 2);
  EXPECT_NE(err.find("--vary"), std::string::npos);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1);
  EXPECT_EQ(sweep({"--vary", "nope.key=1,2"}, &err), 2);
  EXPECT_NE(err.find("nope.key"), std::string::npos);
  EXPECT_EQ(sweep({"--vary", "piston.speed=-1"}, &err), 2);
  EXPECT_NE(err.find("piston.speed"), std::string::npos);
}

}  // namespace
}  // namespace hardshock
