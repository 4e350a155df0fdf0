#include "cli/theory_command.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "cli/usage.hpp"
#include "theory/activation.hpp"
#include "theory/eos.hpp"
#include "theory/haff.hpp"
#include "theory/shock.hpp"
#include "theory/stability.hpp"
#include "theory/units.hpp"

namespace hardshock {
namespace {

namespace th = theory;
using json = nlohmann::ordered_json;  // keys in the order written: inputs, then results

constexpr const char* kHelp =
    R"(usage: hardshock theory <topic> [options]    (prints one JSON object)
Units: lengths lambda1, speeds u_rms1, times tau1, temperature u_rms1^2 (T1 = 1/2).

topics:
  units       --n N (30000) --eta E (0.012) --aspect Lx/Ly (172.9/17.2)
              -> diameter, radius, lambda1, tau1, n1, lx, ly
  eos         --eta E (0.012) --temperature T (0.5)
              -> helfand_z, henderson_z, dense_z (Kolafa-Rottner, eta <= 0.70), b2, helfand_s0,
                 sound_speed
  shock       --up U (required) --model elastic|isothermal (elastic) --ustar U* (10)
              --eta1 E (0.012)
              -> shock_speed, density_ratio, temperature_ratio, pressure_ratio
  activation  --up-over-ustar R (required) [--exact --ustar U* (10) --eta1 E (0.012)]
              -> energy_fraction, collision_fraction (paper: u_rms = u_p; --exact: elastic T2)
  haff        --eps E (required) --t T (required, tau1)
              -> a2, temperature_ratio, local_time
  stability   --model elastic|isothermal (elastic) --up-min U (1) --up-max U (30)
              --points K (30, linear in u_p) --ustar U* (10, isothermal) --eta1 E (0.012)
              | --from-sweep FILE.csv [--eta1 E (0.012)]  (columns piston_speed, shock_speed
              [, shock_speed_stderr, threshold, restitution, registration]: measured Hugoniot)
              -> per u_p: h = j^2 (dV/dp)_H, upper = 1 + 2 M2, emission_lower = h_c, mach1,
              mach2, verdict (D'yakov-Kontorovich; docs/STABILITY.md); with --from-sweep
              also the standard errors propagated from shock_speed_stderr
ranges: eta, eta1 in (0, 0.9); eps in (0, 1]; up, ustar in (0, 1e6]; N >= 1;
        aspect, temperature, R > 0; t >= 0; K in [1, 10000], up-max >= up-min.
)";

// Bad input is a UsageError (cli/usage.hpp): its message becomes the single error line.

struct Range {
  double lo, hi;
  bool lo_open, hi_open;
  bool contains(double x) const {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  std::string text() const {
    std::ostringstream s;
    s << (lo_open ? '(' : '[') << lo << ", ";
    if (std::isinf(hi)) {
      s << "inf)";
    } else {
      s << hi << (hi_open ? ')' : ']');
    }
    return s.str();
  }
};

constexpr double kInf = HUGE_VAL;
constexpr Range kPositive{0.0, kInf, true, true};
constexpr Range kEta{0.0, 0.9, true, true};
constexpr Range kSpeed{0.0, 1e6, true, false};  // u_rms1; far beyond any run, keeps u_p^2 finite

/// Options of one topic: "--name" -> raw value ("" for flags). Unknown names are rejected.
class Options {
 public:
  Options(const std::vector<std::string>& args, const std::set<std::string>& valued,
          const std::set<std::string>& flags) {
    for (std::size_t i = 1; i < args.size(); ++i) {
      std::string name = args[i];
      std::optional<std::string> value;
      if (const auto eq = name.find('='); name.rfind("--", 0) == 0 && eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      if (valued.count(name) == 0 && flags.count(name) == 0) {
        throw UsageError("unknown option " + name + " for topic " + args[0]);
      }
      if (values_.count(name) != 0) throw UsageError(name + " given twice");
      if (flags.count(name) != 0) {
        if (value) throw UsageError(name + " takes no value");
        values_[name] = "";
        continue;
      }
      if (!value) {
        if (i + 1 >= args.size()) throw UsageError(name + " needs a value");
        value = args[++i];
      }
      values_[name] = *value;
    }
  }

  bool has(const std::string& name) const { return values_.count(name) != 0; }

  std::string text(const std::string& name, const std::string& fallback) const {
    return has(name) ? values_.at(name) : fallback;
  }

  /// Parsed number in range; `fallback` empty means the option is required.
  double number(const std::string& name, std::optional<double> fallback, Range range) const {
    if (!has(name)) {
      if (!fallback) throw UsageError(name + " is required");
      return *fallback;
    }
    const std::string& raw = values_.at(name);
    double x = 0.0;
    const auto [end, ec] = std::from_chars(raw.data(), raw.data() + raw.size(), x);
    if (raw.empty() || ec != std::errc() || end != raw.data() + raw.size() || !std::isfinite(x)) {
      throw UsageError(name + " = " + raw + " is not a number");
    }
    if (!range.contains(x)) {
      throw UsageError(name + " = " + raw + " is out of range " + range.text());
    }
    return x;
  }

 private:
  std::map<std::string, std::string> values_;
};

json state_json(const th::ShockState& s) {
  return {{"piston_speed", s.piston_speed},
          {"shock_speed", s.shock_speed},
          {"volume_ratio", s.volume_ratio},
          {"density_ratio", s.density_ratio},
          {"temperature_ratio", s.temperature_ratio},
          {"pressure_ratio", s.pressure_ratio},
          {"eta2", s.eta2}};
}

json units_topic(const std::vector<std::string>& args) {
  const Options o(args, {"--n", "--eta", "--aspect"}, {});
  const double n = o.number("--n", 30000.0, {1.0, 1e12, false, false});
  if (n != std::floor(n)) throw UsageError("--n = " + o.text("--n", "") + " is not an integer");
  const double eta = o.number("--eta", 0.012, kEta);
  const double aspect = o.number("--aspect", 172.9 / 17.2, kPositive);
  const th::ReducedUnits u = th::units_from_aspect(static_cast<std::int64_t>(n), eta, aspect);
  return {{"n", u.n_disks},
          {"eta1", u.eta1},
          {"aspect", aspect},
          {"diameter", u.diameter},
          {"radius", u.radius},
          {"lambda1", u.lambda1},
          {"tau1", u.tau1},
          {"n1", u.n1},
          {"lx", u.lx},
          {"ly", u.ly},
          {"temperature1", th::kT1}};
}

json eos_topic(const std::vector<std::string>& args) {
  const Options o(args, {"--eta", "--temperature"}, {});
  const double eta = o.number("--eta", 0.012, kEta);
  const double t = o.number("--temperature", th::kT1, kPositive);
  // dense_z / dense_contact_value are null above the fluid branch (eta > 0.70).
  return {{"eta", eta},
          {"temperature", t},
          {"helfand_z", th::helfand_z(eta)},
          {"henderson_z", th::henderson_z(eta)},
          {"dense_z", th::kolafa_rottner_z(eta)},
          {"dense_contact_value", th::dense_contact_value(eta)},
          {"b2", th::enskog_b2(eta)},
          {"helfand_s0", th::helfand_s0(eta)},
          {"sound_speed", th::sound_speed(eta, t)}};
}

json shock_topic(const std::vector<std::string>& args) {
  const Options o(args, {"--model", "--up", "--ustar", "--eta1"}, {});
  const std::string model = o.text("--model", "elastic");
  if (model != "elastic" && model != "isothermal") {
    throw UsageError("--model = " + model + " is not one of elastic, isothermal");
  }
  const double up = o.number("--up", std::nullopt, kSpeed);
  const double eta1 = o.number("--eta1", 0.012, kEta);
  if (model == "elastic") {
    if (o.has("--ustar")) throw UsageError("--ustar applies only to --model isothermal");
    json j = {{"model", model}, {"eta1", eta1}};
    j.update(state_json(th::elastic_shock(up, eta1)));
    return j;
  }
  const double ustar = o.number("--ustar", 10.0, kSpeed);
  json j = {{"model", model},
            {"eta1", eta1},
            {"ustar", ustar},
            {"relaxed_energy_fraction", th::kRelaxedEnergyFraction}};
  j.update(state_json(th::isothermal_shock(up, ustar, eta1)));
  return j;
}

json activation_topic(const std::vector<std::string>& args) {
  const Options o(args, {"--up-over-ustar", "--ustar", "--eta1"}, {"--exact"});
  const double r = o.number("--up-over-ustar", std::nullopt, kPositive);
  const bool exact = o.has("--exact");
  if (!exact && (o.has("--ustar") || o.has("--eta1"))) {
    throw UsageError(std::string(o.has("--ustar") ? "--ustar" : "--eta1") + " needs --exact");
  }
  json j = {{"up_over_ustar", r}};
  th::ActivatedFractions f{};
  if (exact) {
    const double ustar = o.number("--ustar", 10.0, kSpeed);
    const double eta1 = o.number("--eta1", 0.012, kEta);
    f = th::activation_exact(r, ustar, eta1);
    j.update({{"assumption", "elastic post-shock temperature"}, {"ustar", ustar}, {"eta1", eta1}});
  } else {
    f = th::activation_paper(r);
    j["assumption"] = "u_rms = u_p";
  }
  j.update({{"urms_over_ustar", f.urms_over_ustar},
            {"y", f.y},
            {"collision_fraction", f.collision_fraction},
            {"energy_fraction", f.energy_fraction}});
  return j;
}

json haff_topic(const std::vector<std::string>& args) {
  const Options o(args, {"--eps", "--t"}, {});
  const double eps = o.number("--eps", std::nullopt, {0.0, 1.0, true, false});
  const double t = o.number("--t", std::nullopt, {0.0, kInf, false, true});
  return {{"eps", eps},
          {"t", t},
          {"a2", th::haff_a2(eps)},
          {"temperature_ratio", th::haff_temperature_ratio(eps, t)},
          {"local_time", th::haff_local_time(eps, t)}};
}

json dk_json(const th::DkStability& dk) {
  return {{"h", dk.h},         {"upper", dk.upper}, {"emission_lower", dk.emission_lower},
          {"mach1", dk.mach1}, {"mach2", dk.mach2}, {"verdict", th::verdict_name(dk.verdict)}};
}

/// The rows of a sweep.csv-like file: header line first ('#' lines are comments).
struct CsvRows {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  for (const char c : line) {
    if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

CsvRows read_csv_rows(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("--from-sweep = " + path + " cannot be read");
  CsvRows csv;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    if (csv.header.empty()) {
      csv.header = csv_fields(line);
    } else {
      csv.rows.push_back(csv_fields(line));
    }
  }
  return csv;
}

json measured_stability_json(const std::string& path, double eta1) {
  const CsvRows csv = read_csv_rows(path);
  const auto column = [&](const std::string& name) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < csv.header.size(); ++i)
      if (csv.header[i] == name) return i;
    return std::nullopt;
  };
  const auto c_up = column("piston_speed"), c_d = column("shock_speed");
  if (!c_up || !c_d) {
    throw UsageError("--from-sweep = " + path +
                     " has no piston_speed and shock_speed columns (needs both)");
  }
  const auto c_se = column("shock_speed_stderr"), c_ustar = column("threshold");
  const auto c_eps = column("restitution"), c_reg = column("registration");
  const auto cell = [&](const std::vector<std::string>& row, std::optional<std::size_t> c,
                        std::size_t line) -> double {
    if (!c) return NAN;
    const std::string raw = *c < row.size() ? row[*c] : "";
    if (raw == "nan" || raw == "NaN" || raw == "-nan") return NAN;
    double x = 0.0;
    const auto [end, ec] = std::from_chars(raw.data(), raw.data() + raw.size(), x);
    if (raw.empty() || ec != std::errc() || end != raw.data() + raw.size()) {
      throw UsageError("--from-sweep = " + path + ": row " + std::to_string(line) + " column " +
                       csv.header[*c] + " = '" + raw + "' is not a number");
    }
    return x;
  };
  struct Extra {
    double ustar, eps;
    std::string registration;
  };
  std::vector<th::MeasuredShock> points;
  std::map<double, Extra> extra;  // by piston speed, for the output in u_p order
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const auto& row = csv.rows[i];
    const double up = cell(row, c_up, i + 1), d = cell(row, c_d, i + 1);
    if (!(up > 0.0) || !(d > up) || !std::isfinite(d)) {
      throw UsageError("--from-sweep = " + path + ": row " + std::to_string(i + 1) +
                       " needs shock_speed > piston_speed > 0 (got " + row[*c_up] + ", " +
                       row[*c_d] + ")");
    }
    if (extra.count(up) != 0) {
      throw UsageError("--from-sweep = " + path + ": piston_speed " + row[*c_up] + " twice");
    }
    points.push_back({up, d, cell(row, c_se, i + 1)});
    extra[up] = {cell(row, c_ustar, i + 1), cell(row, c_eps, i + 1),
                 c_reg && *c_reg < row.size() ? row[*c_reg] : ""};
  }
  if (points.size() < 2) {
    throw UsageError("--from-sweep = " + path + " has " + std::to_string(points.size()) +
                     " points (needs >= 2)");
  }
  json rows = json::array();
  for (const th::MeasuredStability& m : th::measured_stability(points, eta1)) {
    const Extra& e = extra.at(m.piston_speed);
    json r = {{"piston_speed", m.piston_speed}};
    if (std::isfinite(e.ustar)) r["up_over_ustar"] = m.piston_speed / e.ustar;
    if (std::isfinite(e.eps)) r["restitution"] = e.eps;
    if (!e.registration.empty()) r["registration"] = e.registration;
    r.update({{"shock_speed", m.shock_speed},
              {"density_ratio", m.density_ratio},
              {"pressure_ratio", m.pressure_ratio},
              {"temperature_ratio", m.temperature_ratio},
              {"dv_dp", m.dv_dp},
              {"dv_dp_stderr", m.dv_dp_stderr},
              {"h", m.h},
              {"h_stderr", m.h_stderr},
              {"upper", m.upper},
              {"upper_stderr", 2.0 * m.mach2_stderr},
              {"emission_lower", m.emission_lower},
              {"emission_lower_stderr", m.emission_lower_stderr},
              {"mach1", m.mach1},
              {"mach2", m.mach2},
              {"mach2_stderr", m.mach2_stderr},
              {"log_slope", m.log_slope},
              {"derivative", m.one_sided ? "two-point (end)" : "three-point"},
              {"verdict", th::verdict_name(m.verdict)}});
    rows.push_back(r);
  }
  return {{"source", path},
          {"hugoniot", "measured: V = 1 - u_p/D, p2 = p1 + D u_p, T2 and c2 from the Helfand EOS"},
          {"eta1", eta1},
          {"units", "speeds u_rms1, dv_dp in (1/rho1)/(rho1 u_rms1^2), ratios over state 1"},
          {"points", rows}};
}

json stability_topic(const std::vector<std::string>& args) {
  const Options o(
      args, {"--model", "--up-min", "--up-max", "--points", "--ustar", "--eta1", "--from-sweep"},
      {});
  const double eta1 = o.number("--eta1", 0.012, kEta);
  if (o.has("--from-sweep")) {
    for (const char* k : {"--model", "--up-min", "--up-max", "--points", "--ustar"})
      if (o.has(k)) throw UsageError(std::string(k) + " does not apply with --from-sweep");
    return measured_stability_json(o.text("--from-sweep", ""), eta1);
  }
  const std::string model = o.text("--model", "elastic");
  if (model != "elastic" && model != "isothermal") {
    throw UsageError("--model = " + model + " is not one of elastic, isothermal");
  }
  if (model == "elastic" && o.has("--ustar")) {
    throw UsageError("--ustar applies only to --model isothermal");
  }
  const double up_min = o.number("--up-min", 1.0, kSpeed);
  const double up_max = o.number("--up-max", 30.0, {up_min, 1e6, false, false});
  const double k = o.number("--points", 30.0, {1.0, 10000.0, false, false});
  if (k != std::floor(k)) {
    throw UsageError("--points = " + o.text("--points", "") + " is not an integer");
  }
  const auto points = static_cast<int>(k);
  const double ustar = o.number("--ustar", 10.0, kSpeed);
  json j = {{"model", model}, {"eta1", eta1}};
  if (model == "isothermal") {
    j.update({{"ustar", ustar}, {"relaxed_energy_fraction", th::kRelaxedEnergyFraction}});
  }
  j["units"] = "speeds u_rms1, dv_dp in (1/rho1)/(rho1 u_rms1^2), ratios over state 1";
  json rows = json::array();
  for (int i = 0; i < points; ++i) {
    const double up = points == 1 ? up_min : up_min + (up_max - up_min) * i / (points - 1);
    const th::HugoniotStability s = model == "elastic" ? th::elastic_stability(up, eta1)
                                                       : th::isothermal_stability(up, ustar, eta1);
    json r = {{"piston_speed", up}};
    if (model == "isothermal") r["up_over_ustar"] = up / ustar;
    r.update({{"shock_speed", s.state.shock_speed},
              {"density_ratio", s.state.density_ratio},
              {"temperature_ratio", s.state.temperature_ratio},
              {"dv_dp", s.dv_dp}});
    r.update(dk_json(s.dk));
    rows.push_back(r);
  }
  j["points"] = rows;
  return j;
}

}  // namespace

int theory_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  for (const std::string& a : args) {
    if (a == "--help" || a == "-h") {
      out << kHelp;
      return 0;
    }
  }
  try {
    if (args.empty())
      throw UsageError("missing topic (units, eos, shock, activation, haff, stability)");
    const std::string& topic = args[0];
    json j;
    if (topic == "units") {
      j = units_topic(args);
    } else if (topic == "eos") {
      j = eos_topic(args);
    } else if (topic == "shock") {
      j = shock_topic(args);
    } else if (topic == "activation") {
      j = activation_topic(args);
    } else if (topic == "haff") {
      j = haff_topic(args);
    } else if (topic == "stability") {
      j = stability_topic(args);
    } else {
      throw UsageError("unknown topic '" + topic + "' (try --help)");
    }
    out << j.dump(2) << '\n';
    return 0;
  } catch (const UsageError& e) {
    err << "hardshock theory: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {  // library domain errors that slipped past the ranges
    err << "hardshock theory: " << e.what() << '\n';
    return 2;
  }
}

}  // namespace hardshock
