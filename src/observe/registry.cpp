#include "observe/registry.hpp"

#include <algorithm>

#include "observe/pair_correlation.hpp"
#include "observe/upstream_noise.hpp"
#include "observe/velocity_distribution.hpp"
#include "observe/virial_pressure.hpp"
#include "observe/vorticity.hpp"

namespace hardshock {

const std::vector<ObservableInfo>& observable_registry() {
  // One line per observable; the order is the order of the outputs.
  static const std::vector<ObservableInfo> table = {
      {.name = PairCorrelation::kName,
       .help = "radial distribution function g(r) from contact, and its contact value",
       // Not an equilibrium default: a sample costs 0.4-0.8 tau1 of the dynamics (eta 0.1-0.65),
       // which at its 2 tau1 interval made a run 20-40% slower (issue 18: sampling < 5%).
       .scenarios = {"cooling"},
       .allowed = {"equilibrium", "cooling"},
       .make = PairCorrelation::make},
      {.name = VelocityDistribution::kName,
       .help = "distribution of c_x and of the speed in thermal-speed units, against "
               "Maxwell-Boltzmann, and the Sonine coefficient a2",
       .scenarios = {"equilibrium", "cooling"},
       .allowed = {"equilibrium", "cooling"},
       .make = VelocityDistribution::make},
      {.name = Vorticity::kName,
       .help = "vorticity and baroclinic production on a piston-frame grid, enstrophy of the "
               "relaxation zone (observe/vorticity.hpp)",
       .scenarios = {},
       .allowed = {"shock"},
       .make = make_vorticity},
      {.name = VirialPressure::kName,
       .help = "pressure in strips from the collisional virial, beside the Helfand and "
               "Kolafa-Rottner EOS pressures of the strip (observe/virial_pressure.hpp)",
       .scenarios = {},
       .allowed = {"shock", "equilibrium"},
       .make = make_virial_pressure},
      {.name = UpstreamNoise::kName,
       .help = "transverse density spectra of the gas upstream (at the start and just ahead of "
               "the front) and of the relaxation zone, per realization "
               "(observe/upstream_noise.hpp)",
       .scenarios = {},
       .allowed = {"shock"},
       .make = make_upstream_noise},
  };
  return table;
}

namespace {
std::string trimmed(std::string_view s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string_view::npos) return {};
  const auto b = s.find_last_not_of(" \t");
  return std::string(s.substr(a, b - a + 1));
}

bool contains(const std::vector<std::string_view>& v, std::string_view x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}
}  // namespace

std::vector<std::unique_ptr<Observable>> make_observables(const Config& cfg,
                                                          std::string_view scenario,
                                                          const ObservableSetup& setup) {
  const std::string list = cfg.string("observe.list");
  std::vector<std::string> names;
  for (std::size_t a = 0; a <= list.size();) {
    const std::size_t b = std::min(list.find(',', a), list.size());
    if (std::string t = trimmed(std::string_view(list).substr(a, b - a)); !t.empty())
      names.push_back(std::move(t));
    a = b + 1;
  }
  const auto& reg = observable_registry();
  auto allowed_in_scenario = [&] {
    std::string out = "\"default\", \"none\"";
    for (const auto& o : reg)
      if (contains(o.allowed, scenario)) out += ", \"" + std::string(o.name) + "\"";
    return out;
  };
  const bool all_default = names.size() == 1 && names[0] == "default";
  const bool none = names.size() == 1 && names[0] == "none";
  for (const auto& n : names) {
    const auto it =
        std::find_if(reg.begin(), reg.end(), [&](const auto& o) { return o.name == n; });
    const bool ok = (names.size() == 1 && (n == "default" || n == "none")) ||
                    (it != reg.end() && contains(it->allowed, scenario));
    if (!ok)
      throw ConfigError("config key 'observe.list' = \"" + list + "\": \"" + n +
                        "\" is not an observable of scenario \"" + std::string(scenario) +
                        "\" (allowed: " + allowed_in_scenario() + ")");
  }
  std::vector<std::unique_ptr<Observable>> out;
  if (none) return out;
  for (const auto& o : reg) {
    const bool wanted = all_default ? contains(o.scenarios, scenario)
                                    : std::find(names.begin(), names.end(), o.name) != names.end();
    if (wanted) out.push_back(o.make(cfg, setup));
  }
  return out;
}

}  // namespace hardshock
