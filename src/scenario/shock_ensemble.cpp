#include "scenario/shock_ensemble.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "analysis/far_wall.hpp"
#include "io/h5md.hpp"
#include "io/hdf5.hpp"
#include "io/provenance.hpp"
#include "observe/registry.hpp"
#include "physics/initial_state.hpp"
#include "scenario/ensemble.hpp"
#include "scenario/setup.hpp"
#include "scenario/summary_stats.hpp"
#include "stats/line_fit.hpp"
#include "stats/mean_stderr.hpp"

namespace hardshock {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The per-realization series of the mergeable state (fields.h5 ensemble_state/NAME,
// [realization][sample]; the spectrum [realization][sample * modes]).
struct SeriesEntry {
  const char* name;
  const char* units;
  std::vector<std::vector<double>> ShockEnsemble::*rows;
};
const SeriesEntry kSeries[] = {
    {"front_position", "lambda1 from the piston face", &ShockEnsemble::fronts},
    {"peak_temperature", "T/T1", &ShockEnsemble::peaks},
    {"piston_temperature", "T/T1", &ShockEnsemble::pistons},
    {"excess_variance", "1 (relative density variance)", &ShockEnsemble::tvar},
    {"dominant_wavelength", "lambda1", &ShockEnsemble::twave},
    {"zone_width", "lambda1", &ShockEnsemble::tzone},
    {"spectrum", "1 (relative density variance per mode)", &ShockEnsemble::spectra},
};

// Units of the per-realization scalars (summary.json keys) as stored in ensemble_state.
std::string scalar_units(const std::string& key) {
  if (key == "shock_speed") return "u_rms1";
  if (key == "end_time") return "tau1";
  if (key == "energy_dissipated" || key == "piston_work") return "u_rms1^2 (unit mass)";
  if (key == "piston_kinetic_energy_over_activation") return "1 (T over E_A = u*^2/2)";
  if (key == "density_ratio_piston" || key == "post_shock_density_ratio") return "rho/rho1";
  if (key == "post_shock_temperature_ratio") return "T/T1";
  if (key == "collisions" || key == "activated_collisions" || key == "overlap_problems")
    return "1 (count)";
  return "1";
}

std::vector<double> flatten(const std::vector<std::vector<double>>& rows) {
  std::vector<double> flat;
  for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
  return flat;
}

// The mergeable state: per-realization series and scalars, and the exact field sums.
void save_state(io::h5::File& f, const ShockEnsemble& e) {
  // gzip level 1: these are 100 arrays of [sample][strip] words (780 MB raw for a sweep point's
  // 2801 samples), which level 4 compressed 2% smaller in 30% more time, all of it serial.
  const io::h5::DatasetOptions z{.extendable = false, .gzip_level = 1, .chunk = {}};
  const std::size_t R = e.index.size();
  f.create_dataset<std::int64_t>("ensemble_state/index", {R}, e.index)
      .set_attr("units", "1 (realization index)");
  for (const SeriesEntry& series : kSeries) {
    const auto& rows = e.*series.rows;
    const std::size_t cols = rows.empty() ? 0 : rows.front().size();
    f.create_dataset<double>(std::string("ensemble_state/") + series.name, {R, cols}, flatten(rows),
                             z)
        .set_attr("units", series.units);
  }
  if (!e.scalars.empty())
    for (const auto& [key, _] : e.scalars.front()) {
      // Wall-clock scalars (summary_stats.hpp) stay out of the HDF5 files, which would make
      // identical runs differ: summary.json keeps them per realization.
      if (is_wall_clock(key)) continue;
      std::vector<double> col;
      for (const auto& s : e.scalars) col.push_back(s.at(key));
      f.create_dataset<double>("ensemble_state/scalars/" + key, {R}, col)
          .set_attr("units", scalar_units(key));
    }
  for (int frame = 0; frame < 2; ++frame) {
    const StripFields& sf = frame ? e.lab : e.piston;
    const std::string g = std::string("ensemble_state/") + (frame ? "lab_frame/" : "piston_frame/");
    const std::size_t shape0 = sf.samples(), shape1 = sf.strips();
    for (std::size_t fi = 0; fi < kStripFieldNames.size(); ++fi) {
      const auto r = sf.raw(fi);
      const std::string b = g + kStripFieldNames[fi] + "/";
      // Exact fixed-point sums (observe/exact_sum.hpp): 128-bit words of sum * 2^60.
      const std::string u = "fixed point, 2^-60 " + kStripFieldUnits[fi];
      const std::string u2 = "fixed point, 2^-60 (" + kStripFieldUnits[fi] + ")^2";
      f.create_dataset<std::int64_t>(b + "sum_hi", {shape0, shape1}, r.sum_hi, z)
          .set_attr("units", u + ", high word");
      f.create_dataset<std::uint64_t>(b + "sum_lo", {shape0, shape1}, r.sum_lo, z)
          .set_attr("units", u + ", low word");
      f.create_dataset<std::int64_t>(b + "sum2_hi", {shape0, shape1}, r.sum2_hi, z)
          .set_attr("units", u2 + ", high word");
      f.create_dataset<std::uint64_t>(b + "sum2_lo", {shape0, shape1}, r.sum2_lo, z)
          .set_attr("units", u2 + ", low word");
      f.create_dataset<std::int64_t>(b + "n", {shape0, shape1}, r.n, z)
          .set_attr("units", "1 (realizations with this strip defined)");
    }
  }
}

}  // namespace

/// The samples a shock speed is fitted over: the last third of those taken before the front
/// comes within 2 lambda1 of the far wall (after that it reflects and the fit would mix two
/// waves). Samples never taken (a run halted early by run.stop_front_fraction) are NaN and do
/// not count. Marks the later samples NaN in `lab`; returns the first sample of the fit.
std::size_t fit_window(std::vector<double>& lab, double lx, bool& reached) {
  const analysis::FrontWindow w = analysis::far_wall_window(lab, lx);
  reached = w.reached;
  for (std::size_t k = w.end; k < lab.size(); ++k) lab[k] = kNaN;
  return 2 * w.end / 3;
}

ShockSetup ShockSetup::from(const Config& cfg) {
  const SystemGeometry g = geometry_from(cfg);
  ShockSetup s{};
  s.up = cfg.real("piston.speed");
  const double disp = cfg.real("run.piston_displacement");
  s.duration = disp > 0 ? disp / s.up : cfg.real("run.duration");
  s.dt = cfg.real("sampling.interval");
  s.strip_width = cfg.real("sampling.strip_width");
  s.grid_cell = cfg.real("sampling.grid_cell");
  s.ustar = cfg.real("collision.threshold");
  s.samples = static_cast<std::size_t>(std::floor(s.duration / s.dt + 1e-9)) + 1;
  s.ref = ReferenceState{g.number_density, g.packing_fraction, 0.5, g.ly};
  s.lx = g.lx;
  s.ly = g.ly;
  s.diameter = g.diameter;
  s.n = g.n;
  s.t_thermalize = cfg.real("run.thermalize");
  s.periodic_x = cfg.string("boundary.x") == "periodic";
  s.periodic_y = cfg.string("boundary.y") == "periodic";
  return s;
}

ObservableSetup ShockSetup::observable_setup(std::int64_t realization) const {
  return ObservableSetup{.n = n,
                         .lx = lx,
                         .ly = ly,
                         .periodic_x = periodic_x,
                         .periodic_y = periodic_y,
                         .diameter = diameter,
                         .number_density = ref.number_density,
                         .packing_fraction = ref.packing_fraction,
                         .t_start = t_thermalize,
                         .duration = duration,
                         .interval = dt,
                         .realization = realization};
}

std::vector<std::unique_ptr<Observable>> make_shock_observables(const Config& cfg,
                                                                const ShockSetup& s,
                                                                std::int64_t realization) {
  return make_observables(cfg, "shock", s.observable_setup(realization));
}

void ShockEnsemble::fold(ShockRealization&& r) {
  const ShockSetup& s = setup;
  if (piston.samples() == 0) {
    piston = StripFields(r.strips.samples, r.strips.strips);
    lab = StripFields(r.strips.samples, r.strips.strips);
    times = r.strips.time;
  }
  piston.add(r.strips, s.ref, s.strip_width, true);
  lab.add(r.strips, s.ref, s.strip_width, false);
  index.push_back(r.index);
  fronts.push_back(std::move(r.front));
  peaks.push_back(std::move(r.peak_t));
  pistons.push_back(std::move(r.piston_t));
  tvar.push_back(std::move(r.transverse.excess_variance));
  twave.push_back(std::move(r.transverse.dominant_wavelength));
  tzone.push_back(std::move(r.transverse.zone_width));
  spectra.push_back(std::move(r.transverse.spectrum));
  modes = r.transverse.modes;
  scalars.push_back(std::move(r.scalars));
  // The first realization's observables become the ensemble's; later ones merge into them.
  if (observables.empty())
    observables = std::move(r.observables);
  else
    for (std::size_t q = 0; q < observables.size(); ++q) observables[q]->merge(*r.observables[q]);
  r.observables.clear();
  r.strips = {};
  r.transverse = {};
  if (!r.frames.empty() || !r.grids.empty()) kept.push_back(std::move(r));
}

void ShockEnsemble::merge(ShockEnsemble&& o) {
  if (o.index.empty()) return;
  if (index.empty()) {
    *this = std::move(o);
    return;
  }
  if (observables.size() != o.observables.size())
    throw std::runtime_error("merge: parts with different observables");
  for (std::size_t q = 0; q < observables.size(); ++q) observables[q]->merge(*o.observables[q]);
  piston.merge(o.piston);
  lab.merge(o.lab);
  piston.set_realizations(index.size() + o.index.size());
  lab.set_realizations(index.size() + o.index.size());
  // Every per-realization list in realization-index order.
  const std::vector<std::size_t> order = merge_index(index, o.index);
  for (const SeriesEntry& series : kSeries)
    merge_in_order(this->*series.rows, std::move(o.*series.rows), order);
  merge_in_order(scalars, std::move(o.scalars), order);
  for (auto& r : o.kept) kept.push_back(std::move(r));
  std::stable_sort(
      kept.begin(), kept.end(),
      [](const ShockRealization& a, const ShockRealization& b) { return a.index < b.index; });
}

nlohmann::json write_shock_outputs(const Config& cfg, const ShockEnsemble& e, io::OutputDir& dir) {
  const ShockSetup st = ShockSetup::from(cfg);
  const SystemGeometry g = geometry_from(cfg);
  const std::size_t samples = st.samples;
  const double w = st.strip_width, up = st.up, duration = st.duration, gcell = st.grid_cell;
  const auto& fronts = e.fronts;
  const auto& peaks = e.peaks;
  const auto& pistons = e.pistons;
  const auto& tvar = e.tvar;
  const auto& twave = e.twave;
  const auto& tzone = e.tzone;
  const auto& scalars = e.scalars;
  const auto& kept = e.kept;
  const auto& times = e.times;
  const StripFields& piston_fields = e.piston;
  const StripFields& lab_fields = e.lab;
  const std::size_t tmodes = e.modes;
  (void)gcell;

  // ------------------------------------------------------------------ fields.h5
  const std::size_t R = fronts.size(), S = piston_fields.strips();
  std::vector<double> tspec(samples * tmodes, 0.0);
  for (const auto& sp : e.spectra)
    for (std::size_t q = 0; q < tspec.size() && q < sp.size(); ++q) tspec[q] += sp[q];
  auto stats = [&](const std::vector<std::vector<double>>& per, std::vector<double>& mean,
                   std::vector<double>& se) {
    mean.assign(samples, kNaN);
    se.assign(samples, kNaN);
    for (std::size_t k = 0; k < samples; ++k) {
      double s = 0, s2 = 0, n = 0;
      for (const auto& v : per)
        if (std::isfinite(v[k])) {
          s += v[k];
          s2 += v[k] * v[k];
          n += 1;
        }
      if (n > 0) mean[k] = s / n;
      if (n > 1) se[k] = stats::stderr_from_sums(n, s, s2);
    }
  };
  {
    io::AtomicFile af(dir.file("fields.h5"));
    {
      auto f = io::h5::File::create(af.temp_path());
      f.set_attr("config", cfg.to_toml(false));
      io::set_provenance_attrs(f, cfg.to_toml(false));
      f.set_attr("description", "hardshock ensemble strip fields; arrays are [time][x]");
      f.set_attr("realizations", static_cast<std::int64_t>(R));
      auto write_frame = [&](const std::string& grp, const StripFields& fields, const char* xdesc) {
        const auto [tds, xds] = write_strip_axes(f, grp, times, w, S, xdesc);
        const auto& units = kStripFieldUnits;
        for (std::size_t fi = 0; fi < kStripFieldNames.size(); ++fi) {
          for (int e = 0; e < 2; ++e) {
            const std::string name = grp + "/" + kStripFieldNames[fi] + (e ? "_stderr" : "");
            auto ds = f.create_dataset<double>(name, {samples, S},
                                               e ? fields.stderr_of(fi) : fields.mean(fi),
                                               io::h5::DatasetOptions{false, 4, {}});
            ds.set_attr("units", units[fi]);
            ds.attach_scale(tds, 0);
            ds.attach_scale(xds, 1);
          }
        }
      };
      write_frame("piston_frame", piston_fields, "strip centre, distance from the piston face");
      write_frame("lab_frame", lab_fields, "strip centre, lab x");
      // Root-level aliases of the piston-frame fields, the paper's default view.
      for (const auto& name : {"density", "temperature", "pressure", "velocity_x", "velocity_y",
                               "packing_fraction", "sound_speed"}) {
        auto ds = f.create_dataset<double>(
            name, {samples, S},
            piston_fields.mean(static_cast<std::size_t>(
                std::find(kStripFieldNames.begin(), kStripFieldNames.end(), name) -
                kStripFieldNames.begin())),
            io::h5::DatasetOptions{false, 4, {}});
        ds.set_attr("units", std::string("see piston_frame/") + name);
        ds.attach_scale(f.open_dataset("piston_frame/time"), 0);
        ds.attach_scale(f.open_dataset("piston_frame/x"), 1);
      }
      std::vector<double> m, se;
      auto write_series = [&](const std::string& name, const std::vector<std::vector<double>>& per,
                              const char* u) {
        stats(per, m, se);
        auto ds = f.create_dataset<double>("shock/" + name, {samples}, m);
        ds.set_attr("units", u);
        ds.attach_scale(f.open_dataset("piston_frame/time"), 0);
        f.create_dataset<double>("shock/" + name + "_stderr", {samples}, se).set_attr("units", u);
        std::vector<double> flat;
        for (const auto& v : per) flat.insert(flat.end(), v.begin(), v.end());
        f.create_dataset<double>("shock/" + name + "_per_realization", {R, samples}, flat)
            .set_attr("units", u);
      };
      write_series("front_position", fronts, "lambda1 from the piston face");
      write_series("peak_temperature", peaks, "T/T1");
      write_series("piston_temperature", pistons, "T/T1");
      auto write_transverse = [&](const std::string& name,
                                  const std::vector<std::vector<double>>& per, const char* u) {
        stats(per, m, se);
        auto ds = f.create_dataset<double>("transverse/" + name, {samples}, m);
        ds.set_attr("units", u);
        ds.attach_scale(f.open_dataset("piston_frame/time"), 0);
        f.create_dataset<double>("transverse/" + name + "_stderr", {samples}, se)
            .set_attr("units", u);
        std::vector<double> flat;
        for (const auto& v : per) flat.insert(flat.end(), v.begin(), v.end());
        f.create_dataset<double>("transverse/" + name + "_per_realization", {R, samples}, flat)
            .set_attr("units", u);
      };
      write_transverse(
          "excess_variance", tvar,
          "relative density variance along y minus the uniform hard-disk fluid level S0(eta)/mean");
      write_transverse("dominant_wavelength", twave, "lambda1");
      write_transverse("zone_width", tzone, "lambda1");
      for (auto& v : tspec) v /= static_cast<double>(std::max<std::size_t>(1, R));
      auto sp = f.create_dataset<double>("transverse/spectrum", {samples, tmodes}, tspec);
      sp.set_attr("units",
                  "mean |DFT_y(delta rho / rho)|^2 per mode k = 1..modes; wavelength Ly/k");
      sp.set_attr("ly", g.ly);
      std::vector<double> pp(samples);
      for (std::size_t k = 0; k < samples; ++k) pp[k] = up * times[k];
      f.create_dataset<double>("shock/piston_position", {samples}, pp)
          .set_attr("units", "lambda1 (lab)");
      // 2D coarse-grained grids of the first realizations.
      for (std::size_t q = 0; q < kept.size(); ++q)
        for (std::size_t gi = 0; gi < kept[q].grids.size(); ++gi) {
          const ShockGrid& gr = kept[q].grids[gi];
          const std::string base =
              "grid/realization_" + std::to_string(kept[q].index) + "/" + std::to_string(gi);
          f.create_dataset<double>(base + "/density", {gr.ny, gr.nx}, gr.density)
              .set_attr("units", "rho/rho1");
          f.create_dataset<double>(base + "/velocity_x", {gr.ny, gr.nx}, gr.ux)
              .set_attr("units", "u_rms1");
          f.create_dataset<double>(base + "/velocity_y", {gr.ny, gr.nx}, gr.uy)
              .set_attr("units", "u_rms1");
          auto grp = f.open_group(base);
          grp.set_attr("time", gr.time);
          grp.set_attr("cell", gcell);
        }
      save_state(f, e);
      for (const auto& o : e.observables) {  // each observable's own group
        auto grp = f.create_group(o->name());
        o->write(grp);
      }
      f.close();
    }
    af.commit();
  }
  // ------------------------------------------------------------------ snapshots.h5 (H5MD)
  {
    io::H5mdWriter h5(dir.file("snapshots.h5"), io::H5mdOptions{.author = "hardshock",
                                                                .gzip_level = 4,
                                                                .diameter = g.diameter,
                                                                .config_toml = cfg.to_toml(false),
                                                                .observable_unit = "lambda1"});
    for (std::size_t q = 0; q < kept.size(); ++q) {
      const std::string grp = "realization_" + std::to_string(kept[q].index);
      h5.add_particles(grp, g.n,
                       io::H5mdBox{{g.lx, g.ly},
                                   {cfg.string("boundary.x") == "periodic",
                                    cfg.string("boundary.y") == "periodic"}});
      for (std::size_t fi = 0; fi < kept[q].frames.size(); ++fi) {
        const ShockFrame& fr = kept[q].frames[fi];
        h5.write_frame(grp, static_cast<std::int64_t>(fi), fr.time, fr.x, fr.y, fr.vx, fr.vy);
        if (q == 0)
          h5.write_observable("piston_position", static_cast<std::int64_t>(fi), fr.time, fr.piston);
      }
    }
    h5.commit();
  }
  // ------------------------------------------------------------------ summary
  nlohmann::json out;
  out["scenario"] = "shock";
  out["realizations"] = R;
  out["n"] = g.n;
  out["piston_speed"] = up;
  out["duration"] = duration;
  out["lx"] = g.lx;
  out["ly"] = g.ly;
  out["diameter"] = g.diameter;
  add_ensemble_stats(out, scalars);
  for (const auto& o : e.observables) o->summarize(out);
  std::vector<double> m, se, lab(samples);
  stats(fronts, m, se);
  for (std::size_t k = 0; k < samples; ++k) lab[k] = m[k] + up * times[k];
  bool reached = false;
  const std::size_t from = fit_window(lab, g.lx, reached);
  const stats::LineFit fit = stats::fit_line(times, lab, from, times.size());
  const double d = fit.slope, de = fit.slope_se;
  out["front_reached_far_wall"] = reached;
  // D: fit of the ensemble-mean trajectory over the last third. Its error: the spread of the
  // per-realization fits (add_ensemble_stats), or with one realization the regression's.
  out["shock_speed"] = d;
  if (R < 2) out["shock_speed_stderr"] = de;
  add_totals(out, scalars);
  out["activated_fraction"] = activated_fraction(scalars);
  nlohmann::json per;
  per["index"] = e.index;
  for (const char* key : {"wall_seconds", "collisions_per_second"}) {
    std::vector<double> col;
    for (const auto& r : scalars) col.push_back(r.count(key) ? r.at(key) : kNaN);
    per[key] = col;
  }
  out["per_realization"] = per;
  return out;
}

}  // namespace hardshock

