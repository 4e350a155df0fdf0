#include "analysis/report.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "analysis/events.hpp"
#include "analysis/hydro_section.hpp"
#include "analysis/reduce.hpp"
#include "analysis/statistics.hpp"
#include "io/hdf5.hpp"
#include "io/text_file.hpp"
#include "theory/activation.hpp"
#include "theory/shock.hpp"

namespace hardshock::analysis {
namespace fs = std::filesystem;
namespace h5 = io::h5;
using json = nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEta1Paper = 0.012;
constexpr double kRelTol = 0.10;      // band of an "approximately X" value: X (1 +- 10%)
constexpr double kTimeTol = 0.5;      // band of a time read off a figure: t +- 0.5 tau1
constexpr double kEarlyWindow = 0.5;  // "initially": the first 0.5 tau1 after the piston starts
constexpr double kOrderFactor = 3.0;  // "comparable", "same order": ratio within [1/3, 3]
constexpr double kLateFraction = 2.0 / 3.0;  // late window: t >= t0 + 2/3 (t_end - t0)
constexpr double kEndWindow = 1.0;  // "the quasi-equilibrium state": the last tau1 of the run
constexpr std::size_t kMinSpread = kMinRealizationsForSpread;  // statistics.hpp
const char* const kGridR[] = {"1.0", "1.5", "2.0", "2.5", "3.0"};
const char* const kGridEps[] = {"0.80", "0.90", "0.95"};
const char* const kCoolEta[] = {"0.05", "0.10", "0.15", "0.20", "0.25"};
struct EqRatio {
  const char* up;
  const char* us;
};
const EqRatio kEqRatio[] = {{"10", "5"}, {"20", "10"}, {"40", "20"}};

std::string grid_name(const std::string& r, const std::string& e) {
  return "grid_r" + r + "_eps" + e;
}

bool finite(double v) {
  return std::isfinite(v);
}

// ---------------------------------------------------------------- formatting

std::string fnum(double v, int sig = 3) {
  return format_number(v, sig);
}

/// Parameters (u_p, eps, ...): the shortest exact-looking form, "20", "0.95", "0.012".
std::string fpar(double v) {
  if (!finite(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string pct(double fraction, int sig = 3) {
  return finite(fraction) ? fnum(100.0 * fraction, sig) + "%" : "nan";
}

/// Markdown table cell: no pipes, no newlines.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

// ---------------------------------------------------------------- values with errors

/// A measured value with its standard error over n samples (realizations, paths, ...).
struct Num {
  double v = kNaN;
  double se = kNaN;  ///< NaN: no error estimate (e.g. one realization)
  std::size_t n = 0;
  std::string over = "realizations";  ///< what n counts
  std::string how{};                  ///< how the SE was made, if not from the n themselves
  bool ok() const { return finite(v); }
  double se0() const { return finite(se) ? se : 0.0; }
};

/// "385 ± 4.1 (n = 2)"; scale multiplies value and error (e.g. 100 for percent).
std::string show(const Num& x, double scale = 1.0, const std::string& unit = "") {
  if (!x.ok()) return "nan";
  std::string s = fnum(x.v * scale) + unit;
  if (finite(x.se)) s += " ± " + fnum(x.se * scale, 2) + unit;
  if (x.n > 0) {
    s += " (n = " + std::to_string(x.n) + (x.over == "realizations" ? "" : " " + x.over);
    if (!finite(x.se)) s += ", no SE";
    if (finite(x.se) && !x.how.empty()) s += "; SE: " + x.how;
    s += ")";
  } else if (!finite(x.se)) {
    s += " (no SE)";
  }
  return s;
}

std::string show_band(double lo, double hi, double scale = 1.0, const std::string& unit = "") {
  return "[" + fnum(lo * scale) + unit + ", " + fnum(hi * scale) + unit + "]";
}

/// Accumulates what was missing, in the order found, without duplicates.
struct Missing {
  std::vector<std::string> items;
  void add(const std::string& s) {
    if (std::find(items.begin(), items.end(), s) == items.end()) items.push_back(s);
  }
  void merge(const Missing& o) {
    for (const auto& s : o.items) add(s);
  }
  bool empty() const { return items.empty(); }
  /// Items of a run family (grid_r*, eq_ratio_*, cooling/*) with the same file part are
  /// grouped when there are three or more: "grid_r*_eps*/analysis.json (12 runs)".
  std::string str() const {
    struct Family {
      const char* prefix;
      const char* pattern;
      int slashes;  ///< slashes in the run part
    };
    static const Family fams[] = {{"grid_r", "grid_r*_eps*", 0},
                                  {"eq_ratio_up", "eq_ratio_up*_us*", 0},
                                  {"cooling/eta", "cooling/eta*_eps*", 1}};
    auto split = [&](const std::string& it, std::string& fam, std::string& rest) {
      for (const auto& f : fams) {
        if (it.rfind(f.prefix, 0) != 0) continue;
        std::size_t pos = 0;
        for (int k = 0; k <= f.slashes && pos != std::string::npos; ++k)
          pos = it.find('/', pos == 0 ? 0 : pos + 1);
        fam = f.pattern;
        rest = pos == std::string::npos ? "" : it.substr(pos);
        return true;
      }
      return false;
    };
    std::map<std::pair<std::string, std::string>, std::size_t> count;
    for (const auto& it : items) {
      std::string fam, rest;
      if (split(it, fam, rest)) ++count[{fam, rest}];
    }
    std::vector<std::string> out;
    std::map<std::pair<std::string, std::string>, bool> done;
    for (const auto& it : items) {
      std::string fam, rest;
      if (split(it, fam, rest) && count[{fam, rest}] >= 3) {
        if (done[{fam, rest}]) continue;
        done[{fam, rest}] = true;
        out.push_back(fam + rest + " (" + std::to_string(count[{fam, rest}]) + " runs)");
      } else {
        out.push_back(it);
      }
    }
    return join(out, "; ");
  }
};

// ---------------------------------------------------------------- inputs

struct RunParams {
  double up = kNaN, ustar = kNaN, eps = kNaN, eta1 = kEta1Paper;
  bool from_config = false;
  double ratio() const { return up / ustar; }
};

struct H5Array {
  std::vector<std::size_t> shape;
  std::vector<double> data;
};

/// Reads the files under the root, caching them, and records what is missing. A run directory
/// of a reduced set (`hardshock reduce`) holds reduced.h5 in place of fields.h5, with the same
/// dataset paths (strip arrays cut to the first kReducedStrips strips): h5() reads either.
class Source {
 public:
  explicit Source(fs::path root) : root_(std::move(root)) {}

  bool exists(const std::string& rel) const {
    std::error_code ec;
    return fs::exists(root_ / rel, ec);
  }

  /// A JSON file; nullptr (and an entry in m) if it is absent or malformed.
  const json* json_file(const std::string& rel, Missing& m) {
    auto it = json_.find(rel);
    if (it == json_.end()) {
      std::optional<json> j;
      std::string why;
      std::ifstream in(root_ / rel);
      if (!in) {
        why = rel;
      } else {
        try {
          j = json::parse(in);
          if (!j->is_object()) {
            j.reset();
            why = rel + " (not a JSON object)";
          }
        } catch (const std::exception&) {
          why = rel + " (malformed)";
        }
      }
      it = json_.emplace(rel, std::make_pair(std::move(j), why)).first;
    }
    if (!it->second.first) {
      m.add(it->second.second);
      return nullptr;
    }
    return &*it->second.first;
  }

  /// rel as given, or for RUN/fields.h5 its reduced stand-in RUN/reduced.h5 if only that exists.
  std::string h5_file(const std::string& rel) const {
    const std::string full = "fields.h5";
    if (!exists(rel) && rel.size() >= full.size() &&
        rel.compare(rel.size() - full.size(), full.size(), full) == 0) {
      const std::string reduced = rel.substr(0, rel.size() - full.size()) + "reduced.h5";
      if (exists(reduced)) return reduced;
    }
    return rel;
  }

  /// A dataset of an HDF5 file; nullopt (and an entry in m) if the file or dataset is absent.
  std::optional<H5Array> h5(const std::string& rel_in, const std::string& dataset, Missing& m) {
    const std::string rel = h5_file(rel_in);
    if (!exists(rel)) {
      m.add(rel_in);
      return std::nullopt;
    }
    try {
      auto f = h5::File::open_read(root_ / rel);
      if (!f.exists(dataset)) {
        m.add(rel_in + ":" + dataset);
        return std::nullopt;
      }
      auto a = f.open_dataset(dataset).read<double>();
      return H5Array{a.shape, std::move(a.data)};
    } catch (const std::exception&) {
      m.add(rel_in + ":" + dataset + " (unreadable)");
      return std::nullopt;
    }
  }

  /// Parameters of a run: its config.toml where readable, else the nominal values of the layout.
  RunParams params(const std::string& run, RunParams nominal) {
    const fs::path p = root_ / run / "config.toml";
    if (!exists(run + "/config.toml")) return nominal;
    try {
      const toml::table t = toml::parse_file(p.string());
      RunParams r = nominal;
      r.up = t["piston"]["speed"].value<double>().value_or(nominal.up);
      r.ustar = t["collision"]["threshold"].value<double>().value_or(nominal.ustar);
      r.eps = t["collision"]["restitution"].value<double>().value_or(nominal.eps);
      r.eta1 = t["system"]["packing_fraction"].value<double>().value_or(nominal.eta1);
      r.from_config = true;
      return r;
    } catch (const std::exception&) {
      return nominal;
    }
  }

  /// Realizations of a run from its summary.json (0 if unknown). Does not record missing.
  std::size_t realizations(const std::string& run) {
    Missing ignore;
    const json* j = json_file(run + "/summary.json", ignore);
    if (!j) return 0;
    const auto it = j->find("realizations");
    return it != j->end() && it->is_number() ? static_cast<std::size_t>(it->get<double>()) : 0;
  }

  /// A string of the run's provenance object in summary.json ("unknown" if absent); booleans
  /// as "yes"/"no".
  std::string provenance(const std::string& run, const std::string& key) {
    Missing ignore;
    const json* j = json_file(run + "/summary.json", ignore);
    if (!j || !j->contains("provenance") || !(*j)["provenance"].is_object()) return "unknown";
    const json& p = (*j)["provenance"];
    if (!p.contains(key)) return "unknown";
    const json& v = p[key];
    if (v.is_string()) return v.get<std::string>().empty() ? "unknown" : v.get<std::string>();
    if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
    return v.dump();
  }

  std::string text(const std::string& rel) const {
    return io::try_read_text(root_ / rel).value_or(std::string());
  }

 private:
  fs::path root_;
  std::map<std::string, std::pair<std::optional<json>, std::string>> json_;
};

/// A number under key in a JSON object (file rel, for the missing list); NaN if absent or null.
double jnum(const json* j, const std::string& rel, const std::string& key, Missing& m) {
  if (!j) return kNaN;
  const auto it = j->find(key);
  if (it == j->end() || !it->is_number()) {
    m.add(rel + ":" + key);
    return kNaN;
  }
  const double v = it->get<double>();
  if (!finite(v)) m.add(rel + ":" + key);
  return v;
}

/// An optional number (no missing entry): NaN if absent or null.
double jopt(const json* j, const std::string& key) {
  if (!j) return kNaN;
  const auto it = j->find(key);
  return it != j->end() && it->is_number() ? it->get<double>() : kNaN;
}

/// A boolean; nullopt (and a missing entry) if absent.
std::optional<bool> jbool(const json* j, const std::string& rel, const std::string& key,
                          Missing& m) {
  if (!j) return std::nullopt;
  const auto it = j->find(key);
  if (it == j->end() || !(it->is_boolean() || it->is_number())) {
    m.add(rel + ":" + key);
    return std::nullopt;
  }
  return it->is_boolean() ? it->get<bool>() : it->get<double>() != 0.0;
}

/// key with key_stderr, n = the run's realizations.
Num summary_num(Source& s, const std::string& run, const std::string& file, const std::string& key,
                Missing& m) {
  const std::string rel = run + "/" + file;
  const json* j = s.json_file(rel, m);
  Num x;
  x.v = jnum(j, rel, key, m);
  x.se = jopt(j, key + "_stderr");
  x.n = s.realizations(run);
  if (file == "analysis.json" && x.n == 0)
    x.n = static_cast<std::size_t>(std::max(0.0, jopt(j, "realizations")));
  return x;
}

// ---------------------------------------------------------------- sweep.csv

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

double parse_double(const std::string& s) {
  if (s.empty() || s == "nan" || s == "NaN" || s == "-nan") return kNaN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' ? v : kNaN;
}

struct SweepPoint {
  std::string dir;  ///< relative to the root
  double up = kNaN, ustar = kNaN, eps = kNaN, ratio = kNaN, eta1 = kEta1Paper;
  std::string registration;
  double reg_time = kNaN;  ///< registration_time (tau1)
  double D = kNaN, D_se = kNaN;
  double rho = kNaN, rho_se = kNaN, p = kNaN, p_se = kNaN, V = kNaN;
  double el_D = kNaN, el_rho = kNaN, el_p = kNaN, iso_D = kNaN, iso_rho = kNaN, iso_p = kNaN;
  std::size_t n = 0;
};

/// The rows of ROOT/<name>/sweep.csv (empty and a missing entry if absent or unusable).
std::vector<SweepPoint> read_sweep(Source& s, const std::string& name, Missing& m) {
  const std::string rel = name + "/sweep.csv";
  if (!s.exists(rel)) {
    m.add(rel);
    return {};
  }
  std::istringstream in(s.text(rel));
  std::string line;
  Csv csv;
  while (std::getline(in, line)) {
    if (line.empty() || line == "\r" || line[0] == '#') continue;  // '#': provenance comment
    if (csv.header.empty())
      csv.header = split_csv_line(line);
    else
      csv.rows.push_back(split_csv_line(line));
  }
  for (const char* k : {"piston_speed", "threshold", "up_over_ustar", "shock_speed"})
    if (csv.col(k) < 0) {
      m.add(rel + ":" + k + " (column)");
      return {};
    }
  auto get = [&](const std::vector<std::string>& row, const char* key) {
    const int c = csv.col(key);
    return c >= 0 && static_cast<std::size_t>(c) < row.size()
               ? parse_double(row[static_cast<std::size_t>(c)])
               : kNaN;
  };
  std::vector<SweepPoint> out;
  for (const auto& row : csv.rows) {
    if (row.empty()) continue;
    SweepPoint q;
    q.dir = name + "/" + csv.header[0] + "=" + row[0];
    q.up = get(row, "piston_speed");
    q.ustar = get(row, "threshold");
    q.eps = get(row, "restitution");
    q.ratio = get(row, "up_over_ustar");
    if (const int c = csv.col("registration"); c >= 0 && static_cast<std::size_t>(c) < row.size())
      q.registration = row[static_cast<std::size_t>(c)];
    q.reg_time = get(row, "registration_time");
    q.D = get(row, "shock_speed");
    q.D_se = get(row, "shock_speed_stderr");
    q.rho = get(row, "density_ratio");
    q.rho_se = get(row, "density_ratio_stderr");
    q.p = get(row, "pressure_ratio");
    q.p_se = get(row, "pressure_ratio_stderr");
    q.V = get(row, "volume_ratio");
    if (!finite(q.V) && finite(q.rho) && q.rho > 0) q.V = 1.0 / q.rho;
    q.el_D = get(row, "elastic_shock_speed");
    q.el_rho = get(row, "elastic_density_ratio");
    q.el_p = get(row, "elastic_pressure_ratio");
    q.iso_D = get(row, "isothermal_shock_speed");
    q.iso_rho = get(row, "isothermal_density_ratio");
    q.iso_p = get(row, "isothermal_pressure_ratio");
    q.eta1 = s.params(q.dir, RunParams{q.up, q.ustar, q.eps, kEta1Paper}).eta1;
    q.n = s.realizations(q.dir);
    if (!finite(q.ratio) && q.ustar > 0) q.ratio = q.up / q.ustar;
    out.push_back(q);
  }
  std::sort(out.begin(), out.end(),
            [](const SweepPoint& a, const SweepPoint& b) { return a.ratio < b.ratio; });
  if (out.empty()) m.add(rel + " (no rows)");
  return out;
}

// ---------------------------------------------------------------- fields.h5 measures

/// First index of the late window t >= t0 + fraction (t_end - t0) (as `hardshock analyze`).
std::size_t late_window_first(const std::vector<double>& t, double fraction) {
  if (t.empty()) return 0;
  const double w = t.front() + fraction * (t.back() - t.front());
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= w - 1e-12 * std::max(1.0, std::abs(t.back()))) return k;
  return t.size();
}

/// Mean of transverse/<name> over the late window (the last third of the run, as `analyze`):
/// with >= kMinSpread realizations the mean and standard error of the per-realization late
/// means; else the ensemble-mean series with its batch-means standard error (its samples are
/// serially correlated).
Num late_transverse(Source& s, const std::string& run, const std::string& name, Missing& m) {
  const std::string rel = run + "/fields.h5";
  Num x;
  const auto t = s.h5(rel, "piston_frame/time", m);
  if (!t) return x;
  const auto mean = s.h5(rel, "transverse/" + name, m);
  if (!mean) return x;
  Missing ignore;
  const auto per = s.h5(rel, "transverse/" + name + "_per_realization", ignore);
  const std::size_t first = late_window_first(t->data, kLateFraction);
  const std::size_t nt = t->data.size();
  if (per && per->shape.size() == 2 && per->shape[1] == nt && per->shape[0] >= kMinSpread) {
    std::vector<double> means;
    for (std::size_t r = 0; r < per->shape[0]; ++r) {
      const double v =
          mean_of(std::span<const double>(per->data).subspan(r * nt + first, nt - first));
      if (finite(v)) means.push_back(v);
    }
    x.v = mean_of(means);
    x.se = stderr_of(means);
    x.n = means.size();
    return x;
  }
  if (mean->data.size() < nt) return x;
  const std::span<const double> late =
      std::span<const double>(mean->data).subspan(first, nt - first);
  x.v = mean_of(late);
  x.se = batch_means_stderr(late);
  x.n = per && per->shape.size() == 2 ? per->shape[0] : s.realizations(run);
  x.how = "batch means over the late window";
  if (!x.ok()) m.add(rel + ":transverse/" + name + " (no finite value in the late window)");
  return x;
}

/// Early peak temperature (T/T1): the maximum of shock/peak_temperature over 0 < t <= 0.5 tau1,
/// per realization (mean and standard error over realizations) where the per-realization series
/// exists, else of the ensemble-mean series with its stderr at the maximum.
Num early_peak(Source& s, const std::string& run, Missing& m, double& at_time) {
  const std::string rel = run + "/fields.h5";
  Num x;
  at_time = kNaN;
  const auto t = s.h5(rel, "piston_frame/time", m);
  if (!t) return x;
  const std::size_t nt = t->data.size();
  auto in_window = [&](std::size_t k) {
    return t->data[k] > t->data.front() && t->data[k] - t->data.front() <= kEarlyWindow + 1e-9;
  };
  Missing per_missing;
  const auto per = s.h5(rel, "shock/peak_temperature_per_realization", per_missing);
  if (per && per->shape.size() == 2 && per->shape[1] == nt && per->shape[0] >= 1) {
    std::vector<double> peaks, times;
    for (std::size_t r = 0; r < per->shape[0]; ++r) {
      double best = kNaN, bt = kNaN;
      for (std::size_t k = 0; k < nt; ++k)
        if (in_window(k) && finite(per->data[r * nt + k]) && !(per->data[r * nt + k] <= best)) {
          best = per->data[r * nt + k];
          bt = t->data[k];
        }
      if (finite(best)) {
        peaks.push_back(best);
        times.push_back(bt);
      }
    }
    x.v = mean_of(peaks);
    x.se = stderr_of(peaks);
    x.n = peaks.size();
    at_time = mean_of(times);
    if (!x.ok()) m.add(rel + ":shock/peak_temperature_per_realization (no sample in 0 < t <= 0.5)");
    return x;
  }
  const auto mean = s.h5(rel, "shock/peak_temperature", m);
  if (!mean) return x;
  const auto se = s.h5(rel, "shock/peak_temperature_stderr", per_missing);
  std::size_t kb = nt;
  for (std::size_t k = 0; k < nt && k < mean->data.size(); ++k)
    if (in_window(k) && finite(mean->data[k]) && (kb == nt || mean->data[k] > mean->data[kb]))
      kb = k;
  if (kb == nt) {
    m.add(rel + ":shock/peak_temperature (no sample in 0 < t <= 0.5)");
    return x;
  }
  x.v = mean->data[kb];
  x.se = se && kb < se->data.size() ? se->data[kb] : kNaN;
  x.n = s.realizations(run);
  at_time = t->data[kb];
  return x;
}

/// Mean of strips [a, b) of a [time][strip] field at sample k (NaN strips skipped).
double strip_mean(const H5Array& f, std::size_t k, std::size_t a, std::size_t b) {
  if (f.shape.size() != 2) return kNaN;
  const std::size_t S = f.shape[1];
  if (k >= f.shape[0] || a >= S) return kNaN;
  return mean_of(std::span<const double>(f.data).subspan(k * S + a, std::min(b, S) - a));
}

/// Piston-face T / E_A (E_A = u*^2/2, T = (T/T1)/2): fields.h5 shock/piston_temperature (the
/// piston strip) averaged over the last kEndWindow tau1 of the samples taken. With >= kMinSpread
/// realizations the mean and SE of the per-realization window means, else the ensemble-mean
/// series with the batch-means SE of the window's samples.
Num piston_energy(Source& s, const std::string& run, double ustar, Missing& m) {
  const std::string rel = run + "/fields.h5";
  Num x;
  const auto t = s.h5(rel, "piston_frame/time", m);
  if (!t) return x;
  const auto T = s.h5(rel, "shock/piston_temperature", m);
  const std::size_t nt = t->data.size();
  if (!T || T->data.size() != nt || !(ustar > 0)) return x;
  std::size_t last = 0;
  for (std::size_t k = 0; k < nt; ++k)
    if (finite(T->data[k])) last = k + 1;
  if (last == 0) return x;
  std::size_t first = last;
  while (first > 0 && t->data[first - 1] >= t->data[last - 1] - kEndWindow + 1e-9) --first;
  const double to_fraction = 0.5 / (0.5 * ustar * ustar);  // (T/T1) T1 / E_A
  Missing ignore;
  const auto per = s.h5(rel, "shock/piston_temperature_per_realization", ignore);
  if (per && per->shape.size() == 2 && per->shape[1] == nt && per->shape[0] >= kMinSpread) {
    std::vector<double> means;
    for (std::size_t r = 0; r < per->shape[0]; ++r)
      means.push_back(to_fraction * mean_of(std::span<const double>(per->data).subspan(
                                        r * nt + first, last - first)));
    x.v = mean_of(means);
    x.se = stderr_of(means);
    x.n = means.size();
    return x;
  }
  std::vector<double> v;
  for (std::size_t k = first; k < last; ++k) v.push_back(to_fraction * T->data[k]);
  x.v = mean_of(v);
  x.se = batch_means_stderr(v);
  x.n = s.realizations(run);
  x.how = "batch means over the last τ1";
  return x;
}

RunParams nominal_for(const std::string& run) {
  if (run == "headline") return {20.0, 10.0, 0.95, kEta1Paper};
  for (const auto& q : kEqRatio)
    if (run == std::string("eq_ratio_up") + q.up + "_us" + q.us)
      return {std::atof(q.up), std::atof(q.us), 0.95, kEta1Paper};
  for (const char* r : kGridR)
    for (const char* e : kGridEps)
      if (run == grid_name(r, e)) return {10.0 * std::atof(r), 10.0, std::atof(e), kEta1Paper};
  return {};
}

FrontSpeeds run_front_speeds(Source& s, const std::string& run, Missing& m) {
  const double up = s.params(run, nominal_for(run)).up;
  const std::string rel = run + "/fields.h5";
  const auto t = s.h5(rel, "piston_frame/time", m);
  if (!t) return {};
  const auto f = s.h5(rel, "shock/front_position", m);
  if (!f || f->data.size() != t->data.size()) return {};
  Missing ignore;
  const auto per = s.h5(rel, "shock/front_position_per_realization", ignore);
  const json* sj = s.json_file(run + "/summary.json", ignore);
  const bool per_ok = per && per->shape.size() == 2 && per->shape[1] == t->data.size();
  return front_speeds(t->data, f->data, per_ok ? per->data : std::vector<double>{},
                      per_ok ? per->shape[0] : 0, up, jopt(sj, "lx"));
}

// ---------------------------------------------------------------- the claim engine

std::string speeds_text(const FrontSpeeds& f) {
  return "slowest of " + std::to_string(f.windows) + " 1-τ1 windows " + fnum(f.slowest.v, 2) +
         " ± " + fnum(f.slowest.se, 2) + " λ1/τ1 at t = " + fnum(f.at, 2) + " τ1, late " +
         fnum(f.late.v, 2) + " ± " + fnum(f.late.se, 2) + " (stall threshold: ¼ late − " +
         fnum(f.threshold_se, 2) + " SE)";
}

/// What a claim's measurement gives the engine: one verdict per judged run or point (combined
/// by rule 7), our value, a note, what was missing, and the Details rows.
struct Outcome {
  std::vector<Verdict> parts;
  std::string ours;
  std::string note;
  Missing missing;
  std::vector<std::string> detail_header;
  std::vector<std::vector<std::string>> detail_rows;
};

struct Claim;
using Measure = Outcome (*)(Source&, const Claim&);

/// The runs a claim reads.
enum class Runs { kNone, kHeadline, kEqRatio, kGridEps95Low, kGridR2, kGridUnstable, kSweep };

/// One claim of the paper: an entry of kClaims. The engine fills the row's id, section, words,
/// paper value and criterion ("measured; rule") from it and calls `measure` for the rest.
struct Claim {
  const char* id;
  const char* section;
  const char* words;     ///< the paper's claim, in our words, with where it is said
  const char* paper;     ///< the paper's value
  const char* measured;  ///< what we measure, from which files
  const char* rule;      ///< the decision rule
  Measure measure;
  Runs runs = Runs::kNone;
  double lo = kNaN, hi = kNaN;  ///< a band or a u_p/u* range, where the measure takes one
  int variant = 0;              ///< which of a measure's cases (documented at the measure)
  /// Shown when the claim disagrees: what the evidence is worth and what would decide it.
  const char* to_decide = nullptr;
};

Verdict combine(const std::vector<Verdict>& parts) {
  bool any = false, bad = false;
  for (Verdict v : parts) {
    if (v == Verdict::kNotMeasured) continue;
    any = true;
    if (v == Verdict::kDisagree) bad = true;
  }
  if (!any) return Verdict::kNotMeasured;
  return bad ? Verdict::kDisagree : Verdict::kAgree;
}

/// Agree if the difference d (claimed positive) exceeds 2 standard errors (or is positive when
/// there is no error estimate).
Verdict positive_verdict(double d, double se) {
  if (!finite(d)) return Verdict::kNotMeasured;
  const double s = finite(se) ? se : 0.0;
  return d > 2.0 * s && d > 0 ? Verdict::kAgree : Verdict::kDisagree;
}

std::vector<std::string> grid_runs(const std::vector<std::string>& ratios,
                                   const std::vector<std::string>& eps) {
  std::vector<std::string> out;
  for (const auto& r : ratios)
    for (const auto& e : eps) out.push_back(grid_name(r, e));
  return out;
}

std::vector<std::string> all_grid() {
  return grid_runs({std::begin(kGridR), std::end(kGridR)},
                   {std::begin(kGridEps), std::end(kGridEps)});
}

// ------------------------------------------------ (1) the initial jump

Outcome measure_jump(Source& s, const Claim& c) {
  Outcome o;
  const RunParams p = s.params("headline", nominal_for("headline"));
  const double target = p.up * p.up, lo = target * (1 - kRelTol), hi = target * (1 + kRelTol);
  const auto el = theory::elastic_shock(p.up, p.eta1);
  if (c.variant == 1) {  // the theory value itself
    o.ours = "elastic Hugoniot T2/T1 = " + fnum(el.temperature_ratio, 4) +
             " at u_p = " + fpar(p.up) + " (theory, exact)";
    o.parts.push_back(band_verdict(el.temperature_ratio, kNaN, lo, hi));
    o.note = "T2/T1 = u_p² + 1 + 2 p1 u_p/D exactly; u_p² = " + fnum(target) +
             " is its strong-shock limit";
    return o;
  }
  double at = kNaN;
  const Num peak = early_peak(s, "headline", o.missing, at);
  const Verdict v = band_verdict(peak.v, peak.se, lo, hi);
  o.parts.push_back(v);
  if (peak.ok()) {
    o.ours = show(peak);
    o.note = "u_p² = " + fnum(target) + ", band " + show_band(lo, hi) + "; at t ≈ " + fnum(at, 2) +
             " τ1; elastic Hugoniot T2/T1 = " + fnum(el.temperature_ratio, 4) +
             " (MD/theory = " + fnum(peak.v / el.temperature_ratio) + ")";
    if (v == Verdict::kDisagree)
      o.note = "the early peak is " + fnum(peak.v / target) + " × u_p², outside ±10%; " + o.note;
  }
  return o;
}

// ------------------------------------------------ (2) the piston-face kinetic energy

/// The paper's reading at a restitution: ≈ 5% of E_A at 0.80, ≈ 8% at 0.95 (each ±10%, rule 3),
/// the range 5-8% in between.
void energy_band(double eps, double& lo, double& hi) {
  if (std::abs(eps - 0.80) < 1e-9) {
    lo = 0.05 * (1 - kRelTol);
    hi = 0.05 * (1 + kRelTol);
  } else if (std::abs(eps - 0.95) < 1e-9) {
    lo = 0.08 * (1 - kRelTol);
    hi = 0.08 * (1 + kRelTol);
  } else {
    lo = 0.05;
    hi = 0.08;
  }
}

std::vector<std::string> runs_of(Runs r) {
  switch (r) {
    case Runs::kHeadline:
      return {"headline"};
    case Runs::kEqRatio: {
      std::vector<std::string> v;
      for (const auto& q : kEqRatio) v.push_back(std::string("eq_ratio_up") + q.up + "_us" + q.us);
      return v;
    }
    case Runs::kGridEps95Low:
      return grid_runs({"1.0", "1.5", "2.0"}, {"0.95"});
    case Runs::kGridR2:
      return grid_runs({"2.0"}, {std::begin(kGridEps), std::end(kGridEps)});
    default:
      return {};
  }
}

Outcome measure_piston_energy(Source& s, const Claim& c) {
  Outcome o;
  std::vector<std::string> bad, shown;
  o.detail_header = {"run",    "u_p/u*", "ε", "T/E_A at the piston (last τ1)", "paper's reading",
                     "verdict"};
  for (const auto& run : runs_of(c.runs)) {
    const RunParams p = s.params(run, nominal_for(run));
    Missing mr;
    const Num x = piston_energy(s, run, p.ustar, mr);
    double lo, hi;
    energy_band(p.eps, lo, hi);
    const Verdict v = band_verdict(x.v, x.se, lo, hi);
    o.parts.push_back(v);
    o.missing.merge(mr);
    const std::string reading = std::abs(p.eps - 0.80) < 1e-9   ? "≈ 5%"
                                : std::abs(p.eps - 0.95) < 1e-9 ? "≈ 8%"
                                                                : "5–8%";
    o.detail_rows.push_back({run, fpar(p.ratio()), fpar(p.eps),
                             x.ok() ? show(x, 100, "%") : "missing",
                             reading + " " + show_band(lo, hi, 100, "%"), to_string(v)});
    if (x.ok()) shown.push_back((c.runs == Runs::kHeadline ? "" : run + " ") + show(x, 100, "%"));
    if (v == Verdict::kDisagree) bad.push_back(run + " " + pct(x.v) + " vs " + reading);
  }
  o.ours = join(shown, "; ");
  o.note =
      "the paper's values are read off its figures (kinetic energy at the piston face, "
      "diffratioT, ratio2diffepsT)";
  if (!bad.empty()) o.note = "outside the reading: " + join(bad, ", ") + "; " + o.note;
  return o;
}

// ------------------------------------------------ (3) the shock speed against theory

/// variant 0: D vs the elastic D for u_p/u* in [lo, hi]; 1: vs the isothermal D; 2: D/u_p vs 1.
Outcome measure_speed(Source& s, const Claim& c) {
  Outcome o;
  const auto pts = read_sweep(s, "velocity", o.missing);
  std::vector<std::string> bad;
  std::vector<double> vals;
  o.detail_header = {"u_p/u*",       "u_p",   "D (MD)", "D elastic",
                     "D isothermal", "D/u_p", "n",      "verdict"};
  for (const auto& q : pts) {
    if (!(q.ratio >= c.lo - 1e-9 && q.ratio <= c.hi + 1e-9)) continue;
    double lo = kNaN, hi = kNaN, v = q.D, se = q.D_se;
    const double ref = c.variant == 0 ? q.el_D : c.variant == 1 ? q.iso_D : 1.0;
    lo = ref * (1 - kRelTol);
    hi = ref * (1 + kRelTol);
    if (c.variant == 2) {
      v = q.D / q.up;
      se = q.D_se / q.up;
    }
    Verdict vd = Verdict::kNotMeasured;
    if (!finite(q.D))
      o.missing.add(q.dir + " (shock_speed nan)");
    else if (!finite(lo))
      o.missing.add(q.dir + " (theory nan)");
    else
      vd = band_verdict(v, se, lo, hi);
    o.parts.push_back(vd);
    if (vd == Verdict::kDisagree)
      bad.push_back("u_p/u* = " + fpar(q.ratio) + ": " + fnum(v) + " vs " + fnum(ref));
    if (finite(v)) vals.push_back(v);
    o.detail_rows.push_back({fpar(q.ratio), fpar(q.up), show(Num{.v = q.D, .se = q.D_se, .n = q.n}),
                             fnum(q.el_D), fnum(q.iso_D), fnum(q.D / q.up),
                             q.n ? std::to_string(q.n) : "?", to_string(vd)});
  }
  if (!vals.empty()) {
    const auto [mn, mx] = std::minmax_element(vals.begin(), vals.end());
    o.ours = std::string(c.variant == 2 ? "D/u_p = " : "D = ") +
             (vals.size() == 1 ? fnum(*mn) : fnum(*mn) + " – " + fnum(*mx)) + " (" +
             std::to_string(vals.size()) + (vals.size() == 1 ? " point" : " points") +
             ", each ± SE in Details)";
  }
  if (!pts.empty() && o.parts.empty()) o.missing.add("velocity sweep points in this u_p/u* range");
  if (!bad.empty()) o.note = "off by more than 10% + 2 SE at " + join(bad, "; ");
  return o;
}

// ------------------------------------------------ (4) pull-back and stall (eps = 0.95)

struct PullbackData {
  std::optional<bool> present;
  Num depth, time;
  double largest_drop = kNaN, threshold = kNaN;
};

PullbackData pullback_of(Source& s, const std::string& run, Missing& m) {
  const std::string rel = run + "/analysis.json";
  const json* j = s.json_file(rel, m);
  PullbackData d;
  d.present = jbool(j, rel, "pullback_present", m);
  d.depth = Num{.v = jopt(j, "pullback_depth"),
                .se = jopt(j, "pullback_depth_stderr"),
                .n = s.realizations(run)};
  d.time = Num{.v = jopt(j, "pullback_time"),
               .se = jopt(j, "pullback_time_stderr"),
               .n = s.realizations(run)};
  d.largest_drop = jopt(j, "pullback_largest_drop");
  d.threshold = jopt(j, "pullback_threshold");
  return d;
}

std::vector<std::string> pullback_row(const std::string& run, const PullbackData& d, Verdict v) {
  const std::string what = d.present ? (*d.present ? "yes" : "no") : "missing";
  return {run,
          what,
          d.depth.ok() ? show(d.depth) : "-",
          fnum(d.largest_drop) + " / " + fnum(d.threshold),
          d.time.ok() ? show(d.time) : "-",
          to_string(v)};
}

const std::vector<std::string> kPullbackHeader = {"run",
                                                  "pull-back",
                                                  "depth (λ1)",
                                                  "largest drop / threshold (λ1)",
                                                  "time of the minimum (τ1)",
                                                  "verdict"};

/// variant 0: no pull-back at u_p/u* = 1.0 (4a); 1: from 2.0 on, a pull-back deeper than the
/// largest drop at 1.5 (4b); 2: a stall at 1.5 (4c).
Outcome measure_pullback(Source& s, const Claim& c) {
  Outcome o;
  o.detail_header = kPullbackHeader;
  if (c.variant == 0) {
    const std::string run = grid_name("1.0", "0.95");
    const PullbackData d = pullback_of(s, run, o.missing);
    // "None" needs a scanned front: a NaN largest drop is a detector that saw nothing.
    const Verdict v = !d.present                      ? Verdict::kNotMeasured
                      : *d.present                    ? Verdict::kDisagree
                      : std::isfinite(d.largest_drop) ? Verdict::kAgree
                                                      : Verdict::kNotMeasured;
    o.parts.push_back(v);
    o.detail_rows.push_back(pullback_row(run, d, v));
    if (d.present)
      o.ours = *d.present ? "pull-back, depth " + show(d.depth)
                          : "none (largest drop " + fnum(d.largest_drop) + " λ1, threshold " +
                                fnum(d.threshold) + ")";
    if (v == Verdict::kDisagree)
      o.note = "u_p/u* = 1.0 has a pull-back (depth " + fnum(d.depth.v) + " λ1)";
    Missing ignore;
    const FrontSpeeds f = run_front_speeds(s, run, ignore);
    if (f.ok())
      o.note += std::string(o.note.empty() ? "" : "; ") +
                "front speed relative to the piston: " + speeds_text(f) +
                (f.stalled ? " (stalls)" : " (no stall)");
    return o;
  }
  if (c.variant == 1) {
    Missing m15;
    const PullbackData ref = pullback_of(s, grid_name("1.5", "0.95"), m15);
    o.missing.merge(m15);
    const double ref_drop = ref.present && *ref.present ? ref.depth.v : ref.largest_drop;
    std::vector<std::string> shown, bad;
    for (const char* r : {"2.0", "2.5", "3.0"}) {
      const std::string run = grid_name(r, "0.95");
      Missing mr;
      const PullbackData d = pullback_of(s, run, mr);
      o.missing.merge(mr);
      Verdict v = Verdict::kNotMeasured;
      if (d.present && !*d.present) {
        v = Verdict::kDisagree;
        bad.push_back(std::string(r) + " has none");
      } else if (d.present && finite(ref_drop)) {
        v = positive_verdict(d.depth.v - ref_drop, d.depth.se);
        if (v == Verdict::kDisagree)
          bad.push_back(std::string(r) + " depth " + fnum(d.depth.v) + " not above " +
                        fnum(ref_drop) + " + 2 SE");
      }
      o.parts.push_back(v);
      o.detail_rows.push_back(pullback_row(run, d, v));
      if (d.present)
        shown.push_back(std::string(r) + ": " + (*d.present ? "depth " + show(d.depth) : "none"));
    }
    o.detail_rows.insert(o.detail_rows.begin(),
                         pullback_row(grid_name("1.5", "0.95"), ref, Verdict::kNotMeasured));
    o.detail_rows.front().back() = "reference";
    if (finite(ref_drop)) o.ours = "u_p/u* = 1.5: largest drop " + fnum(ref_drop) + " λ1; ";
    o.ours += join(shown, "; ");
    o.note =
        "IV.C sums this up as \"as the piston velocity increases to u_p/u* = 1.5 and above, "
        "the shock front stalls and pulls back towards the piston\"; III.B, tied to the "
        "compareXT figure, separates the two: a stall at 1.5 (4c), a more marked pull-back "
        "from 2.0";
    if (!bad.empty()) o.note = join(bad, "; ") + "; " + o.note;
    return o;
  }
  // variant 2: the stall at 1.5.
  const std::string run = grid_name("1.5", "0.95");
  const PullbackData d = pullback_of(s, run, o.missing);
  Missing mf;
  const FrontSpeeds f = run_front_speeds(s, run, mf);
  Verdict v = Verdict::kNotMeasured;
  if (d.present && *d.present) {
    v = Verdict::kAgree;
    o.ours = "pull-back detected (depth " + fnum(d.depth.v) + " λ1); ";
  }
  if (f.ok()) {
    if (v != Verdict::kAgree) v = f.stalled ? Verdict::kAgree : Verdict::kDisagree;
    o.ours += speeds_text(f) + " (n = " + std::to_string(s.realizations(run)) + ")";
  } else if (v != Verdict::kAgree) {
    o.missing.merge(mf);
  }
  o.parts.push_back(v);
  Missing ignore;
  const FrontSpeeds f1 = run_front_speeds(s, grid_name("1.0", "0.95"), ignore);
  if (f1.ok())
    o.note = "u_p/u* = 1.0: " + speeds_text(f1) + (f1.stalled ? " (also stalls)" : " (no stall)");
  if (v == Verdict::kDisagree)
    o.note =
        "the slowest window is not significantly below ¼ of the late speed once the "
        "minimum over " +
        std::to_string(f.windows) + " windows is allowed for" +
        (o.note.empty() ? "" : "; " + o.note);
  return o;
}

// ------------------------------------------------ (5) headline times

/// variant 0: re-pressurization at t ≈ 2 (5a); 1: re-acceleration at t ≈ 3 (5b).
Outcome measure_headline_time(Source& s, const Claim& c) {
  Outcome o;
  const std::string rel = "headline/analysis.json";
  const json* j = s.json_file(rel, o.missing);
  const double target = c.variant == 1 ? 3.0 : 2.0;
  const double lo = target - kTimeTol, hi = target + kTimeTol;
  Verdict v = Verdict::kNotMeasured;
  if (c.variant == 1) {
    const auto present = jbool(j, rel, "pullback_present", o.missing);
    if (present && !*present) {
      o.ours = "no pull-back detected";
      v = Verdict::kDisagree;
      o.note = "the front never recedes, so there is no re-acceleration to time";
    } else if (present) {
      const Num t{.v = jnum(j, rel, "pullback_time", o.missing),
                  .se = jopt(j, "pullback_time_stderr"),
                  .n = s.realizations("headline")};
      v = band_verdict(t.v, t.se, lo, hi);
      if (t.ok()) o.ours = "t = " + show(t) + " τ1";
      if (v == Verdict::kDisagree)
        o.note = "the front's distance is minimal at t = " + fnum(t.v) + " τ1";
    }
  } else {
    const double paths = jopt(j, "repressurization_paths");
    if (j && finite(paths) && paths == 0) {
      o.ours = "no path re-pressurizes";
      v = Verdict::kDisagree;
      o.note = "no particle path shows a pressure rise after its post-shock minimum";
    } else if (j) {
      const Num t{.v = jnum(j, rel, "repressurization_time", o.missing), .se = kNaN, .n = 0};
      v = band_verdict(t.v, t.se, lo, hi);
      if (t.ok())
        o.ours = "t = " + fnum(t.v) + " τ1 at ξ = " + fnum(jopt(j, "repressurization_xi")) +
                 " λ1 (" + fpar(paths) +
                 " paths re-pressurize; n = " + std::to_string(s.realizations("headline")) +
                 ", no SE)";
      if (v == Verdict::kDisagree)
        o.note = "re-pressurization at t = " + fnum(t.v) + " τ1, outside ±0.5 τ1 of 2";
    }
  }
  o.parts.push_back(v);
  return o;
}

// ------------------------------------------------ (6) the instability

Outcome measure_unstable(Source& s, const Claim&) {
  Outcome o;
  std::vector<std::string> stable;
  int n_unstable = 0, n_judged = 0;
  std::string at1;
  o.detail_header = {"run", "unstable", "late excess variance", "counts"};
  std::vector<std::pair<std::string, std::string>> cases = {{"headline", "2.0"}};
  for (const char* r : kGridR)
    for (const char* e : kGridEps) cases.emplace_back(grid_name(r, e), r);
  for (const auto& [run, r] : cases) {
    const std::string rel = run + "/analysis.json";
    const std::string e = run == "headline" ? "0.95 (headline)" : run.substr(run.size() - 4);
    Missing mr;
    const json* j = s.json_file(rel, mr);
    const auto u = jbool(j, rel, "unstable", mr);
    const Num ev{.v = jopt(j, "late_excess_variance"),
                 .se = jopt(j, "late_excess_variance_stderr"),
                 .n = s.realizations(run)};
    const bool judged = r != "1.0";
    if (judged) {
      o.parts.push_back(u ? (*u ? Verdict::kAgree : Verdict::kDisagree) : Verdict::kNotMeasured);
      o.missing.merge(mr);
      if (u) {
        ++n_judged;
        if (*u)
          ++n_unstable;
        else
          stable.push_back(run + " (" + fnum(ev.v) + " ± " + fnum(ev.se, 2) + ", " +
                           fnum(ev.v / ev.se, 2) + " SE, n = " + std::to_string(ev.n) + ")");
      }
    } else if (u) {
      at1 += std::string(at1.empty() ? "" : ", ") + "ε " + e + (*u ? " unstable" : " stable");
    }
    o.detail_rows.push_back({run, u ? (*u ? "yes" : "no") : "missing", ev.ok() ? show(ev) : "-",
                             judged ? "yes" : "no (u_p/u* = 1.0)"});
  }
  if (n_judged > 0)
    o.ours = std::to_string(n_unstable) + " of " + std::to_string(n_judged) + " runs unstable" +
             (at1.empty() ? "" : "; at 1.0: " + at1);
  if (!stable.empty()) o.note = "stable by the 4 SE rule: " + join(stable, ", ");
  return o;
}

/// The wavelengths the box allows: Ly/k for the first modes (from a summary's ly).
std::string modes_note(Source& s) {
  Missing ignore;
  double ly = kNaN;
  for (const auto& run : all_grid()) {
    ly = jopt(s.json_file(run + "/summary.json", ignore), "ly");
    if (finite(ly)) break;
  }
  std::string list = "Ly/k";
  if (finite(ly)) {
    std::vector<std::string> v;
    for (int k = 1; k <= 4; ++k) v.push_back(fnum(ly / k));
    list += " = " + join(v, ", ") + ", ... λ1";
  }
  return "the dominant wavelength can only take the box's modes " + list +
         ", so a late mean mixes neighbouring modes and differences are coarse";
}

/// 6b: lambda(0.95) - lambda(0.80) pooled over u_p/u* = 1.5..3.0.
Outcome measure_fingers(Source& s, const Claim&) {
  Outcome o;
  std::vector<double> diffs, ses;
  o.detail_header = {"u_p/u*", "ε 0.80", "ε 0.90", "ε 0.95", "λ(0.95) − λ(0.80)"};
  for (const char* r : kGridR) {
    if (std::string(r) == "1.0") continue;
    Num val[3];
    for (int k = 0; k < 3; ++k) {
      Missing mr;
      val[k] = late_transverse(s, grid_name(r, kGridEps[k]), "dominant_wavelength", mr);
      if (k != 1) o.missing.merge(mr);
    }
    std::string dcell = "-";
    if (val[0].ok() && val[2].ok()) {
      const double d = val[2].v - val[0].v, se = std::hypot(val[0].se0(), val[2].se0());
      diffs.push_back(d);
      ses.push_back(se);
      dcell = show(Num{.v = d, .se = se, .n = 0, .over = ""});
    }
    o.detail_rows.push_back({r, val[0].ok() ? show(val[0]) : "missing",
                             val[1].ok() ? show(val[1]) : "missing",
                             val[2].ok() ? show(val[2]) : "missing", dcell});
  }
  Verdict v = Verdict::kNotMeasured;
  if (!diffs.empty()) {
    const double pooled = mean_of(diffs);
    double s2 = 0;
    for (double e : ses) s2 += e * e;
    const double pooled_se = std::sqrt(s2) / static_cast<double>(diffs.size());
    v = positive_verdict(pooled, pooled_se > 0 ? pooled_se : kNaN);
    o.ours = "mean λ(0.95) − λ(0.80) = " +
             show(Num{.v = pooled, .se = pooled_se, .n = diffs.size(), .over = "u_p/u* pairs"}) +
             " λ1";
    if (v == Verdict::kDisagree)
      o.note = pooled > 0 ? "the trend has the paper's sign but is within 2 SE (not significant); "
                          : "the trend is reversed: longer wavelength at lower ε; ";
  }
  o.parts.push_back(v);
  o.note += modes_note(s);
  return o;
}

/// 6c (variant 0): late excess variance grows from 1.5 to the highest u_p/u*, every eps;
/// 6d (variant 1): the late dominant wavelength shrinks.
Outcome measure_ratio_trend(Source& s, const Claim& c) {
  Outcome o;
  const bool wavelength = c.variant == 1;
  std::vector<std::string> shown, bad;
  o.detail_header = {"ε",
                     "u_p/u* = 1.5",
                     "u_p/u* = 2.0",
                     "u_p/u* = 2.5",
                     "u_p/u* = 3.0",
                     wavelength ? "λ(1.5) − λ(highest)" : "EV(highest) − EV(1.5)",
                     "verdict"};
  for (const char* e : kGridEps) {
    Num val[4];
    std::vector<std::string> row = {e};
    for (int k = 0; k < 4; ++k) {
      const std::string run = grid_name(kGridR[k + 1], e);
      Missing mr;
      val[k] = wavelength ? late_transverse(s, run, "dominant_wavelength", mr)
                          : summary_num(s, run, "analysis.json", "late_excess_variance", mr);
      if (k == 0) o.missing.merge(mr);
      row.push_back(val[k].ok() ? show(val[k]) : "missing");
    }
    Verdict v = Verdict::kNotMeasured;
    std::string dcell = "-";
    int top = 3;  // the highest u_p/u* measured
    while (top > 0 && !val[top].ok()) --top;
    if (val[0].ok() && top > 0) {
      const double d = wavelength ? val[0].v - val[top].v : val[top].v - val[0].v;
      const double se = std::hypot(val[0].se0(), val[top].se0());
      v = positive_verdict(d, se > 0 ? se : kNaN);
      const std::string vs = top < 3 ? std::string(" (vs ") + kGridR[top + 1] + ")" : "";
      dcell = show(Num{.v = d, .se = se, .n = 0, .over = ""}) + vs;
      shown.push_back("ε " + std::string(e) + ": " + fnum(d) + " ± " + fnum(se, 2) + vs);
      if (v == Verdict::kDisagree)
        bad.push_back("ε " + std::string(e) + (d > 0 ? " (within 2 SE)" : " (reversed)"));
    }
    o.parts.push_back(v);
    row.push_back(dcell);
    row.push_back(to_string(v));
    o.detail_rows.push_back(row);
  }
  if (!shown.empty())
    o.ours = std::string(wavelength ? "λ(1.5) − λ(3.0) (λ1): " : "EV(3.0) − EV(1.5): ") +
             join(shown, "; ");
  if (!bad.empty()) o.note = "not significant or reversed at " + join(bad, ", ");
  if (wavelength) o.note += std::string(o.note.empty() ? "" : "; ") + modes_note(s);
  return o;
}

/// Unstable grid runs (and the headline if unstable), in layout order.
std::vector<std::string> unstable_runs(Source& s, bool with_headline, Missing& m,
                                       std::size_t& checked) {
  std::vector<std::string> runs, out;
  if (with_headline) runs.push_back("headline");
  for (const auto& r : all_grid()) runs.push_back(r);
  checked = 0;
  for (const auto& run : runs) {
    const std::string rel = run + "/analysis.json";
    Missing mr;
    const auto u = jbool(s.json_file(rel, mr), rel, "unstable", mr);
    m.merge(mr);
    if (!u) continue;
    ++checked;
    if (*u) out.push_back(run);
  }
  return out;
}

// ------------------------------------------------ (7) wavelength vs the relaxation zone

Outcome measure_wavelength_vs_zone(Source& s, const Claim&) {
  Outcome o;
  std::size_t checked = 0;
  Missing mu;
  const auto runs = unstable_runs(s, true, mu, checked);
  std::vector<double> q;
  std::vector<std::string> bad;
  o.detail_header = {"run", "λ late (λ1)", "zone width late (λ1)", "λ / width", "verdict"};
  for (const auto& run : runs) {
    Missing mr;
    const Num lam = late_transverse(s, run, "dominant_wavelength", mr);
    const Num w = late_transverse(s, run, "zone_width", mr);
    o.missing.merge(mr);
    Verdict v = Verdict::kNotMeasured;
    Num ratio;
    if (lam.ok() && w.ok() && w.v > 0) {
      ratio.v = lam.v / w.v;
      ratio.se = (finite(lam.se) || finite(w.se))
                     ? ratio.v * std::hypot(lam.se0() / lam.v, w.se0() / w.v)
                     : kNaN;
      ratio.n = std::min(lam.n, w.n);
      ratio.over = lam.over;
      ratio.how = lam.how;
      v = band_verdict(ratio.v, ratio.se, 1.0 / kOrderFactor, kOrderFactor);
      q.push_back(ratio.v);
      if (v == Verdict::kDisagree) bad.push_back(run + " " + fnum(ratio.v));
    }
    o.parts.push_back(v);
    o.detail_rows.push_back({run, lam.ok() ? show(lam) : "missing", w.ok() ? show(w) : "missing",
                             ratio.ok() ? show(ratio) : "-", to_string(v)});
  }
  if (!q.empty()) {
    const auto [mn, mx] = std::minmax_element(q.begin(), q.end());
    o.ours = "λ/width = " +
             show(Num{.v = mean_of(q), .se = stderr_of(q), .n = q.size(), .over = "runs"}) +
             ", range " + fnum(*mn) + " – " + fnum(*mx);
  }
  if (runs.empty()) {
    o.missing.merge(mu);
    if (checked > 0)
      o.missing.add("an unstable run (none of " + std::to_string(checked) + " is unstable)");
  }
  if (!bad.empty()) o.note = "not within a factor 3: " + join(bad, ", ");
  return o;
}

// ------------------------------------------------ (8) tau_R vs tau_clust

struct ClusterRange {
  double lo = kNaN, hi = kNaN;
  bool lo_is_bound = false;  ///< the lower end is a lower bound (clustering not reached there)
  bool hi_is_bound = false;  ///< likewise for the upper end
  std::size_t points = 0;
  std::vector<std::string> desc;
};

ClusterRange cooling_range(Source& s, const std::string& eps, Missing& m) {
  ClusterRange cr;
  for (const char* eta : kCoolEta) {
    const std::string rel = std::string("cooling/eta") + eta + "_eps" + eps + "/summary.json";
    const json* j = s.json_file(rel, m);
    if (!j) continue;
    double t = jopt(j, "clustering_time_local");
    bool bound = false;
    if (!finite(t)) {
      t = jopt(j, "local_time");  // not reached: tau_clust exceeds the local time covered
      bound = true;
      if (!finite(t)) {
        m.add(rel + ":clustering_time_local");
        continue;
      }
    }
    ++cr.points;
    cr.desc.push_back("η " + std::string(eta) + ": " + (bound ? "> " : "") + fnum(t));
    if (!finite(cr.lo) || t < cr.lo) {
      cr.lo = t;
      cr.lo_is_bound = bound;
    }
    if (!finite(cr.hi) || t > cr.hi) {
      cr.hi = t;
      cr.hi_is_bound = bound;
    }
  }
  return cr;
}

std::string range_text(const ClusterRange& cr) {
  const std::string lo = (cr.lo_is_bound ? "> " : "") + fnum(cr.lo),
                    hi = (cr.hi_is_bound ? "> " : "") + fnum(cr.hi);
  return cr.points == 1 ? lo : lo + " – " + hi;
}

Outcome measure_tau(Source& s, const Claim&) {
  Outcome o;
  std::size_t checked = 0;
  Missing mu;
  const auto runs = unstable_runs(s, false, mu, checked);
  std::map<std::string, ClusterRange> ranges;
  std::vector<std::string> bad;
  std::vector<double> taus, tails;
  o.detail_header = {"run", "τ_R main decay (judged)", "τ_R whole tail", "τ_clust range at this ε",
                     "verdict"};
  for (const auto& run : runs) {
    const std::string e = run.substr(run.size() - 4);
    if (!ranges.count(e)) {
      Missing mc;
      ranges[e] = cooling_range(s, e, mc);
      if (ranges[e].points == 0)
        o.missing.merge(mc);
      else if (!mc.empty())
        o.missing.add("cooling ε " + e + ": " + mc.str());
    }
    const ClusterRange& cr = ranges[e];
    Missing mr;
    Num tau = summary_num(s, run, "analysis.json", "mean_tau_r_main_decay", mr);
    Missing ignore;
    Num tail = summary_num(s, run, "analysis.json", "mean_tau_r", ignore);
    const json* j = s.json_file(run + "/analysis.json", ignore);
    auto count = [&](const char* key) {
      return static_cast<std::size_t>(std::max(0.0, finite(jopt(j, key)) ? jopt(j, key) : 0.0));
    };
    tau.n = count("valid_fits_main_decay");
    tail.n = count("valid_fits");
    tau.over = tail.over = "paths";
    o.missing.merge(mr);
    Verdict v = Verdict::kNotMeasured;
    if (tau.ok() && cr.points > 0) {
      v = tau.v - 2 * tau.se0() < cr.lo ? Verdict::kAgree : Verdict::kDisagree;
      taus.push_back(tau.v);
      if (v == Verdict::kDisagree)
        bad.push_back(run + " τ_R = " + fnum(tau.v) + " ≥ " + fnum(cr.lo));
    }
    if (tail.ok()) tails.push_back(tail.v);
    o.parts.push_back(v);
    o.detail_rows.push_back(
        {run, tau.ok() ? show(tau) : "missing", tail.ok() ? show(tail) : "missing",
         cr.points ? range_text(cr) + " (" + join(cr.desc, ", ") + ")" : "missing", to_string(v)});
  }
  if (!taus.empty()) {
    const auto [mn, mx] = std::minmax_element(taus.begin(), taus.end());
    std::vector<std::string> rs;
    for (const auto& [e, cr] : ranges)
      if (cr.points) rs.push_back("ε " + e + ": " + range_text(cr));
    o.ours = "τ_R (main decay) = " + fnum(*mn) + " – " + fnum(*mx) + " over " +
             std::to_string(taus.size()) + " unstable runs; τ_clust " + join(rs, "; ");
  }
  if (!tails.empty()) {
    const auto [mn, mx] = std::minmax_element(tails.begin(), tails.end());
    o.note = "fitted over the whole tail (peak to the end of the path) τ_R = " + fnum(*mn) + " – " +
             fnum(*mx) +
             " (Details): the slow tail after the main decay, not the relaxation across the "
             "shock the paper compares";
  }
  if (runs.empty()) {
    o.missing.merge(mu);
    if (checked > 0)
      o.missing.add("an unstable grid run (none of " + std::to_string(checked) + " is unstable)");
  }
  if (!bad.empty())
    o.note =
        "τ_R not shorter than τ_clust: " + join(bad, "; ") + (o.note.empty() ? "" : "; " + o.note);
  return o;
}

// ------------------------------------------------ (9) Hugoniot end states

/// T/T1 of the registered state of a sweep point: strips 1..3 at registration_time (the sample
/// nearest to it) of its fields.h5 (or reduced.h5).
double registered_temperature(Source& s, const SweepPoint& q, Missing& m) {
  const std::string rel = q.dir + "/fields.h5";
  const auto t = s.h5(rel, "piston_frame/time", m);
  if (!t || !finite(q.reg_time)) return kNaN;
  const auto T = s.h5(rel, "piston_frame/temperature", m);
  if (!T) return kNaN;
  std::size_t k = 0;
  for (std::size_t i = 0; i < t->data.size(); ++i)
    if (std::abs(t->data[i] - q.reg_time) < std::abs(t->data[k] - q.reg_time)) k = i;
  return strip_mean(*T, k, kRegisterFirstStrip, kRegisterEndStrip);
}

/// variant 0: elastic Hugoniot for u_p/u* in [lo, hi] (9a); 1: the isotherm at the registered
/// temperature (9b).
Outcome measure_hugoniot(Source& s, const Claim& c) {
  Outcome o;
  const bool isotherm = c.variant == 1;
  const auto pts = read_sweep(s, "hugoniot", o.missing);
  std::vector<std::string> bad, away;
  std::size_t used = 0;
  o.detail_header = {"u_p/u*",
                     "registration",
                     "T/E_A registered (strips 1–3)",
                     "V = v2/v1",
                     "p2/p1 (MD)",
                     "elastic p(V)",
                     isotherm ? "isotherm p(V) at the registered T" : "isotherm p(V) at 8% E_A",
                     "ρ2/ρ1 MD / elastic / isothermal",
                     "verdict"};
  for (const auto& q : pts) {
    if (!(q.ratio >= c.lo - 1e-9 && q.ratio <= c.hi + 1e-9)) continue;
    Missing mt;
    const double t_reg = registered_temperature(s, q, mt);  // T/T1
    const double frac = finite(t_reg) && q.ustar > 0 ? t_reg / (q.ustar * q.ustar) : kNaN;
    const double tr = isotherm ? t_reg : theory::relaxed_temperature_ratio(q.ustar);
    auto curve = [&](double V) {
      return isotherm ? theory::isotherm_pressure(V, q.eta1, tr)
                      : theory::elastic_hugoniot(V, q.eta1);
    };
    Verdict v = Verdict::kNotMeasured;
    double pe = kNaN, pi = kNaN;
    if (finite(q.V)) {
      pe = theory::elastic_hugoniot(q.V, q.eta1);
      pi = finite(tr) ? theory::isotherm_pressure(q.V, q.eta1, tr) : kNaN;
    }
    const bool unrelaxed = q.registration == "not_relaxed";
    if (isotherm && finite(frac) &&
        std::abs(frac - theory::kRelaxedEnergyFraction) > 1e-3 * theory::kRelaxedEnergyFraction)
      away.push_back(fpar(q.ratio) + ": " + pct(frac) + (unrelaxed ? " (not relaxed)" : ""));
    if (unrelaxed && !isotherm) {
      o.missing.add(q.dir + " (end state not relaxed)");
    } else if (!finite(q.p) || !finite(q.V)) {
      o.missing.add(q.dir + " (pressure or volume ratio nan)");
    } else if (isotherm && !finite(tr)) {
      o.missing.merge(mt);
    } else {
      // The band: the curve over V ± 2 SE(V), widened by 10%.
      const double vse = finite(q.rho_se) && q.rho > 0 ? q.rho_se / (q.rho * q.rho) : 0.0;
      double a = curve(q.V + 2 * vse), b = curve(std::max(q.V - 2 * vse, 1e-12));
      if (!finite(b) || b < 0) b = HUGE_VAL;  // at or beyond maximum compression
      if (!finite(a)) a = curve(q.V);
      v = band_verdict(q.p, q.p_se, std::min(a, b) * (1 - kRelTol), std::max(a, b) * (1 + kRelTol));
      ++used;
      if (v == Verdict::kDisagree)
        bad.push_back("u_p/u* = " + fpar(q.ratio) + ": p2/p1 = " + fnum(q.p) + " vs " +
                      fnum(isotherm ? pi : pe));
    }
    o.parts.push_back(v);
    o.detail_rows.push_back(
        {fpar(q.ratio), q.registration.empty() ? "?" : q.registration,
         finite(frac) ? pct(frac) : "missing", fnum(q.V),
         finite(q.p) ? show(Num{.v = q.p, .se = q.p_se, .n = q.n}) : "nan", fnum(pe), fnum(pi),
         fnum(q.rho) + " / " + fnum(q.el_rho) + " / " + fnum(q.iso_rho), to_string(v)});
  }
  if (used > 0)
    o.ours = std::to_string(used) + (used == 1 ? " point" : " points") +
             " (p2/p1, the registered T and both curves at the measured V in Details)";
  if (!pts.empty() && o.parts.empty()) o.missing.add("hugoniot sweep points in this u_p/u* range");
  if (!bad.empty())
    o.note = "off the " + std::string(isotherm ? "isotherm" : "elastic Hugoniot") + ": " +
             join(bad, "; ");
  if (isotherm && used > 0)
    o.note += std::string(o.note.empty() ? "" : "; ") +
              "p2/p1 is the Helfand pressure of the measured ρ2 and T2, so at the registered T "
              "this checks that the state is in local equilibrium (a closure); the paper's "
              "content is the temperature it is registered at";
  if (!away.empty())
    o.note += std::string(o.note.empty() ? "" : "; ") +
              "registered away from the paper's 8% E_A (T/E_A of strips 1–3 where the state is "
              "registered; not relaxed = it never cooled to 8% before the run ended): " +
              join(away, ", ");
  return o;
}

// ------------------------------------------------ (10) activated-energy fractions

Outcome measure_fractions(Source&, const Claim&) {
  Outcome o;
  const double ustar = 10.0, eta1 = kEta1Paper;
  const auto a = theory::activation_paper(0.2), b = theory::activation_paper(0.3);
  // Bands: the rounding of the quoted last digit.
  o.parts.push_back(band_verdict(a.energy_fraction, kNaN, 0.0045e-2, 0.0055e-2));
  o.parts.push_back(band_verdict(b.energy_fraction, kNaN, 2.45e-2, 2.55e-2));
  o.ours = pct(a.energy_fraction) + " at 0.2, " + pct(b.energy_fraction) +
           " at 0.3 (u_rms/u* = " + fnum(a.urms_over_ustar) + ", " + fnum(b.urms_over_ustar) +
           "; theory)";
  const auto ea = theory::activation_exact(0.2, ustar, eta1),
             eb = theory::activation_exact(0.3, ustar, eta1);
  o.note =
      "a check of the paper's arithmetic under its approximation u_rms ≈ u_p, not of the "
      "simulation; with the exact elastic T2 (u_rms² = u_p² + 1 + 2 p1 u_p/D, u_rms/u* = " +
      fnum(ea.urms_over_ustar) + ", " + fnum(eb.urms_over_ustar) + ") the fractions are " +
      pct(ea.energy_fraction) + " and " + pct(eb.energy_fraction) +
      ", the contrast 0.2 vs 0.3 remains (×" + fnum(eb.energy_fraction / ea.energy_fraction, 2) +
      ")";
  return o;
}

// ------------------------------------------------ the claims

const Claim kClaims[] = {
    {.id = "1a",
     .section = "III.A",
     .words = "Initial temperature jump T/T1 ≈ u_p² (headline, u_p = 20)",
     .paper = "≈ u_p² = 400",
     .measured = "early peak = max of fields.h5 shock/peak_temperature over 0 < t ≤ 0.5 τ1, per "
                 "realization",
     .rule = "agree if ±2 SE overlaps u_p² ±10%",
     .measure = measure_jump},
    {.id = "1b",
     .section = "III.A",
     .words = "The jump is the elastic hard-disk prediction (theory, u_p = 20, η1 = 0.012)",
     .paper = "≈ u_p² = 400",
     .measured = "elastic Hugoniot T2/T1 (theory library)",
     .rule = "theory value inside u_p² ±10%",
     .measure = measure_jump,
     .variant = 1},
    {.id = "2a",
     .section = "III.B",
     .words = "Piston-face kinetic energy tends to ≈ 8% of E_A at ε = 0.95 (headline, u_p/u* = 2)",
     .paper = "≈ 8% of E_A (read off the figures)",
     .measured = "fields.h5 shock/piston_temperature (the piston strip) over E_A = u*²/2, mean "
                 "over the last τ1 of the run",
     .rule = "agree if ±2 SE overlaps 8% ±10% ([7.2%, 8.8%])",
     .measure = measure_piston_energy,
     .runs = Runs::kHeadline},
    {.id = "2b",
     .section = "III.B",
     .words = "The same ≈ 8% at u_p/u* = 2, ε = 0.95 for three scales u* = 5, 10, 20 (u_p/u* "
              "is the scaling parameter)",
     .paper = "≈ 8% of E_A (read off the figures)",
     .measured = "as 2a, in each eq_ratio run",
     .rule = "agree if ±2 SE overlaps [7.2%, 8.8%] in every run",
     .measure = measure_piston_energy,
     .runs = Runs::kEqRatio,
     .to_decide =
         "Settled on our side: each run has n = 50 and an SE of about 0.04% of E_A, some 25 times "
         "smaller than the gap to the 8% reading; the level rises by about 0.25% of E_A per "
         "doubling of u*, so u_p/u* sets the level to within ~6% but not exactly. Open is only "
         "the paper's own value, read off its figures (it prints no number): a reading of ≈ 9% "
         "would agree at u* = 5 and 10."},
    {.id = "2c",
     .section = "III.B",
     .words = "All cases u_p/u* = 1.0, 1.5, 2.0 (ε = 0.95) share a common piston-face kinetic "
              "energy \"tending to 5–8%\" of E_A",
     .paper = "5–8%; ≈ 8% at ε = 0.95 (read off the figures)",
     .measured = "as 2a, in grid_r{1.0,1.5,2.0}_eps0.95",
     .rule = "judged on the ε-specific reading: agree if ±2 SE overlaps [7.2%, 8.8%] in every run",
     .measure = measure_piston_energy,
     .runs = Runs::kGridEps95Low},
    {.id = "2d",
     .section = "III.B",
     .words = "Piston-face kinetic energy ≈ 5% of E_A at ε = 0.80 and ≈ 8% at ε = 0.95 (u_p/u* "
              "= 2)",
     .paper = "≈ 5% (ε 0.80), ≈ 8% (ε 0.95) (read off the figures)",
     .measured = "as 2a, in grid_r2.0_eps{0.80,0.90,0.95}",
     .rule = "agree if ±2 SE overlaps the reading ±10% ([4.5%, 5.5%] at 0.80, [7.2%, 8.8%] at "
             "0.95; 5–8% at 0.90) in every run",
     .measure = measure_piston_energy,
     .runs = Runs::kGridR2,
     .to_decide =
         "With n = 50 per run the SE is below 0.1% of E_A, so a gap to the ≈ 5% / ≈ 8% readings is "
         "not noise; what stays open is the paper's value, read off its figures. Deciding it "
         "would take the paper's data or a printed number; our levels are stated per ε in "
         "Details."},
    {.id = "3a",
     .section = "III.C",
     .words = "D follows the elastic hard-disk prediction up to u_p/u* = 0.2 (ε = 0.90)",
     .paper = "D = D_elastic for u_p/u* ≤ 0.2",
     .measured = "velocity/sweep.csv (ε = 0.90): shock_speed ± shock_speed_stderr vs "
                 "elastic_shock_speed",
     .rule = "agree if ±2 SE overlaps D_el ±10% at every u_p/u* ≤ 0.2",
     .measure = measure_speed,
     .lo = 0.0,
     .hi = 0.2},
    {.id = "3b",
     .section = "III.C",
     .words = "D follows the isothermal (relaxed) prediction for u_p/u* > 0.3 (ε = 0.90)",
     .paper = "D = D_isothermal for u_p/u* > 0.3",
     .measured = "velocity/sweep.csv (ε = 0.90): shock_speed ± shock_speed_stderr vs "
                 "isothermal_shock_speed",
     .rule = "agree if ±2 SE overlaps D_iso ±10% at every u_p/u* > 0.3",
     .measure = measure_speed,
     .lo = 0.3 + 1e-6,
     .hi = HUGE_VAL,
     .variant = 1},
    {.id = "3c",
     .section = "III.C",
     .words = "D/u_p approaches ≈ 1 once u_p/u* ≳ 1 (ε = 0.90)",
     .paper = "D/u_p ≈ 1.0",
     .measured = "velocity/sweep.csv (ε = 0.90): shock_speed ± shock_speed_stderr over u_p",
     .rule = "agree if ±2 SE overlaps [0.9, 1.1] at every u_p/u* ≥ 1 (the isothermal theory "
             "itself gives D/u_p = 1.18 at 0.5, 1.06 at 1)",
     .measure = measure_speed,
     .lo = 1.0,
     .hi = HUGE_VAL,
     .variant = 2},
    {.id = "4a",
     .section = "III.B",
     .words = "No pull-back at u_p/u* = 1.0, only a gradual decay of the shock velocity "
              "(ε = 0.95)",
     .paper = "none at u_p/u* = 1.0",
     .measured = "grid_r1.0_eps0.95 analysis.json pullback_present (the detector sees only the "
                 "samples before the front is within 2 λ1 of the far wall)",
     .rule = "agree if no pull-back is detected",
     .measure = measure_pullback},
    {.id = "4b",
     .section = "III.B",
     .words = "From u_p/u* = 2.0 the front pulls back \"more markedly\" than at 1.5, where it "
              "stalls (ε = 0.95, compareXT)",
     .paper = "a more marked pull-back at 2.0 (and above) than at 1.5",
     .measured = "grid_r{2.0,2.5,3.0}_eps0.95 analysis.json pullback_depth ± stderr vs the "
                 "largest drop of the front distance at 1.5 (pullback_largest_drop)",
     .rule = "agree if every run from 2.0 has a pull-back deeper than that drop by 2 SE",
     .measure = measure_pullback,
     .variant = 1},
    {.id = "4c",
     .section = "III.B",
     .words = "At u_p/u* = 1.5 the shock front stalls with respect to the piston (ε = 0.95)",
     .paper = "stalls at u_p/u* = 1.5",
     .measured = "grid_r1.5_eps0.95: a detected pull-back, or the front's speed relative to the "
                 "piston (fields.h5 shock/front_position) over non-overlapping 1-τ1 windows from "
                 "t = 0.5 up to the far-wall cut",
     .rule = "stall if the slowest window is below ¼ of the late speed (last third) by more than "
             "q(m) SE, q(m) the threshold the minimum of m windows crosses by chance with the "
             "probability of one 2 SE excursion; the same measure at 1.0 for contrast",
     .measure = measure_pullback,
     .variant = 2,
     .to_decide =
         "The paper defines no stall criterion. Ours asks for a 1-τ1 window whose speed relative "
         "to "
         "the piston is significantly below ¼ of the late speed, allowing for the minimum over "
         "all windows; with n = 50 the window SEs are ~7 times smaller than in quick mode. A "
         "front that only slows down (a minimum well above zero) is a deceleration, not a "
         "stall; a wider channel (less transverse noise per realization) or the paper's own "
         "criterion would decide the word."},
    {.id = "5a",
     .section = "III.A",
     .words = "Re-pressurization of the early particle paths at t ≈ 2 (headline)",
     .paper = "t ≈ 2",
     .measured = "headline analysis.json repressurization_time (earliest path with a "
                 "significant pressure rise, ξ = repressurization_xi)",
     .rule = "agree if inside [1.5, 2.5] τ1 (no SE: one ensemble-mean field)",
     .measure = measure_headline_time},
    {.id = "5b",
     .section = "III.A",
     .words = "The forward pressure wave reaches the lead shock and re-accelerates it at t ≈ 3 "
              "(headline)",
     .paper = "t ≈ 3",
     .measured = "headline analysis.json pullback_time (minimum of the front's distance from "
                 "the piston) ± pullback_time_stderr",
     .rule = "agree if ±2 SE overlaps [2.5, 3.5] τ1",
     .measure = measure_headline_time,
     .variant = 1},
    {.id = "6a",
     .section = "III.B",
     .words = "The shocks become unstable for u_p/u* ≳ 1 (all ε); u_p/u* = 1.0 hard to discern",
     .paper = "unstable for u_p/u* ≥ 1.5 at ε 0.80, 0.90, 0.95",
     .measured = "analysis.json unstable (late transverse excess variance > 4 SE; SE over "
                 "≥ 5 realizations, else batch means) in the headline and every grid run with "
                 "u_p/u* ≥ 1.5",
     .rule = "agree if every one is unstable; u_p/u* = 1.0 listed, not judged",
     .measure = measure_unstable},
    {.id = "6b",
     .section = "III.B",
     .words = "More fingers at lower ε: shorter late dominant wavelength at ε = 0.80 than at "
              "0.95 (u_p/u* ≥ 1.5)",
     .paper = "λ(0.80) < λ(0.95)",
     .measured = "fields.h5 transverse/dominant_wavelength averaged over the last third of each "
                 "run (SE over ≥ 5 realizations, else batch means)",
     .rule = "agree if the mean over u_p/u* of λ(0.95) − λ(0.80) > 2 SE",
     .measure = measure_fingers},
    {.id = "6c",
     .section = "III.B",
     .words = "The instability becomes more prominent with increasing u_p/u*: larger late "
              "transverse excess variance at 3.0 than at 1.5, every ε",
     .paper = "more prominent with increasing u_p/u*",
     .measured = "grid analysis.json late_excess_variance ± stderr",
     .rule = "agree if EV(3.0) (or the highest u_p/u* measured) − EV(1.5) > 2 SE for every ε",
     .measure = measure_ratio_trend},
    {.id = "6d",
     .section = "III.B",
     .words = "The clusters become more frequent with increasing u_p/u*: shorter late dominant "
              "wavelength at 3.0 than at 1.5, every ε",
     .paper = "λ(3.0) < λ(1.5)",
     .measured = "as 6b",
     .rule = "agree if λ(1.5) − λ(3.0) (or the highest u_p/u* measured) > 2 SE for every ε",
     .measure = measure_ratio_trend,
     .variant = 1,
     .to_decide =
         "Where λ(1.5) − λ(3.0) is not significant (see Ours), the channel's mode quantization is "
         "the likely reason: the late dominant wavelength can take only the modes Ly/k = 17.2, "
         "8.6, 5.75, 4.31, ... λ1 of the 17.25 λ1 channel, so a late mean is a mixture of two or "
         "three modes and a few realizations switching mode move it by λ1's. Deciding it needs "
         "wider channels (Ly = 34.5 and 69 λ1), where wavelengths between these modes exist: "
         "the channel-width study of the beyond-the-paper issue."},
    {.id = "7",
     .section = "III.B",
     .words = "Finger wavelength comparable to the relaxation length (unstable runs)",
     .paper = "same order",
     .measured = "late (last third) transverse/dominant_wavelength over late "
                 "transverse/zone_width (piston-to-front distance, an upper bound of the "
                 "relaxation zone) in every unstable run",
     .rule = "agree if ±2 SE overlaps [1/3, 3]",
     .measure = measure_wavelength_vs_zone},
    {.id = "8",
     .section = "IV.B",
     .words = "Where the shock is unstable, the relaxation time τ_R is shorter than the "
              "clustering time τ_clust",
     .paper = "τ_R < τ_clust (η = 0.05–0.25, same ε)",
     .measured = "analysis.json mean_tau_r_main_decay ± stderr over particle paths (the fit of "
                 "the temperature decay from its peak until T is within 10% of its end value: "
                 "the relaxation across the shock) of every unstable grid run vs the lowest "
                 "cooling clustering_time_local at the same ε (a run that never clusters counts "
                 "with its covered local time as a lower bound)",
     .rule = "agree if τ_R − 2 SE < that minimum; the whole-tail fit is stated beside it",
     .measure = measure_tau,
     .to_decide =
         "τ_R here is measured behind the shock at the post-shock density (η ≈ 0.3–0.5) and "
         "τ_clust "
         "in homogeneous cooling at η = 0.05–0.25, both in local mean free times, as the paper "
         "compares them; the runs the note lists have τ_R above the shortest τ_clust at their "
         "ε. The paper gives neither its τ_R fit window nor its onset criterion "
         "for τ_clust; cooling runs at the post-shock density, or the paper's definitions, "
         "would decide it."},
    {.id = "9a",
     .section = "III.C",
     .words = "Below the transition (u_p/u* ≤ 0.2) the end state follows the elastic Hugoniot "
              "(ε = 0.95)",
     .paper = "on the elastic Hugoniot",
     .measured = "hugoniot/sweep.csv pressure_ratio ± SE at the measured volume_ratio vs the "
                 "elastic Hugoniot p(V) (theory library, over V ± 2 SE)",
     .rule = "agree if ±2 SE overlaps that band ±10% at every point with u_p/u* ≤ 0.2",
     .measure = measure_hugoniot,
     .lo = 0.0,
     .hi = 0.2},
    {.id = "9b",
     .section = "III.C",
     .words = "Above the transition (u_p/u* ≥ 0.3) the end state, registered where the kinetic "
              "energy is 8% of E_A, lies on the isotherm (ε = 0.95)",
     .paper = "on the isotherm u_rms²/u*² = 0.08",
     .measured = "hugoniot/sweep.csv pressure_ratio ± SE at the measured volume_ratio vs the "
                 "isotherm p(V) at the temperature actually registered (strips 1–3 of the "
                 "point's fields.h5 at registration_time; over V ± 2 SE)",
     .rule = "agree if ±2 SE overlaps that band ±10% at every point with u_p/u* ≥ 0.3; how far "
             "the registered T is from 8% E_A is stated, not judged",
     .measure = measure_hugoniot,
     .lo = 0.3,
     .hi = HUGE_VAL,
     .variant = 1},
    {.id = "10a",
     .section = "III.C",
     .words = "Fraction of impact energy in activated collisions behind the shock, under the "
              "paper's approximation u_rms ≈ u_p",
     .paper = "0.005% at u_p/u* = 0.2, 2.5% at 0.3",
     .measured = "F(y) = e^(−y)(1 + y), y = u*²/(2 u_rms²), u_rms = u_p (theory library)",
     .rule = "agree if inside the rounding of the quoted digits ([0.0045%, 0.0055%], [2.45%, "
             "2.55%])",
     .measure = measure_fractions},
};

// ---------------------------------------------------------------- inputs table

std::string files_found(Source& s, const std::string& run, const std::vector<std::string>& files) {
  std::vector<std::string> f;
  for (const auto& name : files)
    if (s.exists(run + "/" + name)) f.push_back(name);
  return f.empty() ? "missing" : join(f, ", ");
}

std::string realization_range(const std::vector<std::size_t>& rs) {
  std::vector<std::size_t> known;
  for (auto r : rs)
    if (r > 0) known.push_back(r);
  if (known.empty()) return "-";
  const auto [mn, mx] = std::minmax_element(known.begin(), known.end());
  return *mn == *mx ? std::to_string(*mn) : std::to_string(*mn) + "–" + std::to_string(*mx);
}

/// The distinct values of a provenance key over runs, "a, b" ("unknown" where absent).
std::string provenance_of(Source& s, const std::vector<std::string>& runs, const std::string& key) {
  std::vector<std::string> v;
  for (const auto& run : runs) {
    if (!s.exists(run + "/summary.json")) continue;
    std::string x = s.provenance(run, key);
    if (key == "commit" && x != "unknown") {
      if (x.size() > 12) x = x.substr(0, 12);
      if (s.provenance(run, "dirty") == "yes") x += " (dirty)";
    }
    if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
  }
  return v.empty() ? "-" : join(v, ", ");
}

std::vector<InputInfo> collect_inputs(Source& s) {
  std::vector<InputInfo> out;
  const std::vector<std::string> shock_files = {"summary.json", "fields.h5", "reduced.h5",
                                                "analysis.json"};
  auto shock_row = [&](const std::string& run) {
    const RunParams p = s.params(run, nominal_for(run));
    const std::size_t r = s.realizations(run);
    out.push_back({run, "u_p = " + fpar(p.up) + ", u* = " + fpar(p.ustar) + ", ε = " + fpar(p.eps),
                   r ? std::to_string(r) : "-", provenance_of(s, {run}, "commit"),
                   provenance_of(s, {run}, "date"), files_found(s, run, shock_files)});
  };
  shock_row("headline");
  for (const auto& run : runs_of(Runs::kEqRatio)) shock_row(run);
  for (const auto& run : all_grid()) shock_row(run);
  for (const char* sw : {"hugoniot", "velocity"}) {
    Missing ignore;
    const auto pts = read_sweep(s, sw, ignore);
    std::vector<std::size_t> rs;
    std::vector<std::string> ratios, dirs;
    for (const auto& q : pts) {
      rs.push_back(q.n);
      ratios.push_back(fpar(q.ratio));
      dirs.push_back(q.dir);
    }
    const std::string eps =
        pts.empty() ? (std::string(sw) == "hugoniot" ? "0.95" : "0.90") : fpar(pts.front().eps);
    out.push_back(
        {sw,
         "sweep of u_p, u* = 10, ε = " + eps +
             (ratios.empty() ? "" : "; u_p/u* = " + join(ratios, ", ")),
         realization_range(rs), provenance_of(s, dirs, "commit"), provenance_of(s, dirs, "date"),
         pts.empty() ? "missing" : "sweep.csv, " + std::to_string(pts.size()) + " points"});
  }
  for (const char* e : kGridEps) {
    std::vector<std::size_t> rs;
    std::vector<std::string> etas, dirs;
    for (const char* eta : kCoolEta) {
      const std::string run = std::string("cooling/eta") + eta + "_eps" + e;
      if (!s.exists(run + "/summary.json")) continue;
      etas.push_back(eta);
      dirs.push_back(run);
      rs.push_back(s.realizations(run));
    }
    out.push_back({std::string("cooling/eta*_eps") + e,
                   "homogeneous cooling, ε = " + std::string(e), realization_range(rs),
                   provenance_of(s, dirs, "commit"), provenance_of(s, dirs, "date"),
                   etas.empty() ? "missing" : "summary.json at η = " + join(etas, ", ")});
  }
  return out;
}

std::string verdict_cell(const ClaimResult& c) {
  switch (c.verdict) {
    case Verdict::kAgree:
      return "agree";
    case Verdict::kDisagree:
      return "**disagree**";
    case Verdict::kNotMeasured:
      break;
  }
  return "not measured (missing: " + (c.missing.empty() ? std::string("inputs") : c.missing) + ")";
}

std::string note_cell(const ClaimResult& c) {
  std::string n = c.note;
  if (c.verdict != Verdict::kNotMeasured && !c.missing.empty())
    n += std::string(n.empty() ? "" : "; ") + "partial, missing: " + c.missing;
  return n;
}

}  // namespace

// ---------------------------------------------------------------- public

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kAgree:
      return "agree";
    case Verdict::kDisagree:
      return "disagree";
    case Verdict::kNotMeasured:
      break;
  }
  return "not measured";
}

