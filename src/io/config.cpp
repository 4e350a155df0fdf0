#include "io/config.hpp"

#include <toml++/toml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "io/text_file.hpp"
#include "physics/collision_models.hpp"
#include "physics/initial_state.hpp"

namespace hardshock {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A real or integer key: its range as named bounds (closed unless marked open).
struct RealRange {
  double min, max;
  bool min_open = false, max_open = false;
};
KeySpec ranged_key(KeyType type, std::string name, std::string default_value, RealRange r,
                   std::string unit, std::string help) {
  return KeySpec{.name = std::move(name),
                 .type = type,
                 .default_value = std::move(default_value),
                 .min = r.min,
                 .max = r.max,
                 .min_open = r.min_open,
                 .max_open = r.max_open,
                 .choices = {},
                 .unit = std::move(unit),
                 .help = std::move(help)};
}
KeySpec real_key(std::string name, std::string default_value, RealRange r, std::string unit,
                 std::string help) {
  return ranged_key(KeyType::Real, std::move(name), std::move(default_value), r, std::move(unit),
                    std::move(help));
}
KeySpec integer_key(std::string name, std::string default_value, RealRange r, std::string unit,
                    std::string help) {
  return ranged_key(KeyType::Integer, std::move(name), std::move(default_value), r, std::move(unit),
                    std::move(help));
}

/// A string key without a unit or fixed choices (add them to .choices after).
KeySpec string_key(std::string name, std::string default_value, std::string help) {
  return {.name = std::move(name),
          .type = KeyType::String,
          .default_value = std::move(default_value),
          .min = 0,
          .max = 0,
          .min_open = false,
          .max_open = false,
          .choices = {},
          .unit = "-",
          .help = std::move(help)};
}

std::vector<KeySpec> build_schema() {
  using K = KeyType;
  std::vector<KeySpec> s;
  auto add = [&](KeySpec k) { s.push_back(std::move(k)); };
  add({"scenario",
       K::String,
       "\"shock\"",
       0,
       0,
       false,
       false,
       {"equilibrium", "shock", "cooling"},
       "-",
       "what to simulate: an equilibrium gas, the piston-driven shock, or homogeneous cooling"});
  // 2e7 disks take ~5 GB; beyond that a run does not fit this class of machine.
  add(integer_key("system.n", "30000", {.min = 1, .max = 2e7}, "-", "number of disks N"));
  add(real_key("system.packing_fraction", "0.012", {.min = 0, .max = 0.75, .min_open = true}, "-",
               "initial packing fraction eta1 = N pi d^2 / (4 Lx Ly)"));
  add(real_key("system.aspect_ratio", "10.052325581395349",
               {.min = 0, .max = 1e6, .min_open = true}, "-",
               "box aspect ratio Lx/Ly (the paper: 172.9 x 17.2)"));
  // The collision models and their parameters come from their one home,
  // physics/collision_models.cpp.
  {
    KeySpec model = string_key("collision.model", "\"activated\"", "disk-disk rule: ");
    for (const CollisionModel& m : collision_models()) {
      model.help += std::string(model.choices.empty() ? "" : "; ") + std::string(m.help);
      model.choices.emplace_back(m.name);
    }
    add(std::move(model));
    for (const CollisionParameter& p : collision_parameters())
      add({.name = std::string(p.key),
           .type = K::Real,
           .default_value = std::string(p.default_value),
           .min = p.min,
           .max = p.max,
           .min_open = p.min_open,
           .max_open = p.max_open,
           .choices = {},
           .unit = std::string(p.unit),
           .help = std::string(p.help)});
  }
  add({"boundary.x",
       K::String,
       "\"wall\"",
       0,
       0,
       false,
       false,
       {"wall", "periodic"},
       "-",
       "x boundaries (the shock scenario needs walls: piston at x = 0, far wall at Lx)"});
  add({"boundary.y",
       K::String,
       "\"wall\"",
       0,
       0,
       false,
       false,
       {"wall", "periodic"},
       "-",
       "y boundaries (side walls)"});
  add(real_key("piston.speed", "20.0", {.min = 0, .max = 1e6}, "u_rms1",
               "piston speed u_p along +x (shock scenario)"));
  // 15 tau1: the lattice start's equal speeds (kurtosis 1) reach a Maxwellian (kurtosis 2) to
  // within 0.3% (N = 30,000, eta 0.012, 4 realizations: 1.815 after 5 tau1, 1.975 after 10,
  // 1.995 +- 0.004 after 15, 1.994 after 20). summary.json reports thermalized_velocity_kurtosis.
  add(real_key("run.thermalize", "15.0", {.min = 0, .max = 1e9}, "tau1",
               "thermalization time before anything is measured (piston at rest; 15 tau1 bring the "
               "velocity kurtosis to its Maxwellian value 2 within 0.5%)"));
  add(real_key("run.duration", "10.0", {.min = 0, .max = 1e12, .min_open = true}, "tau1",
               "measured time after thermalization"));
  add(real_key("run.piston_displacement", "156.0", {.min = 0, .max = 1e12}, "lambda1",
               "shock scenario: stop when the piston has moved this far (0: use run.duration)"));
  add(real_key(
      "run.stop_front_fraction", "0.0", {.min = 0, .max = 1, .max_open = true}, "-",
      "shock scenario: stop early once the shock front passes this fraction of Lx (0: never)"));
  add(integer_key("run.seed", "1", {.min = 0, .max = 9.2e18}, "-",
                  "base random seed; realization k uses a seed derived from it and k"));
  add(integer_key("run.realizations", "1", {.min = 1, .max = 1e7}, "-",
                  "independent realizations in the ensemble"));
  add(real_key("run.checkpoint_interval", "0.0", {.min = 0, .max = 1e9}, "s (wall)",
               "checkpoint: save each realization in progress at its first regrid this long after "
               "its last save, and every finished one, in DIR/checkpoint/ (0: never; continue with "
               "run --resume DIR)"));
  add(real_key("sampling.interval", "0.05", {.min = 0, .max = 1e9, .min_open = true}, "tau1",
               "time between samples of the coarse-grained fields (equilibrium scenario: of its "
               "temperature and velocity moments, default 1 tau1, about one collision per disk)"));
  add(real_key("sampling.strip_width", "0.5", {.min = 0, .max = 1e9, .min_open = true}, "lambda1",
               "width of the strips parallel to the piston"));
  add(real_key("sampling.grid_cell", "0.5", {.min = 0, .max = 1e9, .min_open = true}, "lambda1",
               "cell size of the 2D coarse-grained density/velocity grid"));
  add({"sampling.grid_times",
       K::RealList,
       "[]",
       0,
       1e12,
       false,
       false,
       {},
       "tau1",
       "times (after thermalization) of the 2D coarse-grained grids"});
  add({"sampling.snapshot_times",
       K::RealList,
       "[0.3, 1.5, 2.7, 3.9]",
       0,
       1e12,
       false,
       false,
       {},
       "tau1",
       "times (after thermalization) of the particle snapshots"});
  add(integer_key("sampling.snapshot_realizations", "1", {.min = 0, .max = 1e7}, "-",
                  "particle snapshots are written for this many first realizations"));
  // Observables (observe/registry.cpp); one table, so after every sampling.* key.
  add(string_key("observe.list", "\"default\"",
                 "observables to run (observe/registry.cpp), comma-separated: \"default\" = the "
                 "scenario's own, \"none\", or names, e.g. \"pair_correlation, "
                 "velocity_distribution\""));
  add(real_key("observe.pair_correlation.r_max", "4.0", {.min = 1, .max = 1e6, .min_open = true},
               "d",
               "pair_correlation: g(r) from contact out to this distance, in disk diameters "
               "(at most half the shortest periodic side)"));
  add(real_key("observe.pair_correlation.bin_width", "0.02", {.min = 0, .max = 1, .min_open = true},
               "d",
               "pair_correlation: width of the g(r) bins, in disk diameters (the contact value "
               "is fit through the first 5)"));
  add(real_key("observe.pair_correlation.interval", "2.0", {.min = 0, .max = 1e9}, "tau1",
               "pair_correlation: time between samples of g(r) (a sample costs about as much "
               "CPU as 0.4-0.8 tau1 of the dynamics at eta 0.1-0.65, so the default adds 20-40%; "
               "0: sampling.interval)"));
  add(real_key("observe.velocity_distribution.c_max", "4.0",
               {.min = 0, .max = 100, .min_open = true}, "v_T",
               "velocity_distribution: histograms of c_x over [-c_max, c_max) and of the speed "
               "over [0, c_max), in thermal speeds v_T = sqrt(2 T)"));
  add(real_key("observe.velocity_distribution.bin_width", "0.05",
               {.min = 0, .max = 10, .min_open = true}, "v_T",
               "velocity_distribution: bin width (rounded so that whole bins fill [0, c_max))"));
  add(real_key("observe.velocity_distribution.interval", "1.0", {.min = 0, .max = 1e9}, "tau1",
               "velocity_distribution: time between samples, about one collision time by "
               "default, two in the equilibrium scenario (0: sampling.interval)"));
  add(real_key("observe.vorticity.cell", "0.0", {.min = 0, .max = 1e9}, "lambda1",
               "vorticity observable: cell side of its piston-frame grid (0: sampling.grid_cell; "
               "the side along y is adjusted to tile Ly)"));
  add(real_key("observe.vorticity.interval", "0.2", {.min = 0, .max = 1e9, .min_open = true},
               "tau1", "vorticity observable: time between its frames (from the piston start)"));
  add(real_key("observe.vorticity.depth", "32.0", {.min = 0, .max = 1e9}, "lambda1",
               "vorticity observable: extent of its grid from the piston face (0: the whole box); "
               "memory 360 bytes per cell and frame"));
  add(real_key("observe.virial_pressure.strip", "0.0", {.min = 0, .max = 1e9}, "lambda1",
               "virial_pressure observable: width of its strips (0: sampling.strip_width)"));
  add(real_key("observe.virial_pressure.interval", "0.2", {.min = 0, .max = 1e9}, "tau1",
               "virial_pressure observable: time between its frames, each closing the window "
               "its collisional virial covers (0: sampling.interval)"));
  add(real_key("observe.upstream_noise.interval", "0.2", {.min = 0, .max = 1e9}, "tau1",
               "upstream_noise observable: time between its frames (0: sampling.interval)"));
  add(real_key("observe.upstream_noise.gap", "1.0", {.min = 0, .max = 1e9}, "lambda1",
               "upstream_noise observable: the 'ahead' region starts this far beyond the front"));
  add(real_key("observe.upstream_noise.depth", "8.0", {.min = 0, .max = 1e9, .min_open = true},
               "lambda1", "upstream_noise observable: extent of the 'ahead' region"));
  // Inelastic collapse guard (every scenario) and the cooling scenario's clustering onset.
  add(integer_key("collapse.collisions", "1000", {.min = 10, .max = 1e9}, "-",
                  "inelastic collapse guard: a run stops (exit 3) when one disk collides more than "
                  "this many times within collapse.window mean free times"));
  add(real_key("collapse.window", "1e-06", {.min = 0, .max = 1e-2, .min_open = true},
               "mean free times",
               "inelastic collapse guard: the span, as a fraction of the current mean free time "
               "(1 tau1 outside the cooling scenario), that collapse.collisions must fill"));
  add(real_key("cooling.clustering_threshold", "0.05",
               {.min = 0, .max = 1, .min_open = true, .max_open = true}, "-",
               "cooling scenario: the clustering time is when T departs from the homogeneous "
               "reference by this relative amount"));
  add(real_key(
      "neighbour.cell_occupancy", "0.0", {.min = 0, .max = 1e3}, "disks",
      "target mean number of disks per neighbour cell, 0: automatic from the local packing "
      "fraction "
      "(about 3 at eta 0.012, 1 at 0.1; cells are never smaller than d)"));
  add(real_key(
      "neighbour.regrid_interval", "0.0", {.min = 0, .max = 1e9}, "tau1",
      "rebuild the density-adapted cell grid (it moves with the piston) this often; 0: each time "
      "the "
      "elastic-Hugoniot shock front has moved 2 lambda1 ahead of the piston (2/(D-u_p) tau1)"));
  // `hardshock hydro` (the continuum model of the piston problem, docs/HYDRO.md); `run` ignores
  // these.
  add({"hydro.model",
       K::String,
       "\"euler\"",
       0,
       0,
       false,
       false,
       {"euler", "navier-stokes"},
       "-",
       "hardshock hydro: compressible Euler with the Helfand EOS and the activated cooling "
       "source, or Navier-Stokes (plus Enskog viscosity and heat conduction of hard disks)"});
  add(real_key("hydro.cells_per_lambda", "20.0", {.min = 0, .max = 1000, .min_open = true},
               "1/lambda1", "hardshock hydro: finite-volume cells per initial mean free path"));
  add(real_key("hydro.cfl", "0.5", {.min = 0, .max = 1, .min_open = true}, "-",
               "hardshock hydro: Courant number of the time step, dt = cfl dx / max(|u| + c)"));
  add({"hydro.limiter",
       K::String,
       "\"van-leer\"",
       0,
       0,
       false,
       false,
       {"van-leer", "minmod", "mc", "none"},
       "-",
       "hardshock hydro: slope limiter of the MUSCL-Hancock reconstruction (none: first order)"});
  return s;
}

std::string type_name(KeyType t) {
  switch (t) {
    case KeyType::Integer:
      return "an integer";
    case KeyType::Real:
      return "a number";
    case KeyType::String:
      return "a string";
    case KeyType::Bool:
      return "true or false";
    case KeyType::RealList:
      return "a list of numbers";
  }
  return "?";
}

std::string format_real(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest exact round trip
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // stays a TOML float
  return s;
}

std::string show(const ConfigValue& v) {
  struct V {
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const {
      if (std::isnan(d)) return "nan";
      if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
      return format_real(d);
    }
    std::string operator()(const std::string& s) const { return "\"" + s + "\""; }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(const std::vector<double>& l) const {
      std::string r = "[";
      for (std::size_t k = 0; k < l.size(); ++k) r += (k ? ", " : "") + (*this)(l[k]);
      return r + "]";
    }
  };
  return std::visit(V{}, v);
}

[[noreturn]] void fail_range(const KeySpec& k, const std::string& value) {
  throw ConfigError("config key '" + k.name + "' = " + value + " is out of range: allowed " +
                    allowed_range(k));
}

void check_number(const KeySpec& k, double v, const std::string& shown) {
  if (!std::isfinite(v) && !(std::isinf(v) && v > 0 && k.max == kInf)) fail_range(k, shown);
  if (v < k.min || (k.min_open && v == k.min) || v > k.max || (k.max_open && v == k.max))
    fail_range(k, shown);
}

ConfigValue checked(const KeySpec& k, ConfigValue v) {
  const std::string shown = show(v);
  switch (k.type) {
    case KeyType::Integer: {
      if (!std::holds_alternative<std::int64_t>(v))
        throw ConfigError("config key '" + k.name + "' = " + shown +
                          " has the wrong type: expected " + type_name(k.type));
      check_number(k, static_cast<double>(std::get<std::int64_t>(v)), shown);
      break;
    }
    case KeyType::Real: {
      if (std::holds_alternative<std::int64_t>(v))
        v = static_cast<double>(std::get<std::int64_t>(v));
      if (!std::holds_alternative<double>(v))
        throw ConfigError("config key '" + k.name + "' = " + shown +
                          " has the wrong type: expected " + type_name(k.type));
      check_number(k, std::get<double>(v), shown);
      break;
    }
    case KeyType::String: {
      if (!std::holds_alternative<std::string>(v))
        throw ConfigError("config key '" + k.name + "' = " + shown +
                          " has the wrong type: expected " + type_name(k.type));
      const auto& s = std::get<std::string>(v);
      bool ok = k.choices.empty();
      for (const auto& c : k.choices) ok = ok || c == s;
      if (!ok) fail_range(k, shown);
      break;
    }
    case KeyType::Bool:
      if (!std::holds_alternative<bool>(v))
        throw ConfigError("config key '" + k.name + "' = " + shown +
                          " has the wrong type: expected " + type_name(k.type));
      break;
    case KeyType::RealList: {
      if (!std::holds_alternative<std::vector<double>>(v))
        throw ConfigError("config key '" + k.name + "' = " + shown +
                          " has the wrong type: expected " + type_name(k.type));
      for (double x : std::get<std::vector<double>>(v)) check_number(k, x, shown);
      if (std::get<std::vector<double>>(v).size() > 100000)
        fail_range(k, "(a list of over 100000 numbers)");
      break;
    }
  }
  return v;
}

// Converts a parsed TOML node to a ConfigValue (the type check is done by `checked`).
ConfigValue from_node(const KeySpec& k, const toml::node& n) {
  if (auto i = n.as_integer()) return i->get();
  if (auto f = n.as_floating_point()) return f->get();
  if (auto s = n.as_string()) return s->get();
  if (auto b = n.as_boolean()) return b->get();
  std::ostringstream shown;  // the offending value as written, for the message
  if (auto a = n.as_array()) {
    std::vector<double> out;
    for (const auto& e : *a) {
      if (auto i = e.as_integer())
        out.push_back(static_cast<double>(i->get()));
      else if (auto f = e.as_floating_point())
        out.push_back(f->get());
      else {
        shown << *a;
        throw ConfigError("config key '" + k.name + "' = " + shown.str() +
                          " has the wrong type: allowed " + allowed_range(k));
      }
    }
    return out;
  }
  if (auto t = n.as_table())
    shown << *t;
  else
    shown << "(a " << n.type() << ")";
  throw ConfigError("config key '" + k.name + "' = " + shown.str() +
                    " has the wrong type: expected " + type_name(k.type));
}

ConfigValue parse_literal(const KeySpec& k, const std::string& text) {
  // Strings may be given bare on the command line: --set collision.model=elastic.
  if (k.type == KeyType::String && (text.empty() || (text.front() != '"' && text.front() != '\'')))
    return text;
  toml::table r;
  try {
    r = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    throw ConfigError("config key '" + k.name + "' = " + text + " is not " + type_name(k.type));
  }
  const toml::node* n = r.get("v");
  if (!n)
    throw ConfigError("config key '" + k.name + "' = " + text + " is not " + type_name(k.type));
  return from_node(k, *n);
}

void walk(const toml::table& t, const std::string& prefix, Config& cfg) {
  for (const auto& [key, node] : t) {
    const std::string name =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const toml::table* sub = node.as_table()) {
      walk(*sub, name, cfg);
      continue;
    }
    const KeySpec* spec = find_key(name);
    if (!spec)
      throw ConfigError("config key '" + name +
                        "' is unknown (see `hardshock config` for every key)");
    cfg.set_value(name, from_node(*spec, node));
  }
}

}  // namespace

