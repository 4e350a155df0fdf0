#pragma once
// The scenarios by name: one entry per choice of the config key `scenario`, what `hardshock run`
// and `hardshock merge` dispatch on (each scenario runs on scenario/driver.hpp).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "scenario/setup.hpp"

namespace hardshock {

struct ScenarioEntry {
  const char* name;
  /// Runs the ensemble (RunOptions' range of it), writes the outputs, returns the summary.
  nlohmann::json (*run)(const Config&, const RunOptions&, io::OutputDir&);
  /// Merges parts (run directories of disjoint realizations of the config) into `dir`.
  nlohmann::json (*merge)(const Config&, const std::vector<std::filesystem::path>&, io::OutputDir&);
  /// The checks a run makes only as it builds its parts (ConfigError), without running.
  void (*check)(const Config&);
};

/// The entry of scenario `name`; std::logic_error for a name without one (never another
/// scenario: the schema's choices and this table must agree).
const ScenarioEntry& scenario_entry(const std::string& name);

}  // namespace hardshock