std::string format_number(double v, int sig) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (!std::isfinite(v)) return "nan";
  if (v == 0) return "0";
  sig = std::max(1, sig);
  const double a = std::abs(v);
  char buf[64];
  if (a >= 1e-3 && a < 1e6) {
    const int e = static_cast<int>(std::floor(std::log10(a)));
    const int dec = std::max(0, sig - 1 - e);
    std::snprintf(buf, sizeof buf, "%.*f", dec, v);
  } else {
    std::snprintf(buf, sizeof buf, "%.*e", sig - 1, v);
  }
  std::string s = buf;
  if (s[0] == '-' && std::strtod(s.c_str(), nullptr) == 0.0) s.erase(0, 1);
  return s;
}

Verdict band_verdict(double v, double se, double lo, double hi) {
  if (!std::isfinite(v) || std::isnan(lo) || std::isnan(hi)) return Verdict::kNotMeasured;
  const double s = std::isfinite(se) ? std::abs(se) : 0.0;
  return v + 2 * s >= lo && v - 2 * s <= hi ? Verdict::kAgree : Verdict::kDisagree;
}

Report build_report(const fs::path& root, const std::string& root_label) {
  Source s(root);
  Report r;
  r.root_label = root_label;
  r.inputs = collect_inputs(s);
  for (const Claim& spec : kClaims) {
    Outcome o = spec.measure(s, spec);
    ClaimResult c;
    c.id = spec.id;
    c.section = spec.section;
    c.claim = spec.words;
    c.paper = spec.paper;
    c.criterion = std::string(spec.measured) + "; " + spec.rule;
    c.verdict = combine(o.parts);
    c.missing = o.missing.str();
    c.ours = std::move(o.ours);
    c.note = std::move(o.note);
    if (spec.to_decide) c.to_decide = spec.to_decide;
    c.detail_header = std::move(o.detail_header);
    c.detail_rows = std::move(o.detail_rows);
    r.claims.push_back(std::move(c));
  }
  r.hydro_section = hydro_section_markdown(root);
  return r;
}