const std::vector<KeySpec>& config_schema() {
  static const std::vector<KeySpec> s = build_schema();
  return s;
}

const KeySpec* find_key(const std::string& name) {
  for (const auto& k : config_schema())
    if (k.name == name) return &k;
  return nullptr;
}

bool same_resolved_config(const std::filesystem::path& file, const Config& cfg) {
  const std::optional<std::string> text = io::try_read_text(file);
  if (!text) return false;
  const std::string now = cfg.to_toml(false);
  if (*text == now) return true;
  try {
    return Config::load(file.string()).to_toml(false) == now;
  } catch (const std::exception&) {
    return false;
  }
}

std::string allowed_range(const KeySpec& k) {
  if (k.type == KeyType::String) {
    if (k.choices.empty()) return "a string";
    std::string r = "one of ";
    for (std::size_t i = 0; i < k.choices.size(); ++i) r += (i ? ", " : "") + k.choices[i];
    return r;
  }
  if (k.type == KeyType::Bool) return "true or false";
  auto num = [&](double v) {
    if (std::isinf(v)) return std::string(v > 0 ? "inf" : "-inf");
    if (k.type == KeyType::Integer) return std::to_string(static_cast<long long>(v));
    std::ostringstream o;
    o << v;
    return o.str();
  };
  std::string r =
      (k.min_open ? "(" : "[") + num(k.min) + ", " + num(k.max) + (k.max_open ? ")" : "]");
  return k.type == KeyType::RealList ? "a list of numbers in " + r : r;
}

