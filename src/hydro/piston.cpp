#include "hydro/piston.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "io/hdf5.hpp"
#include "io/provenance.hpp"
#include "observe/strip_sampler.hpp"
#include "physics/collision_models.hpp"
#include "scenario/shock.hpp"
#include "scenario/shock_ensemble.hpp"
#include "stats/line_fit.hpp"
#include "theory/eos.hpp"
#include "theory/shock.hpp"
#include "theory/units.hpp"

namespace hardshock::hydro {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Indices into kStripFieldNames (observe/strip_sampler.hpp), the MD's field order.
enum Field : std::size_t {
  kCount,
  kDensity,
  kEta,
  kU,
  kV,
  kT,
  kP,
  kC,
  kAct,
  kDiss,
};

std::string shown(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// Strip sums of the conserved fields over [a, b] (piston-frame x) clipped to the gas [0, gas].
struct Sums {
  double mass = 0, mom = 0, en = 0, diss = 0, coll = 0;
};

}  // namespace

PistonSetup PistonSetup::from(const Config& cfg) {
  PistonSetup s;
  const std::string& model = cfg.string("hydro.model");
  s.model = model == "navier-stokes" ? Model::kNavierStokes : Model::kEuler;
  // The continuum cooling follows from what the kinetic theory knows of the collision model.
  const std::string& cm = cfg.string("collision.model");
  const CollisionModel* rule = find_collision_model(cm);
  std::string allowed;
  for (const CollisionModel& m : collision_models())
    if (m.local && m.theory != CoolingTheory::kUnknown)
      allowed += (allowed.empty() ? "" : ", ") + std::string(m.name);
  // A history rule (TC: elastic within tc of a previous collision) has no local closure.
  if (!rule || !rule->local || rule->theory == CoolingTheory::kUnknown)
    throw ConfigError("config key 'collision.model' = \"" + cm +
                      "\" has no continuum model in hardshock hydro: allowed " + allowed);
  s.gas.cooling = rule->theory == CoolingTheory::kElastic               ? Cooling::kNone
                  : rule->theory == CoolingTheory::kConstantRestitution ? Cooling::kRestitution
                                                                        : Cooling::kActivated;
  s.gas.eps = cfg.real("collision.restitution");
  s.gas.ustar = cfg.real("collision.threshold");
  s.gas.eta1 = cfg.real("system.packing_fraction");
  s.piston_speed = cfg.real("piston.speed");
  if (!(s.piston_speed > 0))
    throw ConfigError("config key 'piston.speed' = " + shown(s.piston_speed) +
                      " is out of range for hardshock hydro: allowed (0, 1e+06]");
  const double disp = cfg.real("run.piston_displacement");
  s.duration = disp > 0 ? disp / s.piston_speed : cfg.real("run.duration");
  s.sample_interval = cfg.real("sampling.interval");
  s.strip_width = cfg.real("sampling.strip_width");
  const theory::ReducedUnits u = theory::units_from_aspect(cfg.integer("system.n"), s.gas.eta1,
                                                           cfg.real("system.aspect_ratio"));
  s.lx = u.lx;
  s.disks = static_cast<double>(cfg.integer("system.n"));
  s.cells_per_lambda = cfg.real("hydro.cells_per_lambda");
  if (s.lx * s.cells_per_lambda < 8.0)
    throw ConfigError("config key 'hydro.cells_per_lambda' = " + shown(s.cells_per_lambda) +
                      " gives fewer than 8 cells in the box of length " + shown(s.lx) +
                      ": allowed [" + shown(8.0 / s.lx) + ", 1000]");
  if (s.lx * s.cells_per_lambda > 2e7)
    throw ConfigError("config key 'hydro.cells_per_lambda' = " + shown(s.cells_per_lambda) +
                      " gives over 2e7 cells: allowed up to " + shown(2e7 / s.lx));
  s.cfl = cfg.real("hydro.cfl");
  const std::string& lim = cfg.string("hydro.limiter");
  s.limiter = lim == "minmod" ? Limiter::kMinmod
              : lim == "mc"   ? Limiter::kMC
              : lim == "none" ? Limiter::kNone
                              : Limiter::kVanLeer;
  const double travel = s.piston_speed * s.duration;
  if (travel >= s.lx) {
    const std::string key = disp > 0 ? "run.piston_displacement" : "run.duration";
    throw ConfigError("config key '" + key + "' = " + shown(disp > 0 ? disp : s.duration) +
                      " drives the piston " + shown(travel) + " lambda1 into the far wall at " +
                      shown(s.lx) + ": allowed below " + shown(s.lx) + " lambda1 of travel");
  }
  // Output size: samples x strips x 10 fields x 2 frames x (mean, stderr) doubles.
  const double table = (s.duration / s.sample_interval + 1) * std::ceil(s.lx / s.strip_width);
  if (table > 2e7)
    throw ConfigError("config key 'sampling.interval' = " + shown(s.sample_interval) +
                      " asks for " + shown(table) +
                      " strip samples: allowed up to 2e7 (a larger interval or " + "strip width)");
  return s;
}

PistonResult solve_piston(const PistonSetup& s) {
  const auto start = std::chrono::steady_clock::now();
  PistonResult out;
  const double up = s.piston_speed, w = s.strip_width;
  const auto cells = static_cast<std::size_t>(std::ceil(s.lx * s.cells_per_lambda));
  const double dx = s.lx / static_cast<double>(cells);
  // Piston frame: the piston face is a wall at x = 0, the gas streams in at -u_p from the far
  // end, where the box wall (at lab Lx, piston frame Lx - u_p t) is not modelled: strips
  // beyond it are empty in the output, as in the MD.
  const Primitive far{1.0, -up, theory::kT1};
  SolverSetup ss;
  ss.cells = cells;
  ss.dx = dx;
  ss.cfl = s.cfl;
  ss.limiter = s.limiter;
  ss.viscous = s.model == Model::kNavierStokes;
  ss.left = Edge::kWall;
  ss.right = Edge::kInflow;
  ss.skip_far = true;
  Solver solver(s.gas, ss, std::vector<Primitive>(cells, far), far);

  const std::size_t samples =
      static_cast<std::size_t>(std::floor(s.duration / s.sample_interval + 1e-9)) + 1;
  const auto S = static_cast<std::size_t>(std::ceil(s.lx / w));
  out.strips = S;
  out.cells = cells;
  for (StripTable* t : {&out.piston, &out.lab})
    t->field.assign(10, std::vector<double>(samples * S, kNaN));
  const double per_length = s.disks / s.lx;  // disks per lambda1 of x at rho = 1 (n1 Ly)
  const double n_strip = per_length * w;
  const double z1 = theory::helfand_z(s.gas.eta1);
  const double min_count = 0.5 * n_strip;

  // Overlap sums of cell i's conserved fields with [a, b] (piston-frame x).
  const auto strip_sums = [&](double a, double b) {
    Sums m;
    a = std::max(a, 0.0);
    if (!(b > a)) return m;
    auto i = static_cast<std::size_t>(std::floor(a / dx));
    for (; i < cells; ++i) {
      const double lo = static_cast<double>(i) * dx, hi = lo + dx;
      if (lo >= b) break;
      const double ov = std::min(hi, b) - std::max(lo, a);
      if (ov <= 0) continue;
      m.mass += ov * solver.mass(i);
      m.mom += ov * solver.momentum(i);
      m.en += ov * solver.energy(i);
      m.diss += ov * solver.dissipated(i);
      m.coll += ov * solver.dissipative_collisions(i);
    }
    return m;
  };
  const auto record = [&](std::size_t k, double t) {
    const double gas_end = s.lx - up * t;  // far wall, piston frame
    for (int frame = 0; frame < 2; ++frame) {
      StripTable& tab = frame == 0 ? out.piston : out.lab;
      const double shift = frame == 0 ? 0.0 : up * t;  // lab x = piston-frame x + u_p t
      for (std::size_t q = 0; q < S; ++q) {
        const double a = static_cast<double>(q) * w - shift;
        const double b = std::min((static_cast<double>(q) + 1.0) * w - shift, gas_end);
        const Sums m = strip_sums(a, b);
        const std::size_t at = k * S + q;
        const double rho = m.mass / w;
        tab.field[kCount][at] = rho * n_strip;
        tab.field[kDensity][at] = rho;
        tab.field[kEta][at] = s.gas.eta1 * rho;
        if (!(m.mass > 0)) continue;
        const double u = m.mom / m.mass;
        const double T = std::max(0.0, m.en / m.mass - 0.5 * u * u);
        const double eta = s.gas.eta1 * rho;
        tab.field[kU][at] = u + up;  // lab-frame velocity in both frames, as the MD
        tab.field[kV][at] = 0.0;
        tab.field[kT][at] = T / theory::kT1;
        tab.field[kP][at] = rho * (T / theory::kT1) * theory::helfand_z(eta) / z1;
        tab.field[kC][at] = theory::sound_speed(eta, T);
        if (frame == 0) {
          tab.field[kAct][at] = m.coll * per_length;
          tab.field[kDiss][at] = m.diss * per_length;
        }
      }
    }
    std::vector<double> u(S), cnt(S);
    double peak = kNaN;
    for (std::size_t q = 0; q < S; ++q) {
      u[q] = out.piston.field[kU][k * S + q];
      cnt[q] = out.piston.field[kCount][k * S + q];
      const double T = out.piston.field[kT][k * S + q];
      if (std::isfinite(T) && !(T <= peak)) peak = T;
    }
    out.front.push_back(shock_front(u, cnt, up, w, min_count));
    out.peak_temperature.push_back(peak);
    out.piston_temperature.push_back(out.piston.field[kT][k * S]);
    out.time.push_back(t);
    solver.reset_accumulators();
  };

  record(0, 0.0);
  for (std::size_t k = 1; k < samples; ++k) {
    const double target = static_cast<double>(k) * s.sample_interval;
    while (true) {
      const double left = target - solver.time();
      if (left <= 1e-12 * std::max(1.0, target)) break;
      const double dt = solver.max_dt();
      if (!(dt > 1e-9 * s.sample_interval))
        throw std::runtime_error("hydro: the time step fell to " + shown(dt) +
                                 " tau1 at t = " + shown(solver.time()) + " tau1");
      // Land on the sample time: the last step takes the rest, the one before splits evenly.
      solver.step(left <= dt ? left : (left < 2 * dt ? 0.5 * left : dt));
    }
    record(k, target);
  }
  out.steps = solver.steps();
  out.touched_cells = solver.touched_cells();
  out.max_stages = solver.max_stages();
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

nlohmann::json summarize(const PistonSetup& s, const PistonResult& r) {
  const std::size_t samples = r.time.size(), S = r.strips;
  const double up = s.piston_speed, w = s.strip_width;
  nlohmann::json j;
  std::vector<double> lab(samples);
  for (std::size_t k = 0; k < samples; ++k) lab[k] = r.front[k] + up * r.time[k];
  bool reached = false;
  const std::size_t from = fit_window(lab, s.lx, reached);
  const stats::LineFit fit = stats::fit_line(r.time, lab, from, r.time.size());
  j["shock_speed"] = fit.slope;
  j["shock_speed_stderr"] = fit.slope_se;
  j["front_reached_far_wall"] = reached;
  const std::size_t last = samples - 1;
  const auto at = [&](const StripTable& t, std::size_t f, std::size_t q) {
    return t.field[f][last * S + q];
  };
  j["end_time"] = r.time[last];
  j["density_ratio_piston"] = at(r.piston, kDensity, 0);
  j["piston_kinetic_energy_over_activation"] =
      s.gas.ustar > 0 ? (0.5 * at(r.piston, kT, 0)) / (0.5 * s.gas.ustar * s.gas.ustar) : kNaN;
  const double front = r.front[last];
  double pr = 0, pt = 0, pn = 0;
  if (std::isfinite(front))
    for (auto q = static_cast<std::size_t>(0.4 * front / w);
         (static_cast<double>(q) + 1) * w < 0.8 * front && q < S; ++q) {
      const double T = at(r.piston, kT, q);
      if (!std::isfinite(T)) continue;
      pr += at(r.piston, kDensity, q);
      pt += T;
      pn += 1;
    }
  j["post_shock_density_ratio"] = pn > 0 ? pr / pn : kNaN;
  j["post_shock_temperature_ratio"] = pn > 0 ? pt / pn : kNaN;
  // Totals of the continuum dissipation over the run (per strip sums over all samples).
  double act = 0, diss = 0;
  for (std::size_t k = 0; k < samples; ++k)
    for (std::size_t q = 0; q < S; ++q) {
      const double a = r.piston.field[kAct][k * S + q], e = r.piston.field[kDiss][k * S + q];
      if (std::isfinite(a)) act += a;
      if (std::isfinite(e)) diss += e;
    }
  j["activated_collisions"] = act;
  j["energy_dissipated"] = diss;
  return j;
}

void write_fields(const PistonSetup& s, const PistonResult& r, const std::string& config_toml,
                  io::OutputDir& dir) {
  const std::size_t samples = r.time.size(), S = r.strips;
  io::AtomicFile af(dir.file("fields.h5"));
  {
    auto f = io::h5::File::create(af.temp_path());
    f.set_attr("config", config_toml);
    io::set_provenance_attrs(f, config_toml);
    f.set_attr("description",
               std::string("hardshock hydro (") +
                   (s.model == Model::kEuler ? "euler" : "navier-stokes") +
                   "): continuum solution of the piston problem, strip averages in the MD's "
                   "layout; arrays are [time][x]; see docs/HYDRO.md");
    f.set_attr("model", s.model == Model::kEuler ? "euler" : "navier-stokes");
    f.set_attr("realizations", static_cast<std::int64_t>(1));
    f.set_attr("cells", static_cast<std::int64_t>(r.cells));
    const std::vector<double> nan(samples * S, kNaN);
    const io::h5::DatasetOptions z{false, 4, {}};
    auto write_frame = [&](const std::string& grp, const StripTable& t, const char* xdesc) {
      const auto [tds, xds] = write_strip_axes(f, grp, r.time, s.strip_width, S, xdesc);
      for (std::size_t fi = 0; fi < 10; ++fi)
        for (int e = 0; e < 2; ++e) {
          const std::string name = grp + "/" + kStripFieldNames[fi] + (e ? "_stderr" : "");
          auto ds = f.create_dataset<double>(name, {samples, S}, e ? nan : t.field[fi], z);
          ds.set_attr("units", kStripFieldUnits[fi]);
          if (e) ds.set_attr("description", "NaN: a continuum solution has no ensemble spread");
          if (!e && (fi == kAct || fi == kDiss))
            ds.set_attr("description",
                        "continuum rate integrated over the sampling interval: rho (omega/2) f "
                        "(f the dissipative fraction), rho zeta T, times n1 Ly (docs/HYDRO.md)");
          ds.attach_scale(tds, 0);
          ds.attach_scale(xds, 1);
        }
    };
    write_frame("piston_frame", r.piston, "strip centre, distance from the piston face");
    write_frame("lab_frame", r.lab, "strip centre, lab x");
    for (const std::size_t fi : {kDensity, kT, kP, kU, kV, kEta, kC}) {
      auto ds = f.create_dataset<double>(kStripFieldNames[fi], {samples, S}, r.piston.field[fi], z);
      ds.set_attr("units", std::string("see piston_frame/") + kStripFieldNames[fi]);
      ds.attach_scale(f.open_dataset("piston_frame/time"), 0);
      ds.attach_scale(f.open_dataset("piston_frame/x"), 1);
    }
    const std::vector<double> nan_t(samples, kNaN);
    auto series = [&](const std::string& name, const std::vector<double>& v, const char* u) {
      auto ds = f.create_dataset<double>("shock/" + name, {samples}, v);
      ds.set_attr("units", u);
      ds.attach_scale(f.open_dataset("piston_frame/time"), 0);
      f.create_dataset<double>("shock/" + name + "_stderr", {samples}, nan_t).set_attr("units", u);
      f.create_dataset<double>("shock/" + name + "_per_realization", {1, samples}, v)
          .set_attr("units", u);
    };
    series("front_position", r.front, "lambda1 from the piston face");
    series("peak_temperature", r.peak_temperature, "T/T1");
    series("piston_temperature", r.piston_temperature, "T/T1");
    std::vector<double> pp(samples);
    for (std::size_t k = 0; k < samples; ++k) pp[k] = s.piston_speed * r.time[k];
    f.create_dataset<double>("shock/piston_position", {samples}, pp)
        .set_attr("units", "lambda1 (lab)");
    f.close();
  }
  af.commit();
}

}  // namespace hardshock::hydro
