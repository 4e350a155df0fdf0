// hardshock sweep: table, resumability and end-state registration.
#include "cli/sweep_command.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hardshock {
namespace {
namespace fs = std::filesystem;

int sweep(const std::vector<std::string>& args, std::string* err_text = nullptr) {
  std::ostringstream out, err;
  const int rc = sweep_command(args, out, err);
  if (err_text) *err_text = err.str();
  return rc;
}

TEST(Sweep, RunsEachPointOnceAndWritesTheTable) {
  const fs::path dir = fs::temp_directory_path() / "hardshock_sweep_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path cfg = dir / "base.toml";
  std::ofstream(cfg) << "scenario = \"shock\"\n[system]\nn = 2000\n[run]\nthermalize = "
                        "1.0\npiston_displacement = 12.0\n"
                        "[collision]\nthreshold = 10.0\n";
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