const std::vector<ScenarioDefault>& scenario_defaults() {
  static const std::vector<ScenarioDefault> d = {
      {.scenario = "equilibrium", .key = "boundary.x", .value = "\"periodic\""},
      {.scenario = "equilibrium", .key = "boundary.y", .value = "\"periodic\""},
      {.scenario = "equilibrium", .key = "system.aspect_ratio", .value = "1.0"},
      // One sample per Enskog mean free time (tau1 at the run's packing fraction, PHYSICS.md):
      // about one collision per disk. Velocities only change in collisions, so samples closer
      // than that repeat each other, while each costs a sync of every disk: at 0.05 tau1 that
      // made a dense run 1.5x slower (issue 18).
      {.scenario = "equilibrium", .key = "sampling.interval", .value = "1.0"},
      // Its histograms every two: with the sampler's sync they kept the sampling under 5% at
      // eta 0.65 (issue 18). A scenario default, so the other scenarios' configs stay as they were.
      {.scenario = "equilibrium", .key = "observe.velocity_distribution.interval", .value = "2.0"},
      {.scenario = "cooling", .key = "boundary.x", .value = "\"periodic\""},
      {.scenario = "cooling", .key = "boundary.y", .value = "\"periodic\""},
      {.scenario = "cooling", .key = "system.aspect_ratio", .value = "1.0"},
      {.scenario = "cooling", .key = "collision.model", .value = "\"restitution\""},
  };
  return d;
}

