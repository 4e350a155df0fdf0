#include "scenario/scenarios.hpp"

#include <stdexcept>

#include "scenario/cooling.hpp"
#include "scenario/equilibrium.hpp"
#include "scenario/shock.hpp"

namespace hardshock {

const ScenarioEntry& scenario_entry(const std::string& name) {
  static const ScenarioEntry kScenarios[] = {
      {.name = "equilibrium",
       .run = [](const Config& c, const RunOptions& o,
                 io::OutputDir& d) { return run_equilibrium(c, o, d); },
       .merge = merge_equilibrium,
       .check = check_equilibrium},
      {.name = "shock", .run = run_shock, .merge = merge_shock, .check = check_shock},
      {.name = "cooling", .run = run_cooling, .merge = merge_cooling, .check = check_cooling},
  };
  for (const auto& e : kScenarios)
    if (name == e.name) return e;
  throw std::logic_error("scenario \"" + name + "\" has no entry in scenario/scenarios.cpp");
}

}  // namespace hardshock
