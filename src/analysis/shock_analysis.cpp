#include "analysis/shock_analysis.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>

#include "analysis/events.hpp"
#include "analysis/far_wall.hpp"
#include "analysis/relaxation.hpp"
#include "analysis/statistics.hpp"
#include "io/atomic_file.hpp"
#include "io/hdf5.hpp"
#include "io/provenance.hpp"
#include "theory/eos.hpp"
#include "theory/units.hpp"

namespace hardshock::analysis {
namespace fs = std::filesystem;
namespace h5 = io::h5;
using json = nlohmann::ordered_json;

namespace {

// The resolved config of the run whose fields.h5 is analyzed (its root attribute), or "".
std::string analyzed_config(const fs::path& fields) {
  try {
    const auto f = h5::File::open_read(fields);
    return f.has_attr("config") ? f.attr_string("config") : std::string();
  } catch (const std::exception&) {
    return {};
  }
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::vector<double> read_1d(const h5::File& f, const std::string& path, std::size_t n,
                            const fs::path& file, bool required) {
  if (!f.exists(path)) {
    if (required)
      throw InputError(file.string() + " has no dataset " + path +
                       " (not a shock-scenario fields.h5)");
    return {};
  }
  auto a = f.open_dataset(path).read<double>();
  if (n != 0 && a.data.size() != n) {
    if (required)
      throw InputError(file.string() + ": dataset " + path + " has " +
                       std::to_string(a.data.size()) + " values, expected " + std::to_string(n));
    return {};
  }
  return std::move(a.data);
}

XtField read_field(const h5::File& f, const std::string& path, const std::vector<double>& t,
                   const std::vector<double>& x, double x_hi, const fs::path& file, bool required) {
  XtField out{t, x, {}, 0.0, x_hi};
  out.v = read_1d(f, path, t.size() * x.size(), file, required);
  if (out.v.empty()) out.v.assign(t.size() * x.size(), kNaN);
  return out;
}

/// Piston speed and eta1 from the run's config (TOML text in the root attribute).
void read_config(const h5::File& f, const fs::path& file, double& up, double& eta1) {
  up = kNaN;
  eta1 = kNaN;
  if (f.has_attr("config")) {
    try {
      const toml::table tbl = toml::parse(f.attr_string("config"));
      up = tbl["piston"]["speed"].value<double>().value_or(kNaN);
      eta1 = tbl["system"]["packing_fraction"].value<double>().value_or(kNaN);
    } catch (const toml::parse_error& e) {
      throw InputError(file.string() +
                       ": the config attribute is not valid TOML: " + std::string(e.description()));
    }
  }
  if (!std::isfinite(up)) {
    // summary.json next to fields.h5, as written by `hardshock run`.
    const fs::path summary = file.parent_path() / "summary.json";
    if (fs::exists(summary)) {
      try {
        std::ifstream in(summary);
        const auto j = nlohmann::json::parse(in);
        if (j.contains("piston_speed") && j["piston_speed"].is_number())
          up = j["piston_speed"].get<double>();
      } catch (const std::exception&) {
      }
    }
  }
  if (!(std::isfinite(up) && up > 0))
    throw InputError(file.string() +
                     ": no positive piston.speed in its config attribute or summary.json");
}

/// The box length Lx (lambda1) from summary.json next to fields.h5; NaN if it is not there.
double read_lx(const fs::path& file) {
  const fs::path summary = file.parent_path() / "summary.json";
  if (!fs::exists(summary)) return kNaN;
  try {
    std::ifstream in(summary);
    const auto j = nlohmann::json::parse(in);
    if (j.contains("lx") && j["lx"].is_number()) return j["lx"].get<double>();
  } catch (const std::exception&) {
  }
  return kNaN;
}

/// The first n values of v (all of v if it is shorter).
std::vector<double> head(const std::vector<double>& v, std::size_t n) {
  return {v.begin(), v.begin() + static_cast<std::ptrdiff_t>(std::min(n, v.size()))};
}

template <class D>
void set_units(D&& ds, const std::string& units, const std::string& description = "") {
  ds.set_attr("units", units);
  if (!description.empty()) ds.set_attr("description", description);
}

void write(h5::Group& g, const std::string& path, const std::vector<double>& v,
           const std::string& units, const std::string& description = "") {
  set_units(g.create_dataset<double>(path, {v.size()}, v), units, description);
}

void write_scalar(h5::Group& g, const std::string& path, double v, const std::string& units,
                  const std::string& description = "") {
  set_units(g.create_dataset<double>(path, {}, std::vector<double>{v}), units, description);
}

json num(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

}  // namespace

ShockData read_shock_data(const fs::path& file) {
  if (!fs::exists(file))
    throw InputError(
        file.string() +
        " does not exist (expected the output of `hardshock run` with scenario=shock)");
  std::optional<h5::File> fo;
  try {
    fo.emplace(h5::File::open_read(file));
  } catch (const std::exception& e) {
    throw InputError(file.string() + " is not a readable HDF5 file");
  }
  const h5::File& f = *fo;
  ShockData d;
  d.time = read_1d(f, "piston_frame/time", 0, file, true);
  const std::vector<double> x = read_1d(f, "piston_frame/x", 0, file, true);
  if (d.time.size() < 2 || x.size() < 2)
    throw InputError(file.string() + ": needs at least 2 samples and 2 strips (has " +
                     std::to_string(d.time.size()) + " x " + std::to_string(x.size()) + ")");
  for (std::size_t k = 1; k < d.time.size(); ++k)
    if (!(d.time[k] > d.time[k - 1]))
      throw InputError(file.string() + ": piston_frame/time is not increasing");
  for (std::size_t k = 1; k < x.size(); ++k)
    if (!(x[k] > x[k - 1])) throw InputError(file.string() + ": piston_frame/x is not increasing");
  const double x_hi = x.back() + 0.5 * (x[x.size() - 1] - x[x.size() - 2]);
  double up, eta1;
  read_config(f, file, up, eta1);
  FlowField& fl = d.flow;
  fl.piston_speed = up;
  const XtField u = read_field(f, "piston_frame/velocity_x", d.time, x, x_hi, file, true);
  fl.temperature = read_field(f, "piston_frame/temperature", d.time, x, x_hi, file, true);
  fl.density = read_field(f, "piston_frame/density", d.time, x, x_hi, file, true);
  fl.pressure = read_field(f, "piston_frame/pressure", d.time, x, x_hi, file, true);
  fl.pressure_stderr = read_field(f, "piston_frame/pressure_stderr", d.time, x, x_hi, file, false);
  if (!std::isfinite(eta1)) {
    // eta / (rho/rho1) = eta1 wherever the strip holds gas.
    const XtField pf = read_field(f, "piston_frame/packing_fraction", d.time, x, x_hi, file, false);
    std::vector<double> r;
    for (std::size_t i = 0; i < pf.v.size(); ++i)
      if (std::isfinite(pf.v[i]) && fl.density.v[i] > 0) r.push_back(pf.v[i] / fl.density.v[i]);
    if (!r.empty()) {
      std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
      eta1 = r[r.size() / 2];
    }
  }
  if (!(eta1 > 0 && eta1 < 1))
    throw InputError(
        file.string() +
        ": no system.packing_fraction in (0, 1) in the config and no packing_fraction field");
  fl.eta1 = eta1;
  fl.u_rel = u;
  for (double& v : fl.u_rel.v) v -= up;
  // c from the ensemble-mean T and eta = eta1 rho/rho1 (PHYSICS.md, Helfand EOS).
  fl.sound_speed = u;
  for (std::size_t i = 0; i < u.v.size(); ++i) {
    const double rho = fl.density.v[i], T = fl.temperature.v[i];
    fl.sound_speed.v[i] = std::isfinite(rho) && std::isfinite(T) && rho > 0 && eta1 * rho < 1
                              ? theory::sound_speed(eta1 * rho, T * theory::kT1)
                              : kNaN;
  }
  fl.front_time = d.time;
  fl.front = read_1d(f, "shock/front_position", d.time.size(), file, true);
  d.front_stderr = read_1d(f, "shock/front_position_stderr", d.time.size(), file, false);
  if (f.exists("shock/front_position_per_realization")) {
    auto a = f.open_dataset("shock/front_position_per_realization").read<double>();
    if (a.shape.size() == 2 && a.shape[1] == d.time.size()) {
      d.front_per_realization = std::move(a.data);
      d.realizations = a.shape[0];
    }
  }
  if (f.has_attr("realizations")) {
    const auto r = f.attr<std::int64_t>("realizations");
    if (!r.empty() && r[0] > 0 && d.front_per_realization.empty())
      d.realizations = static_cast<std::size_t>(r[0]);
  }
  d.lx = read_lx(file);
  const std::size_t nt = d.time.size();
  if (f.exists("transverse/excess_variance")) {
    d.has_transverse = true;
    d.excess_variance = read_1d(f, "transverse/excess_variance", nt, file, true);
    d.excess_variance_stderr = read_1d(f, "transverse/excess_variance_stderr", nt, file, false);
    d.dominant_wavelength = read_1d(f, "transverse/dominant_wavelength", nt, file, false);
    d.dominant_wavelength_stderr =
        read_1d(f, "transverse/dominant_wavelength_stderr", nt, file, false);
    d.zone_width = read_1d(f, "transverse/zone_width", nt, file, false);
    d.zone_width_stderr = read_1d(f, "transverse/zone_width_stderr", nt, file, false);
    if (f.exists("transverse/excess_variance_per_realization")) {
      auto a = f.open_dataset("transverse/excess_variance_per_realization").read<double>();
      if (a.shape.size() == 2 && a.shape[1] == nt)
        d.excess_variance_per_realization = std::move(a.data);
    }
    if (f.exists("transverse/spectrum")) {
      auto sp = f.open_dataset("transverse/spectrum");
      auto a = sp.read<double>();
      if (a.shape.size() == 2 && a.shape[0] == nt) {
        d.spectrum = std::move(a.data);
        d.modes = a.shape[1];
        if (sp.has_attr("ly")) d.ly = sp.attr<double>("ly").at(0);
      }
    }
  }
  return d;
}

std::vector<double> default_xi(const ShockData& d) {
  const FlowField& f = d.flow;
  double reach = -HUGE_VAL;
  for (std::size_t k = 0; k < f.front.size(); ++k)
    if (std::isfinite(f.front[k]))
      reach = std::max(reach, f.front[k] + f.piston_speed * f.front_time[k]);
  if (!(reach > 0)) return {};
  reach = std::min(reach, f.u_rel.x_hi);
  std::vector<double> xi;
  for (int k = 1; k <= 14; ++k)
    if (10.0 * k < reach) xi.push_back(10.0 * k);
  if (xi.size() < 3) {
    xi.clear();
    for (int k = 1; k <= 5; ++k) xi.push_back(reach * k / 6.0);
  }
  return xi;
}

json analyze_run(const fs::path& dir, const AnalysisOptions& opt) {
  const fs::path fields = dir / "fields.h5";
  if (!fs::is_directory(dir)) throw InputError("run directory " + dir.string() + " does not exist");
  const ShockData d = read_shock_data(fields);
  const FlowField& fl = d.flow;
  const double t0 = d.time.front(), t_end = d.time.back();
  const double duration = t_end - t0;
  double dt_sample = HUGE_VAL;
  for (std::size_t k = 1; k < d.time.size(); ++k)
    dt_sample = std::min(dt_sample, d.time[k] - d.time[k - 1]);
  if (!(opt.interval > 0 && opt.interval < duration))
    throw InputError("--interval = " + fmt(opt.interval) + " is out of range (0, " + fmt(duration) +
                     ") (below the run's duration, tau1)");
  const double step = opt.step > 0 ? opt.step : dt_sample / 4.0;
  std::vector<double> xis = opt.xi.empty() ? default_xi(d) : opt.xi;
  for (double xi : xis)
    if (!(xi > 0 && xi <= fl.u_rel.x_hi))
      throw InputError("--xi value " + fmt(xi) + " is out of range (0, " + fmt(fl.u_rel.x_hi) +
                       "] (the field's x domain, lambda1)");

  // ---------------------------------------------------------------- curves
  std::vector<double> starts;
  for (int k = 1;; ++k) {
    const double ts = t0 + k * opt.interval;
    if (ts >= t_end - 1e-9 * std::max(1.0, std::abs(t_end))) break;  // no room left to integrate
    starts.push_back(ts);
  }
  std::vector<Curve> cplus, cminus;
  std::vector<double> cplus_t0, cminus_t0;
  for (double ts : starts) {
    cplus.push_back(c_plus(fl, ts, step));
    cplus_t0.push_back(ts);
    if (std::isfinite(front_at(fl, ts)) && front_at(fl, ts) > 0) {
      cminus.push_back(c_minus(fl, ts, step));
      cminus_t0.push_back(ts);
    }
  }
  std::vector<ParticlePath> paths;
  for (double xi : xis) paths.push_back(particle_path(fl, xi, step));

  // ---------------------------------------------------------------- relaxation
  // Two windows: the whole tail (peak to the end of the path) and the main decay (peak until T
  // is within 10% of the path's end value); relaxation.hpp.
  std::vector<RelaxationFit> fits, fits_main;
  std::vector<double> tau_valid, tau_main_valid;
  for (const auto& p : paths) {
    fits.push_back(fit_relaxation(p, RelaxationWindow::kWholeTail));
    if (fits.back().ok) tau_valid.push_back(fits.back().tau);
    fits_main.push_back(fit_relaxation(p, RelaxationWindow::kMainDecay));
    if (fits_main.back().ok) tau_main_valid.push_back(fits_main.back().tau);
  }
  const double mean_tau = mean_of(tau_valid), mean_tau_se = stderr_of(tau_valid);
  const double mean_tau_main = mean_of(tau_main_valid),
               mean_tau_main_se = stderr_of(tau_main_valid);

  // ---------------------------------------------------------------- pull-back
  // Smoothing over ~0.25 tau1 (odd, >= 3 samples), independent of --interval.
  constexpr double kSmoothingTime = 0.25;
  std::size_t window = static_cast<std::size_t>(std::lround(kSmoothingTime / dt_sample));
  window = std::max<std::size_t>(3, window | 1);
  // Only the samples before the front comes within kFarWallMargin of the far wall (far_wall.hpp).
  const FrontWindow cut = far_wall_window(d.time, fl.front, fl.piston_speed, d.lx);
  const std::vector<double> front_kept = head(fl.front, cut.end);
  const double thr = pullback_threshold(front_kept, head(d.front_stderr, cut.end), window);
  const Pullback pb = detect_pullback(head(d.time, cut.end), front_kept, window, thr);
  std::vector<double> pr_time, pr_depth, pr_min, pr_present;
  const std::size_t nt = d.time.size();
  for (std::size_t r = 0; r < (d.front_per_realization.empty() ? 0 : d.realizations); ++r) {
    std::vector<double> fr(
        d.front_per_realization.begin() + static_cast<std::ptrdiff_t>(r * nt),
        d.front_per_realization.begin() + static_cast<std::ptrdiff_t>((r + 1) * nt));
    fr.resize(far_wall_window(d.time, fr, fl.piston_speed, d.lx).end);
    const Pullback q =
        detect_pullback(head(d.time, fr.size()), fr, window, pullback_threshold(fr, {}, window));
    pr_present.push_back(q.present ? 1.0 : 0.0);
    pr_time.push_back(q.present ? q.time : kNaN);
    pr_depth.push_back(q.present ? q.depth : kNaN);
    pr_min.push_back(q.present ? q.min_distance : kNaN);
  }
  double pb_time_se = stderr_of(pr_time), pb_depth_se = stderr_of(pr_depth),
         pb_min_se = stderr_of(pr_min);
  std::string pb_err_method = "realizations";
  if (!std::isfinite(pb_depth_se) && pb.present && !d.front_stderr.empty()) {
    // Field standard errors at the two ends, reduced by the smoothing window.
    const double a = interpolate_series(d.time, d.front_stderr, pb.max_time),
                 b = interpolate_series(d.time, d.front_stderr, pb.time);
    pb_depth_se = std::sqrt((a * a + b * b) / static_cast<double>(window));
    pb_min_se = b / std::sqrt(static_cast<double>(window));
    pb_err_method = "front_stderr";
  }

  // ---------------------------------------------------------------- re-pressurization
  std::vector<Repressurization> reps;
  for (const auto& p : paths) {
    if (!std::isfinite(p.shock_time)) {
      reps.push_back({});
      continue;
    }
    reps.push_back(
        detect_repressurization(p.curve.t, p.pressure, p.pressure_stderr, p.shock_index));
  }

  // ---------------------------------------------------------------- instability
  InstabilityVerdict iv;
  double late_wavelength = kNaN, late_zone = kNaN, ev_floor = kNaN;
  if (d.has_transverse) {
    iv = instability_verdict(d.time, d.excess_variance, d.excess_variance_per_realization,
                             d.realizations);
    if (d.modes > 0 && std::isfinite(d.ly)) {
      std::vector<double> late(d.modes, 0.0);
      double n = 0;
      for (std::size_t k = 0; k < nt; ++k) {
        if (d.time[k] < iv.window_start - 1e-12) continue;
        for (std::size_t m = 0; m < d.modes; ++m) late[m] += d.spectrum[k * d.modes + m];
        n += 1;
      }
      const std::size_t km = n > 0 ? peak_mode(late) : 0;
      double total = 0;
      for (double v : late) total += v;
      if (km > 0 && total > 0) late_wavelength = d.ly / static_cast<double>(km);
    }
    // The late floor a planar uniform zone would show (events.hpp), and the excess above it.
    if (std::isfinite(d.ly) && nt >= 2) {
      const double w = fl.density.x.size() >= 2 ? fl.density.x[1] - fl.density.x[0] : kNaN;
      const double d1 = theory::diameter_over_lambda(fl.eta1);
      const double n1 = 4.0 * fl.eta1 / (std::numbers::pi * d1 * d1);
      const std::vector<double> floor =
          excess_variance_floor(fl.density, fl.front, fl.eta1, n1 * w * d.ly);
      std::vector<double> late_floor;
      for (std::size_t k = 0; k < nt && k < floor.size(); ++k)
        if (d.time[k] >= iv.window_start - 1e-12) late_floor.push_back(floor[k]);
      ev_floor = mean_of(late_floor);
    }
    std::vector<double> zl;
    for (std::size_t k = 0; k < nt && k < d.zone_width.size(); ++k)
      if (d.time[k] >= iv.window_start - 1e-12) zl.push_back(d.zone_width[k]);
    late_zone = mean_of(zl);
  }

  // ---------------------------------------------------------------- analysis.h5
  const std::string xunit = "lambda1 from the piston face (piston frame)";
  {
    io::AtomicFile af(dir / "analysis.h5");
    {
      auto f = h5::File::create(af.temp_path());
      io::set_provenance_attrs(f, analyzed_config(fields));
      f.set_attr(
          "description",
          "hardshock analyze: particle paths, characteristics, relaxation times, shock pull-back, "
          "re-pressurization and instability verdict of a shock run, in the piston frame "
          "(x = distance from the piston face, lambda1; t = time since the piston started, tau1)");
      f.set_attr("source", fields.string());
      f.set_attr("piston_speed", fl.piston_speed);
      f.set_attr("eta1", fl.eta1);
      f.set_attr("interval", opt.interval);
      f.set_attr("step", step);
      f.set_attr("realizations", static_cast<std::int64_t>(d.realizations));
      f.set_attr(
          "sound_speed",
          "c^2 = T Z [1 + Z + 2 eta/(1 - eta)], Z = 1/(1 - eta)^2, from the ensemble-mean T and "
          "eta = eta1 rho/rho1");
      auto write_curves = [&](const std::string& base, const std::vector<Curve>& cs,
                              const std::vector<double>& ts, const char* law) {
        auto g = f.create_group(base);
        g.set_attr("description", law);
        g.set_attr("count", static_cast<std::int64_t>(cs.size()));
        for (std::size_t k = 0; k < cs.size(); ++k) {
          auto gk = g.create_group(std::to_string(k));
          gk.set_attr("start_time", ts[k]);
          gk.set_attr("end", to_string(cs[k].end));
          write(gk, "t", cs[k].t, "tau1");
          write(gk, "x", cs[k].x, xunit);
        }
      };
      write_curves(
          "characteristics/c_plus", cplus, cplus_t0,
          "C+: dx/dt = u - u_p + c from the piston face at start_time; ends at the shock front");
      write_curves(
          "characteristics/c_minus", cminus, cminus_t0,
          "C-: dx/dt = u - u_p - c from the shock front at start_time; ends at the piston face");
      {
        auto g = f.create_group("particle_paths");
        g.set_attr(
            "description",
            "P: x = xi - u_p t ahead of the shock, then dx/dt = u - u_p; held at x >= 0 (piston "
            "face); "
            "local_time t' = int dt tau1/tau, tau1/tau = (rho/rho1) (b2(eta)/b2(eta1)) sqrt(T/T1)");
        g.set_attr("count", static_cast<std::int64_t>(paths.size()));
        for (std::size_t k = 0; k < paths.size(); ++k) {
          const auto& p = paths[k];
          auto gk = g.create_group(std::to_string(k));
          gk.set_attr("xi", p.xi);
          gk.set_attr("shock_time", p.shock_time);
          gk.set_attr("end", to_string(p.curve.end));
          write(gk, "t", p.curve.t, "tau1");
          write(gk, "x", p.curve.x, xunit);
          write(gk, "temperature", p.temperature, "T/T1");
          write(gk, "pressure", p.pressure, "p/p1");
          write(gk, "pressure_stderr", p.pressure_stderr, "p/p1");
          write(gk, "density", p.density, "rho/rho1");
          write(gk, "local_time", p.local_time, "local mean free times (t' = int dt/tau_local)");
        }
      }
      {
        auto g = f.create_group("relaxation");
        g.set_attr("description",
                   "T/T1 = amplitude exp(-(t' - t'_peak)/tau_r) + offset fitted from the "
                   "temperature peak after "
                   "the shock to the end of each path (t' local time); log-grid + golden-section "
                   "search on tau_r, "
                   "linear least squares for amplitude and offset; valid = decaying (amplitude > "
                   "0) with tau_r "
                   "inside the search range");
        std::vector<double> xi, tau, amp, off, rms, r2, pt, ptemp, npts, valid;
        for (std::size_t k = 0; k < paths.size(); ++k) {
          const auto& q = fits[k];
          xi.push_back(paths[k].xi);
          tau.push_back(q.ok ? q.tau : kNaN);
          amp.push_back(q.ok ? q.amplitude : kNaN);
          off.push_back(q.ok ? q.offset : kNaN);
          rms.push_back(q.ok ? q.rms_residual : kNaN);
          r2.push_back(q.ok ? q.r_squared : kNaN);
          pt.push_back(q.peak_time);
          ptemp.push_back(q.peak_temperature);
          npts.push_back(static_cast<double>(q.points));
          valid.push_back(q.ok ? 1.0 : 0.0);
        }
        write(g, "xi", xi, "lambda1 (lab, from the initial piston position)");
        write(g, "tau_r", tau, "local mean free times (tau_R/tau)");
        write(g, "amplitude", amp, "T/T1");
        write(g, "offset", off, "T/T1");
        write(g, "rms_residual", rms, "T/T1");
        write(g, "r_squared", r2, "-");
        write(g, "peak_time", pt, "tau1");
        write(g, "peak_temperature", ptemp, "T/T1");
        write(g, "fit_points", npts, "path points");
        write(g, "valid", valid, "0/1");
        write_scalar(g, "mean_tau_r", mean_tau, "local mean free times",
                     "mean of tau_r over the valid fits");
        write_scalar(g, "mean_tau_r_stderr", mean_tau_se, "local mean free times",
                     "sd/sqrt(n) over the valid fits");
        write_scalar(g, "valid_fits", static_cast<double>(tau_valid.size()), "paths");
        std::vector<double> tau_m, end_m, valid_m;
        for (const auto& q : fits_main) {
          tau_m.push_back(q.ok ? q.tau : kNaN);
          end_m.push_back(q.end_time);
          valid_m.push_back(q.ok ? 1.0 : 0.0);
        }
        write(g, "main_decay/tau_r", tau_m, "local mean free times (tau_R/tau)",
              "the same fit from the peak until T is within 10% of the path's end value (the "
              "mean of its last 5 samples)");
        write(g, "main_decay/end_time", end_m, "tau1", "the last sample fitted");
        write(g, "main_decay/valid", valid_m, "0/1");
        write_scalar(g, "main_decay/mean_tau_r", mean_tau_main, "local mean free times");
        write_scalar(g, "main_decay/mean_tau_r_stderr", mean_tau_main_se, "local mean free times");
        write_scalar(g, "main_decay/valid_fits", static_cast<double>(tau_main_valid.size()),
                     "paths");
      }
      {
        auto g = f.create_group("pullback");
        g.set_attr("description",
                   "front distance from the piston (shock/front_position), up to "
                   "`far_wall_cut_time`, smoothed over "
                   "`smoothing_window`; the "
                   "first running maximum followed by a drop larger than `threshold` (3 noise "
                   "sigma of the "
                   "smoothed curve, at least 2% of its maximum) is the initial maximum, the "
                   "deepest point before "
                   "the curve climbs above it again the pull-back minimum; errors: the same "
                   "detector on each "
                   "realization's front, sd/sqrt(n)");
        g.set_attr("error_method", pb_err_method);
        write_scalar(g, "present", pb.present ? 1.0 : 0.0, "0/1");
        write_scalar(g, "time", pb.present ? pb.time : kNaN, "tau1",
                     "time of the pull-back minimum");
        write_scalar(g, "time_stderr", pb.present ? pb_time_se : kNaN, "tau1");
        write_scalar(g, "depth", pb.present ? pb.depth : kNaN, "lambda1", "max before - min");
        write_scalar(g, "depth_stderr", pb.present ? pb_depth_se : kNaN, "lambda1");
        write_scalar(g, "min_distance", pb.present ? pb.min_distance : kNaN,
                     "lambda1 from the piston face");
        write_scalar(g, "min_distance_stderr", pb.present ? pb_min_se : kNaN, "lambda1");
        write_scalar(g, "max_time", pb.present ? pb.max_time : kNaN, "tau1",
                     "time of the initial maximum");
        write_scalar(g, "max_distance", pb.present ? pb.max_distance : kNaN,
                     "lambda1 from the piston face");
        write_scalar(g, "recovered", pb.present && pb.recovered ? 1.0 : 0.0, "0/1",
                     "the front moved away from the piston again (by more than threshold) after "
                     "the minimum");
        write_scalar(g, "largest_drop", pb.depth, "lambda1",
                     "largest drop found (also when not significant)");
        write_scalar(g, "threshold", pb.threshold, "lambda1");
        write_scalar(g, "smoothing_window", static_cast<double>(window) * dt_sample, "tau1");
        write_scalar(g, "far_wall_cut_time", cut.reached ? d.time[cut.end] : kNaN, "tau1",
                     "samples from this time on are not used: the front is within 2 lambda1 of "
                     "the far wall (NaN: never)");
        write(g, "per_realization/present", pr_present, "0/1");
        write(g, "per_realization/time", pr_time, "tau1");
        write(g, "per_realization/depth", pr_depth, "lambda1");
        write(g, "per_realization/min_distance", pr_min, "lambda1 from the piston face");
      }
      {
        auto g = f.create_group("repressurization");
        g.set_attr("description",
                   "along each particle path after the shock: follow the pressure peak until p "
                   "falls, the running "
                   "minimum until p rises again by more than 3 combined standard errors of the "
                   "field and 5% of the "
                   "minimum (time), then the following maximum (amplitude = max - min)");
        std::vector<double> xi, present, time, amp, mt, mp;
        for (std::size_t k = 0; k < paths.size(); ++k) {
          xi.push_back(paths[k].xi);
          present.push_back(reps[k].present ? 1.0 : 0.0);
          time.push_back(reps[k].time);
          amp.push_back(reps[k].amplitude);
          mt.push_back(reps[k].min_time);
          mp.push_back(reps[k].min_pressure);
        }
        write(g, "xi", xi, "lambda1 (lab, from the initial piston position)");
        write(g, "present", present, "0/1");
        write(g, "time", time, "tau1");
        write(g, "amplitude", amp, "p/p1");
        write(g, "min_time", mt, "tau1");
        write(g, "min_pressure", mp, "p/p1");
      }
      if (d.has_transverse) {
        auto g = f.create_group("instability");
        g.set_attr("rule", kInstabilityRule);
        g.set_attr("stderr_method", iv.stderr_method);
        const std::string evu = "relative density variance along y minus Poisson 1/mean";
        write(g, "time", d.time, "tau1");
        write(g, "excess_variance", d.excess_variance, evu);
        if (!d.excess_variance_stderr.empty())
          write(g, "excess_variance_stderr", d.excess_variance_stderr, evu);
        if (!d.excess_variance_per_realization.empty())
          set_units(g.create_dataset<double>("excess_variance_per_realization",
                                             {d.excess_variance_per_realization.size() / nt, nt},
                                             d.excess_variance_per_realization),
                    evu);
        if (!d.dominant_wavelength.empty())
          write(g, "dominant_wavelength", d.dominant_wavelength, "lambda1");
        if (!d.dominant_wavelength_stderr.empty())
          write(g, "dominant_wavelength_stderr", d.dominant_wavelength_stderr, "lambda1");
        if (!d.zone_width.empty()) write(g, "zone_width", d.zone_width, "lambda1");
        if (!d.zone_width_stderr.empty())
          write(g, "zone_width_stderr", d.zone_width_stderr, "lambda1");
        if (d.modes > 0) {
          auto sp = g.create_dataset<double>("spectrum", {nt, d.modes}, d.spectrum);
          set_units(sp, "mean |DFT_y(delta rho / rho)|^2 per mode k = 1..modes; wavelength Ly/k");
          sp.set_attr("ly", d.ly);
        }
        write_scalar(g, "late_window_start", iv.window_start, "tau1");
        write_scalar(g, "late_excess_variance", iv.late_excess_variance, evu);
        write_scalar(g, "late_excess_variance_stderr", iv.late_excess_variance_stderr, evu);
        write_scalar(g, "unstable", iv.unstable ? 1.0 : 0.0, "0/1", kInstabilityRule);
        write_scalar(g, "late_dominant_wavelength", late_wavelength, "lambda1",
                     "Ly / k* at the peak of the spectrum averaged over the late window");
        write_scalar(g, "late_zone_width", late_zone, "lambda1");
      }
      f.close();
    }
    af.commit();
  }

  // ---------------------------------------------------------------- summary
  std::size_t rep_count = 0;
  double rep_time = kNaN, rep_xi = kNaN, rep_amp = kNaN;
  for (std::size_t k = 0; k < paths.size(); ++k)
    if (reps[k].present) {
      if (rep_count == 0 || paths[k].xi < rep_xi) {
        rep_xi = paths[k].xi;
        rep_time = reps[k].time;
        rep_amp = reps[k].amplitude;
      }
      ++rep_count;
    }
  json s;
  s["analysis"] = (dir / "analysis.h5").string();
  s["piston_speed"] = fl.piston_speed;
  s["realizations"] = d.realizations;
  s["paths"] = paths.size();
  s["valid_fits"] = tau_valid.size();
  s["mean_tau_r"] = num(mean_tau);
  s["mean_tau_r_stderr"] = num(mean_tau_se);
  s["valid_fits_main_decay"] = tau_main_valid.size();
  s["mean_tau_r_main_decay"] = num(mean_tau_main);
  s["mean_tau_r_main_decay_stderr"] = num(mean_tau_main_se);
  s["pullback_present"] = pb.present;
  s["pullback_time"] = num(pb.present ? pb.time : kNaN);
  s["pullback_time_stderr"] = num(pb.present ? pb_time_se : kNaN);
  s["pullback_depth"] = num(pb.present ? pb.depth : kNaN);
  s["pullback_depth_stderr"] = num(pb.present ? pb_depth_se : kNaN);
  s["pullback_recovered"] = pb.present && pb.recovered;
  s["pullback_largest_drop"] = num(pb.depth);
  s["pullback_threshold"] = num(pb.threshold);
  s["front_reached_far_wall"] = cut.reached;
  s["far_wall_cut_time"] = num(cut.reached ? d.time[cut.end] : kNaN);
  s["repressurization_paths"] = rep_count;
  s["repressurization_xi"] = num(rep_xi);
  s["repressurization_time"] = num(rep_time);
  s["repressurization_amplitude"] = num(rep_amp);
  s["late_excess_variance"] = num(iv.late_excess_variance);
  s["late_excess_variance_stderr"] = num(iv.late_excess_variance_stderr);
  s["unstable"] = iv.unstable;
  // The same against the floor a planar uniform zone would show (excess_variance_floor).
  const double above = iv.late_excess_variance - ev_floor;
  s["late_excess_variance_floor"] = num(ev_floor);
  s["late_excess_variance_above_floor"] = num(above);
  s["unstable_above_floor"] = std::isfinite(above) &&
                              std::isfinite(iv.late_excess_variance_stderr) &&
                              above > 4.0 * iv.late_excess_variance_stderr;
  // What made it: this build, and the hash of the analyzed run's config (no date: analyzing
  // the same run twice gives the same file).
  nlohmann::json prov = io::provenance_json(analyzed_config(fields));
  prov.erase("date");
  s["provenance"] = json::parse(prov.dump());
  io::write_text_atomic(dir / "analysis.json", s.dump(2) + "\n");
  return s;
}

}  // namespace hardshock::analysis