Config::Config() {
  for (const auto& k : config_schema()) values_[k.name] = parse_literal(k, k.default_value);
}

void Config::apply_scenario_defaults() {
  const std::string& sc = string("scenario");
  for (const auto& k : config_schema()) {
    if (given_.contains(k.name) || k.name == "scenario") continue;
    std::string literal = k.default_value;
    for (const auto& d : scenario_defaults())
      if (d.scenario == sc && d.key == k.name) literal = d.value;
    values_[k.name] = parse_literal(k, literal);
  }
}

Config Config::load(const std::string& path) {
  Config cfg;
  if (path.empty()) return cfg;
  std::ifstream probe(path);
  if (!probe) throw ConfigError("config file '" + path + "' cannot be read");
  toml::table r;
  try {
    r = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw ConfigError("config file '" + path + "' is not valid TOML (line " +
                      std::to_string(e.source().begin.line) + "): " + std::string(e.description()));
  }
  walk(r, "", cfg);
  return cfg;
}

void Config::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set '" + assignment + "' is not KEY=VALUE");
  const std::string key = assignment.substr(0, eq);
  const KeySpec* spec = find_key(key);
  if (!spec)
    throw ConfigError("config key '" + key + "' is unknown (see `hardshock config` for every key)");
  set_value(key, parse_literal(*spec, assignment.substr(eq + 1)));
}

