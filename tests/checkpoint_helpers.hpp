#pragma once
// Shared by the checkpoint tests (tests/scenario/checkpoint_test.cpp, in process, and
// tests/cli/checkpoint_cli_test.cpp, through the binary) and the thermal cache's
// (tests/scenario/thermal_cache_test.cpp): file bytes, the physics of a summary, a fresh scratch
// directory per test, and a shock run into a directory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "io/atomic_file.hpp"
#include "scenario/shock.hpp"
#include "scenario/summary_stats.hpp"

namespace hardshock::testing {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A summary without its wall-clock keys (top level and per realization): what a resumed run
/// must reproduce exactly.
inline nlohmann::json physics_of(nlohmann::json s) {
  s = without_wall_clock(std::move(s));
  if (s.contains("provenance")) s["provenance"].erase("date");  // the day it was written
  return s;
}

/// An empty directory named after the running test (removed first if it exists).
inline std::filesystem::path fresh_test_dir(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto dir =
      std::filesystem::temp_directory_path() /
      (prefix + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The shock scenario's ensemble of `c` with `opt`, written to `dir`; its summary.
inline nlohmann::json shock_run(const Config& c, const std::filesystem::path& dir,
                                RunOptions opt = {}) {
  io::OutputDir out(dir);
  const auto s = run_shock(c, opt, out);
  out.keep();
  return s;
}

}  // namespace hardshock::testing