std::string claims_table(const Report& r) {
  std::ostringstream o;
  o << "| # | Claim (section) | Paper | Ours (± 1 SE, n) | Criterion | Verdict | Note |\n";
  o << "|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.claims) {
    o << "| " << cell(c.id) << " | " << cell(c.claim + " (" + c.section + ")") << " | "
      << cell(c.paper) << " | " << cell(c.ours.empty() ? "-" : c.ours) << " | " << cell(c.criterion)
      << " | " << cell(verdict_cell(c)) << " | " << cell(note_cell(c)) << " |\n";
  }
  return o.str();
}

std::string report_markdown(const Report& r) {
  std::ostringstream o;
  std::size_t agree = 0, disagree = 0, missing = 0;
  for (const auto& c : r.claims) {
    if (c.verdict == Verdict::kAgree)
      ++agree;
    else if (c.verdict == Verdict::kDisagree)
      ++disagree;
    else
      ++missing;
  }
  o << "# Reproduction report: Sirmas & Radulescu, shocks in gases with activated inelastic "
       "collisions\n\n";
  o << "Generated by `hardshock report " << r.root_label << "` from the results under `"
    << r.root_label
    << "` (the reduced set `hardshock reduce` writes from the runs of `paper/run_paper.sh`, or "
       "the runs themselves). The report is a function of those files only: rerunning it on them "
       "reproduces it byte for byte, without rerunning anything.\n\n";
  {
    // Ensemble sizes by family, and the mode they imply (the paper averages 50 realizations).
    std::vector<std::pair<std::string, std::vector<std::string>>> fam;
    auto family = [](const std::string& name) {
      if (name.rfind("grid_r", 0) == 0) return std::string("grid_r*_eps*");
      if (name.rfind("eq_ratio_", 0) == 0) return std::string("eq_ratio_*");
      if (name.rfind("cooling/", 0) == 0) return std::string("cooling/*");
      return name;
    };
    std::size_t lo = 0, hi = 0;
    std::vector<std::string> commits, dates;
    for (const auto& in : r.inputs) {
      if (in.commit != "-" && std::find(commits.begin(), commits.end(), in.commit) == commits.end())
        commits.push_back(in.commit);
      if (in.date != "-" && std::find(dates.begin(), dates.end(), in.date) == dates.end())
        dates.push_back(in.date);
      if (in.realizations == "-") continue;
      const std::string f = family(in.name);
      auto it = std::find_if(fam.begin(), fam.end(), [&](const auto& p) { return p.first == f; });
      if (it == fam.end()) it = fam.insert(fam.end(), {f, {}});
      if (std::find(it->second.begin(), it->second.end(), in.realizations) == it->second.end())
        it->second.push_back(in.realizations);
      const std::string dash = "–";
      const auto pos = in.realizations.find(dash);
      for (const std::string& part :
           {in.realizations.substr(0, pos),
            pos == std::string::npos ? std::string() : in.realizations.substr(pos + dash.size())}) {
        const auto v = static_cast<std::size_t>(std::strtoul(part.c_str(), nullptr, 10));
        if (v == 0) continue;
        lo = lo == 0 ? v : std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    std::vector<std::string> parts;
    for (const auto& [f, rs] : fam) parts.push_back(f + " " + join(rs, "/"));
    if (hi > 0 && hi < 50)
      o << "**Quick mode** (`make paper`): ensembles of " << join(parts, ", ")
        << " realizations, where the paper averages 50 (`make paper FULL=1`). The physics is the "
           "paper's (N = 30,000, the same parameters); the uncertainties are correspondingly "
           "larger, and single-realization values carry no SE or only a within-run one (see "
           "rule 1).\n\n";
    else if (hi > 0)
      o << "Ensembles: " << join(parts, ", ") << " realizations"
        << (lo >= 50 ? " (the paper's 50: full mode)" : "") << ".\n\n";
    if (!commits.empty())
      o << "Runs made by commit " << join(commits, ", ") << ", dated " << join(dates, ", ")
        << " (each run's summary.json provenance, \"unknown\" where it has none; per run in "
           "Inputs).\n\n";
  }
  o << "Claims: " << r.claims.size() << "; agree " << agree << ", disagree " << disagree
    << ", not measured " << missing << ".\n\n";
  o << "Units: lengths λ1 (initial mean free path), speeds u_rms1, times τ1 = λ1/u_rms1, "
       "temperatures T/T1, E_A = u*²/2; τ_R and τ_clust in local mean free times. Physics "
       "reference: PHYSICS.md (the paper's slips: η1 = 0.012, not 0.12; the activated-energy "
       "fractions assume u_rms = u_p).\n\n";
  o << "## Inputs\n\nRealizations per run, and the commit and date that made it, are read from "
       "each run's summary.json (\"-\": no summary; \"unknown\": no provenance in it).\n\n";
  o << "| run | parameters | realizations | commit | date | found |\n|---|---|---|---|---|---|\n";
  for (const auto& in : r.inputs)
    o << "| " << cell(in.name) << " | " << cell(in.parameters) << " | " << cell(in.realizations)
      << " | " << cell(in.commit) << " | " << cell(in.date) << " | " << cell(in.found) << " |\n";
  o << "\n## Decision rules\n\n"
    << "1. Uncertainties are one standard error (SE) of the mean over n independent realizations "
       "unless the cell says otherwise (particle paths for τ_R; batch means over the late window "
       "for time averages of fewer than 5 realizations, whose samples are serially correlated; "
       "u_p/u* pairs for pooled differences). Where there is no SE (\"no SE\") the point value "
       "alone is compared.\n"
    << "2. A paper range [a, b] (e.g. 5–8%): **agree** if [ours − 2 SE, ours + 2 SE] overlaps "
       "[a, b], else **disagree**.\n"
    << "3. An approximate paper value \"≈ X\" (including values read off the paper's figures), or "
       "a theory curve the paper says the data follow, is the band X (1 ± 10%); a time read off "
       "the paper's figures, t ≈ X, is the band X ± 0.5 τ1; then rule 2. For curves p(V) the band "
       "also covers the curve over V ± 2 SE(V).\n"
    << "4. Numbers the paper quotes from theory are compared with the band of their rounding "
       "(0.005% → [0.0045%, 0.0055%]).\n"
    << "5. An ordering or trend (A < B, \"more at lower ε\"): **agree** if the difference has the "
       "claimed sign and exceeds 2 SE; otherwise **disagree** (the note says whether it is not "
       "significant or reversed). \"Comparable\" / \"same order\": ratio within [1/3, 3] "
       "(rule 2).\n"
    << "6. Events use the detectors of `hardshock analyze`, on the front's samples before it "
       "comes within 2 λ1 of the far wall: pull-back = a drop of the smoothed front distance by "
       "more than 3 noise σ and 2% of its maximum; unstable = late (last third) transverse excess "
       "variance > 4 SE; re-pressurization = a pressure rise along a particle path by more than "
       "3 SE and 5% after its post-shock minimum; stall (4c) = the front's slowest speed relative "
       "to the piston over non-overlapping 1-τ1 windows below a quarter of its late speed by more "
       "than the look-elsewhere threshold of the minimum of that many windows.\n"
    << "7. A claim over several runs agrees only if every measured run agrees (Details list each "
       "run). Missing inputs are named; a claim with nothing measured is \"not measured "
       "(missing: ...)\"; a partly measured claim is judged on what exists and its note says "
       "what is missing.\n\n";
  o << "## Claims\n\n" << claims_table(r) << "\n";
  bool any_open = false;
  for (const auto& c : r.claims) {
    if (c.verdict != Verdict::kDisagree) continue;
    if (!any_open)
      o << "## The disagreements: what the evidence is worth and what would decide them\n\n";
    any_open = true;
    o << "- **" << c.id << "** (" << c.claim << "): ours " << (c.ours.empty() ? "-" : c.ours)
      << " against " << c.paper << ". "
      << (c.to_decide.empty() ? "(No entry in the claim table.)" : c.to_decide) << "\n";
  }
  if (any_open) o << "\n";
  bool any_details = false;
  for (const auto& c : r.claims) {
    if (c.detail_rows.empty()) continue;
    if (!any_details) o << "## Details\n";
    any_details = true;
    o << "\n### " << c.id << ": " << c.claim << "\n\n|";
    for (const auto& h : c.detail_header) o << " " << cell(h) << " |";
    o << "\n|";
    for (std::size_t i = 0; i < c.detail_header.size(); ++i) o << "---|";
    o << "\n";
    for (const auto& row : c.detail_rows) {
      o << "|";
      for (const auto& v : row) o << " " << cell(v) << " |";
      o << "\n";
    }
  }
  o << r.hydro_section;
  return o.str();
}

}  // namespace hardshock::analysis