namespace hardshock {
namespace {
namespace fs = std::filesystem;
}  // namespace

ShockEnsemble load_shock_ensemble(const std::string& run_dir, const Config& cfg) {
  const fs::path dir(run_dir);
  auto f = io::h5::File::open_read(dir / "fields.h5");
  if (!f.exists("ensemble_state/index"))
    throw std::runtime_error((dir / "fields.h5").string() +
                             " holds no ensemble_state (not a shock run of this version)");
  ShockEnsemble e;
  e.index = f.open_dataset("ensemble_state/index").read<std::int64_t>().data;
  const std::size_t R = e.index.size();
  for (const SeriesEntry& series : kSeries) {
    const auto a = f.open_dataset(std::string("ensemble_state/") + series.name).read<double>();
    const std::size_t cols = a.shape.size() > 1 ? a.shape[1] : 0;
    auto& rows = e.*series.rows;
    rows.assign(R, {});
    for (std::size_t r = 0; r < R; ++r)
      rows[r].assign(a.data.begin() + static_cast<std::ptrdiff_t>(r * cols),
                     a.data.begin() + static_cast<std::ptrdiff_t>((r + 1) * cols));
  }
  e.scalars.assign(R, {});
  if (f.exists("ensemble_state/scalars"))
    for (const auto& key : f.open_group("ensemble_state/scalars").children()) {
      const auto col = f.open_dataset("ensemble_state/scalars/" + key).read<double>().data;
      for (std::size_t r = 0; r < R; ++r) e.scalars[r][key] = col[r];
    }
  // Wall-clock scalars live in summary.json.
  const nlohmann::json summary = read_summary(dir / "summary.json");
  if (summary.contains("per_realization"))
    for (const char* key : {"wall_seconds", "collisions_per_second"}) {
      const auto& col = summary["per_realization"][key];
      for (std::size_t r = 0; r < R && r < col.size(); ++r)
        e.scalars[r][key] = col[r].is_number() ? col[r].get<double>() : kNaN;
    }
  e.times = f.open_dataset("piston_frame/time").read<double>().data;
  e.modes = f.open_dataset("transverse/spectrum").shape()[1];
  const std::size_t S = f.open_dataset("piston_frame/x").shape()[0];
  e.piston = StripFields(e.times.size(), S);
  e.lab = StripFields(e.times.size(), S);
  for (int frame = 0; frame < 2; ++frame) {
    StripFields& sf = frame ? e.lab : e.piston;
    const std::string g = std::string("ensemble_state/") + (frame ? "lab_frame/" : "piston_frame/");
    for (std::size_t fi = 0; fi < kStripFieldNames.size(); ++fi) {
      const std::string b = g + kStripFieldNames[fi] + "/";
      sf.set_raw(fi, read_raw_moments(f, b));
    }
    sf.set_realizations(R);
  }
  // Kept realizations: 2D grids from fields.h5, particle frames from snapshots.h5.
  std::map<std::int64_t, ShockRealization> kept;
  if (f.exists("grid"))
    for (const auto& name : f.open_group("grid").children()) {
      const std::int64_t k = std::stoll(name.substr(name.find('_') + 1));
      ShockRealization& r = kept[k];
      r.index = k;
      for (const auto& j : f.open_group("grid/" + name).children()) {
        const std::string base = "grid/" + name + "/" + j;
        ShockGrid gr;
        const auto d = f.open_dataset(base + "/density").read<double>();
        gr.ny = d.shape[0];
        gr.nx = d.shape[1];
        gr.density = d.data;
        gr.ux = f.open_dataset(base + "/velocity_x").read<double>().data;
        gr.uy = f.open_dataset(base + "/velocity_y").read<double>().data;
        gr.time = f.open_group(base).attr<double>("time").at(0);
        r.grids.push_back(std::move(gr));
      }
    }
  if (fs::exists(dir / "snapshots.h5")) {
    io::H5mdReader h5(dir / "snapshots.h5");
    std::vector<double> piston_at;
    const auto obs = h5.observables();
    if (std::find(obs.begin(), obs.end(), "piston_position") != obs.end())
      piston_at = h5.observable("piston_position").value;
    bool first = true;
    for (const auto& grp : h5.particle_groups()) {
      const std::int64_t k = std::stoll(grp.substr(grp.find('_') + 1));
      ShockRealization& r = kept[k];
      r.index = k;
      for (std::size_t fi = 0; fi < h5.frame_count(grp); ++fi) {
        const io::H5mdFrame fr = h5.frame(grp, fi);
        r.frames.push_back({fr.time, first && fi < piston_at.size() ? piston_at[fi] : kNaN, fr.x,
                            fr.y, fr.vx, fr.vy});
      }
      first = false;
    }
  }
  for (auto& [k, r] : kept) e.kept.push_back(std::move(r));
  e.setup = ShockSetup::from(cfg);
  e.observables = make_shock_observables(cfg, e.setup, -1);
  for (const auto& o : e.observables) {
    if (!f.exists(o->name()) || !f.is_group(o->name()))
      throw std::runtime_error((dir / "fields.h5").string() + " holds no group /" + o->name() +
                               " (observe.list asks for it)");
    o->read(f.open_group(o->name()));
  }
  return e;
}

}  // namespace hardshock