void Config::set_value(const std::string& key, ConfigValue v) {
  const KeySpec* spec = find_key(key);
  if (!spec)
    throw ConfigError("config key '" + key + "' is unknown (see `hardshock config` for every key)");
  values_[key] = checked(*spec, std::move(v));
  given_.insert(key);
  if (key == "scenario") apply_scenario_defaults();
}

std::int64_t Config::integer(const std::string& key) const {
  return std::get<std::int64_t>(values_.at(key));
}
double Config::real(const std::string& key) const {
  return std::get<double>(values_.at(key));
}
const std::string& Config::string(const std::string& key) const {
  return std::get<std::string>(values_.at(key));
}
bool Config::boolean(const std::string& key) const {
  return std::get<bool>(values_.at(key));
}
const std::vector<double>& Config::reals(const std::string& key) const {
  return std::get<std::vector<double>>(values_.at(key));
}

void Config::validate() const {
  const auto n = static_cast<std::size_t>(integer("system.n"));
  const double eta = real("system.packing_fraction");
  const SystemGeometry g = make_geometry(n, eta, real("system.aspect_ratio"));
  const std::size_t cap = lattice_capacity(g);
  if (cap < n) {
    // The largest packing fraction whose lattice start holds N disks in this box shape.
    double lo = 0.0, hi = eta;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (lattice_capacity(make_geometry(n, mid, real("system.aspect_ratio"))) >= n ? lo : hi) = mid;
    }
    throw ConfigError("config key 'system.packing_fraction' = " + format_real(eta) +
                      " does not pack " + std::to_string(n) +
                      " disks in this box (the lattice start holds " + std::to_string(cap) +
                      "): allowed (0, " + format_real(std::floor(lo * 1e4) / 1e4) +
                      "] at this N and aspect ratio");
  }
  if (g.lx < 2.5 * g.diameter || g.ly < 2.5 * g.diameter)
    throw ConfigError(
        "config key 'system.aspect_ratio' = " + format_real(real("system.aspect_ratio")) +
        " makes a box side shorter than 2.5 disk diameters");
  const std::string& sc = string("scenario");
  // A run that could never finish is bad input too: about one collision per disk per tau1 at
  // the start, more in a hot shocked gas (its collision rate grows like u_rms ~ u_p).
  {
    const double up = sc == "shock" ? real("piston.speed") : 0.0;
    const double disp = real("run.piston_displacement");
    const double span = real("run.thermalize") +
                        (sc == "shock" && disp > 0 && up > 0 ? disp / up : real("run.duration"));
    const double estimate = 0.5 * static_cast<double>(n) * span * std::max(1.0, 4.0 * up) *
                            static_cast<double>(integer("run.realizations"));
    constexpr double kMaxCollisions = 1e13;  // ~4 months at 1e6 collisions/s
    if (estimate > kMaxCollisions)
      throw ConfigError("config key 'run.duration' = " + format_real(real("run.duration")) +
                        " asks for about " + format_real(std::round(estimate / 1e9)) +
                        "e9 collisions: allowed up to 1e13 in one run (split it, or shorten it)");
  }
  if (sc == "cooling" &&
      (string("boundary.x") != "periodic" || string("boundary.y") != "periodic")) {
    const std::string key = string("boundary.x") != "periodic" ? "boundary.x" : "boundary.y";
    throw ConfigError("config key '" + key +
                      "' = \"wall\" is not allowed with scenario \"cooling\": allowed periodic");
  }
  if (sc == "shock") {
    if (string("boundary.x") != "wall")
      throw ConfigError(
          "config key 'boundary.x' = \"periodic\" is not allowed with scenario \"shock\": allowed "
          "wall");
    const double up = real("piston.speed");
    const double disp = real("run.piston_displacement");
    const double travel = disp > 0 ? disp : up * real("run.duration");
    if (travel >= g.lx - g.diameter)
      throw ConfigError(
          "config key '" + std::string(disp > 0 ? "run.piston_displacement" : "run.duration") +
          "' drives the piston " + format_real(travel) + " lambda1 into a box of length " +
          format_real(g.lx) + ": allowed below " + format_real(g.lx - g.diameter));
    if (up <= 0)
      throw ConfigError(
          "config key 'piston.speed' = 0.0 is out of range for scenario \"shock\": allowed (0, "
          "1e+06]");
  }
}

std::string Config::to_toml(bool with_comments) const {
  std::ostringstream o;
  std::string table;
  for (const auto& k : config_schema()) {
    const auto dot = k.name.find('.');
    const std::string t = dot == std::string::npos ? "" : k.name.substr(0, dot);
    const std::string leaf = dot == std::string::npos ? k.name : k.name.substr(dot + 1);
    if (t != table) {
      o << "\n[" << t << "]\n";
      table = t;
    }
    if (with_comments)
      o << "# " << k.help << ". Unit: " << k.unit << ". Allowed: " << allowed_range(k) << ".\n";
    o << leaf << " = " << show(values_.at(k.name)) << "\n";
  }
  return o.str();
}

std::map<std::string, std::string> Config::flat() const {
  std::map<std::string, std::string> m;
  std::istringstream in(to_toml(false));
  std::string line, table;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line.front() == '[') {
      table = line.substr(1, line.size() - 2);
      continue;
    }
    const auto eq = line.find(" = ");
    m[(table.empty() ? "" : table + ".") + line.substr(0, eq)] = line.substr(eq + 3);
  }
  return m;
}

}  // namespace hardshock
