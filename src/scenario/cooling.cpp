#include "scenario/cooling.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <limits>
#include <map>
#include <memory>

#include "engine/lattice_start.hpp"
#include "engine/rng.hpp"
#include "io/hdf5.hpp"
#include "io/provenance.hpp"
#include "observe/cooling_collapse.hpp"
#include "observe/cooling_sampler.hpp"
#include "observe/observable_set.hpp"
#include "observe/observer_list.hpp"
#include "physics/initial_state.hpp"
#include "scenario/driver.hpp"
#include "scenario/phases.hpp"
#include "scenario/summary_stats.hpp"
#include "stats/mean_stderr.hpp"
#include "theory/cooling_reference.hpp"
#include "theory/haff.hpp"

namespace hardshock {
namespace cooling {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> local_time(const std::vector<double>& t, const std::vector<double>& ratio) {
  std::vector<double> out(t.size(), 0.0);
  for (std::size_t k = 1; k < t.size(); ++k)
    out[k] = out[k - 1] +
             0.5 * (t[k] - t[k - 1]) *
                 (std::sqrt(std::max(0.0, ratio[k - 1])) + std::sqrt(std::max(0.0, ratio[k])));
  return out;
}

double departure_time(const std::vector<double>& t, const std::vector<double>& ratio,
                      const std::vector<double>& reference, double threshold) {
  auto dev = [&](std::size_t k) { return std::abs(ratio[k] / reference[k] - 1.0); };
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!(dev(k) > threshold)) continue;
    if (k == 0) return t[0];
    const double a = dev(k - 1), b = dev(k);
    const double f = b > a ? (threshold - a) / (b - a) : 1.0;
    return t[k - 1] + std::clamp(f, 0.0, 1.0) * (t[k] - t[k - 1]);
  }
  return kNaN;
}

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double x0) {
  if (x.empty() || !(x0 >= x.front()) || !(x0 <= x.back())) return kNaN;
  const auto it = std::lower_bound(x.begin(), x.end(), x0);
  const auto k = static_cast<std::size_t>(it - x.begin());
  if (k == 0) return y[0];
  const double f = (x0 - x[k - 1]) / (x[k] - x[k - 1]);
  return y[k - 1] + f * (y[k] - y[k - 1]);
}

std::vector<double> sample_times(double duration, double dt) {
  const auto n = static_cast<std::size_t>(std::floor(duration / dt + 1e-9)) + 1;
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = dt * static_cast<double>(k);
  t.back() = std::min(t.back(), duration);
  if (duration - t.back() > 1e-9 * duration) t.push_back(duration);
  return t;
}

}  // namespace cooling

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kT1 = 0.5;  // T1 = u_rms1^2 / 2 with u_rms1 = 1

/// Per-sample ensemble mean and standard error of per-realization series (NaN where undefined).
void mean_stderr(const std::vector<std::vector<double>>& per, std::size_t samples,
                 std::vector<double>& mean, std::vector<double>& se) {
  mean.assign(samples, kNaN);
  se.assign(samples, kNaN);
  std::vector<double> column(per.size());
  for (std::size_t k = 0; k < samples; ++k) {
    for (std::size_t q = 0; q < per.size(); ++q) column[q] = per[q][k];
    const stats::MeanStderr m = stats::mean_stderr(column);
    mean[k] = m.mean;
    se[k] = m.se;
  }
}

// The per-realization series of cooling.h5 a merge reads back ([realization][sample]; the
// temperature is temperature_per_realization), with their units.
struct CoolingSeries {
  const char* name;
  const char* units;
};
constexpr CoolingSeries kStateSeries[] = {
    {"temperature_coarse", "T/T1"},
    {"local_time", "local mean free times"},
    {"collisions_per_disk", "collisions per disk"},
    {"energy_dissipated", "u_rms1^2 per disk (unit mass)"},
};

/// scenario = "cooling" on the driver (scenario/driver.hpp): an elastic thermalization, the
/// hand-off to the configured rule at T1 = 1/2, the cooling phase.
class Cooling {
 public:
  static constexpr const char* kName = "cooling";
  struct Realization {
    std::int64_t index = 0;
    CoolingRecord rec;
    std::vector<double> local_time;  // t' per sample (local mean free times)
    Scalars scalars;
    std::vector<std::string> observables;  // ObservableSet::save() of the cooling phase
    template <class Ar>
    void serialize(Ar& ar) {  // checkpoints (done_K.bin; io/archive.hpp)
      ar(rec, local_time, scalars, observables);
    }
  };
  /// Per realization (in index order) the series of cooling.h5 and the scalars; the observables'
  /// ensemble.
  struct Ensemble {
    std::vector<std::int64_t> index;
    // [series][realization][sample]: the temperature, then kStateSeries.
    std::vector<std::vector<double>> series[1 + std::size(kStateSeries)];
    std::vector<Scalars> scalars;
    ObservableSet observables;
    std::size_t samples;
    double n;  // disks
    void fold(Realization&& r) {
      const auto& rec = r.rec;
      std::vector<double> ratio(samples), coarse(samples), coll(samples), diss(samples);
      for (std::size_t s = 0; s < samples; ++s) {
        ratio[s] = rec.temperature[s] / kT1;
        coarse[s] = rec.temperature_coarse[s] / kT1;
        coll[s] = 2.0 * rec.collisions[s] / n;
        diss[s] = rec.energy_dissipated[s] / n;
      }
      index.push_back(r.index);
      series[0].push_back(std::move(ratio));
      series[1].push_back(std::move(coarse));
      series[2].push_back(std::move(r.local_time));
      series[3].push_back(std::move(coll));
      series[4].push_back(std::move(diss));
      scalars.push_back(std::move(r.scalars));
      observables.merge_saved(r.observables);
    }
  };

  explicit Cooling(const Config& cfg)
      : cfg_(cfg),
        g_(geometry_from(cfg)),
        box_(boundaries_from(cfg, g_)),
        rule_(rule_from(cfg)),
        occupancy_(cfg.real("neighbour.cell_occupancy")),
        t_th_(cfg.real("run.thermalize")),
        dur_(cfg.real("run.duration")),
        dt_(cfg.real("sampling.interval")),
        times_(cooling::sample_times(dur_, dt_)),
        eps_(cooling_theory_of(cfg).restitution),
        threshold_(cfg.real("cooling.clustering_threshold")),
        measurement_(observable_setup(cfg, g_, 0.0, times_.back())) {}
  const Config& config() const { return cfg_; }
  Realization prepare(std::int64_t k) const { return Realization{.index = k}; }
  /// Built first: a bad observe.* key is a ConfigError before any realization runs.
  Ensemble ensemble() const {
    return Ensemble{.observables = ObservableSet(cfg_, kName, measurement_),
                    .samples = times_.size(),
                    .n = static_cast<double>(g_.n)};
  }
  void run(Realization& r, const RealizationContext& ctx) const;
  void absorb(Ensemble& e, const std::filesystem::path& part) const;
  nlohmann::json write(const Ensemble& e, io::OutputDir& dir) const;

 private:
  const Config& cfg_;
  SystemGeometry g_;
  Boundaries box_;
  CollisionRule rule_;
  double occupancy_, t_th_, dur_, dt_;
  std::vector<double> times_;
  double eps_, threshold_;
  ObservableSetup measurement_;
};

void Cooling::run(Realization& r, const RealizationContext& ctx) const {
  const auto start = std::chrono::steady_clock::now();
  // ---- phase 1: elastic thermalization, on a Simulation of its own
  std::vector<Disk> disks;
  std::size_t problems = 0;
  double t_thermal = kT1;
  Thermalized th;
  {
    Rng rng(ctx.seed);
    Simulation sim(lattice_start(g_, rng), g_.diameter, box_, ElasticRule{}, occupancy_);
    PhaseWatch watch(ctx, 0.0, std::max(t_th_, 1e-9), std::min(dt_, t_th_), dt_,
                     "cooling (thermalize)");
    th = thermalize(sim, t_th_, watch);
    problems += watch.audit.problems();
    disks = sim.disks();  // synchronised to t_th by run_until
    t_thermal = CoolingSampler::temperature_of(disks);
  }
  // ---- hand-off: peculiar velocities rescaled so that T1 = 1/2 exactly
  if (t_thermal > 0) {
    double ux = 0, uy = 0;
    for (const auto& a : disks) {
      ux += a.vx;
      uy += a.vy;
    }
    ux /= static_cast<double>(disks.size());
    uy /= static_cast<double>(disks.size());
    const double s = std::sqrt(kT1 / t_thermal);
    for (auto& a : disks) {
      a.vx = s * (a.vx - ux);
      a.vy = s * (a.vy - uy);
    }
  }
  Simulation sim(std::move(disks), g_.diameter, box_, rule_, occupancy_);
  const std::size_t handoff_problems = sim.audit();  // the copy must not overlap
  problems += handoff_problems;
  const double e0 = sim.kinetic_energy();
  // ---- phase 2: cool
  CollapseGuard guard =
      make_collapse_guard(cfg_, g_.n, 0.0, "realization " + std::to_string(ctx.index),
                          CollapseGuard::Window::kFollowsMeanFreeTime);
  sim.set_observer(&guard);
  CoolingSampler sampler(0.0, times_, g_.lx, g_.ly, g_.n);
  sampler.set_guard(&guard, kT1);
  PhaseWatch watch(ctx, 0.0, dur_, dt_, dt_, kName);
  // The observables only read the run: with them or without, every other output is the same.
  ObservableSet observables(cfg_, kName, measurement_);
  std::vector<SystemEvent*> sys = {&sampler, &watch.audit, &watch.progress, &watch.stop};
  std::vector<CollisionObserver*> observers = {&guard};
  observables.add_hooks(sys, observers);
  ObserverList all_observers(observers);
  if (observers.size() > 1) sim.set_observer(&all_observers);
  const auto cool_start = std::chrono::steady_clock::now();
  sim.run_until(times_.back(), sys);  // an InelasticCollapseError ends the realization
  sampler.execute(sim);               // the last sample sits exactly at the end time
  observables.finish(sim);
  if (ctx.options.check) watch.audit.execute(sim);
  problems += watch.audit.problems();
  const auto stop = std::chrono::steady_clock::now();
  const double cool_wall = std::chrono::duration<double>(stop - cool_start).count();
  const double wall = std::chrono::duration<double>(stop - start).count();
  r.rec = sampler.take();
  const std::size_t S = times_.size();
  std::vector<double> ratio(S), coarse(S);
  for (std::size_t s = 0; s < S; ++s) {
    ratio[s] = r.rec.temperature[s] / kT1;
    coarse[s] = r.rec.temperature_coarse[s] / kT1;
  }
  r.local_time = cooling::local_time(r.rec.time, ratio);
  const auto& c = sim.counters();
  const double n = static_cast<double>(g_.n);
  auto& sc = r.scalars;
  sc["temperature_ratio"] = ratio.back();
  sc["temperature_coarse_ratio"] = coarse.back();
  sc["local_time"] = r.local_time.back();
  sc["collisions"] = static_cast<double>(c.collisions);
  sc["activated_collisions"] = static_cast<double>(c.activated_collisions);
  sc["energy_dissipated"] = c.energy_dissipated;
  // Enskog: collisions per disk per local mean free time = 1 (up to the HCS a2 correction).
  sc["collisions_per_disk_over_local_time"] =
      r.local_time.back() > 0 ? 2.0 * static_cast<double>(c.collisions) / (n * r.local_time.back())
                              : kNaN;
  sc["energy_residual"] = (sim.kinetic_energy() - e0 + c.energy_dissipated) / e0;
  sc["thermalized_temperature"] = t_thermal;
  add_thermalized_scalars(sc, th);
  sc["wall_seconds"] = wall;
  sc["collisions_per_second"] = static_cast<double>(c.collisions) / std::max(cool_wall, 1e-9);
  sc["overlap_problems"] = static_cast<double>(problems);
  sc["handoff_overlap_problems"] = static_cast<double>(handoff_problems);
  sc["collapse_guard_max_burst"] = static_cast<double>(guard.max_burst_seen());
  observables.scalars(sc);
  r.observables = observables.save();
}

void Cooling::absorb(Ensemble& e, const std::filesystem::path& part) const {
  auto [index, scalars] = read_part_table(part);
  const std::filesystem::path file = part / "cooling.h5";
  auto f = io::h5::File::open_read(file);
  if (!f.exists("ensemble_state/index"))
    throw std::runtime_error(file.string() +
                             " holds no ensemble_state (not a part of this version)");
  if (f.open_dataset("ensemble_state/index").read<std::int64_t>().data != index)
    throw std::runtime_error(file.string() + " and summary.json list other realizations");
  auto rows = [&](const std::string& name) {
    const auto a = f.open_dataset(name).read<double>();
    if (a.shape.size() != 2 || a.shape[0] != index.size() || a.shape[1] != e.samples)
      throw std::runtime_error(file.string() + ": " + name + " is not [" +
                               std::to_string(index.size()) + "][" + std::to_string(e.samples) +
                               "] (another config?)");
    std::vector<std::vector<double>> out(index.size());
    for (std::size_t q = 0; q < index.size(); ++q)
      out[q].assign(a.data.begin() + static_cast<std::ptrdiff_t>(q * e.samples),
                    a.data.begin() + static_cast<std::ptrdiff_t>((q + 1) * e.samples));
    return out;
  };
  std::vector<std::vector<double>> series[std::size(e.series)];
  series[0] = rows("temperature_per_realization");
  for (std::size_t i = 0; i < std::size(kStateSeries); ++i)
    series[i + 1] = rows(std::string("ensemble_state/") + kStateSeries[i].name);
  const auto order = merge_index(e.index, index);
  for (std::size_t i = 0; i < std::size(e.series); ++i)
    merge_in_order(e.series[i], std::move(series[i]), order);
  merge_in_order(e.scalars, std::move(scalars), order);
  if (!e.observables.empty()) e.observables.merge_file(part / "observables.h5");
}

nlohmann::json Cooling::write(const Ensemble& e, io::OutputDir& dir) const {
  // ------------------------------------------------------------------ ensemble per sample
  const std::size_t R = e.index.size(), S = times_.size();
  const auto& ratio = e.series[0];
  std::vector<double> T, T_se, Tc, Tc_se, tl, tl_se, cp, cp_se, ed, ed_se;
  mean_stderr(ratio, S, T, T_se);
  mean_stderr(e.series[1], S, Tc, Tc_se);
  mean_stderr(e.series[2], S, tl, tl_se);
  mean_stderr(e.series[3], S, cp, cp_se);
  mean_stderr(e.series[4], S, ed, ed_se);
  std::vector<double> haff(S), haff_local(S);
  for (std::size_t s = 0; s < S; ++s) {
    haff[s] = theory::haff_temperature_ratio(eps_, times_[s]);
    haff_local[s] = theory::haff_local_time(eps_, times_[s]);
  }
  std::string ref_name;
  const CoolingTheoryInputs law = cooling_theory_of(cfg_);
  const std::vector<double> ref = theory::cooling_reference_temperature(
      law.theory, law.restitution, law.threshold, times_, &ref_name);
  // Onset from the ensemble-mean energy (less noisy than any one realization).
  const double t_clust = cooling::departure_time(times_, T, ref, threshold_);
  const double t_clust_local = cooling::interpolate(times_, tl, t_clust);
  const double t_clust_coarse = cooling::departure_time(times_, Tc, ref, threshold_);

  // ------------------------------------------------------------------ cooling.h5
  {
    io::AtomicFile af(dir.file("cooling.h5"));
    {
      auto f = io::h5::File::create(af.temp_path());
      f.set_attr("config", cfg_.to_toml(false));
      io::set_provenance_attrs(f, cfg_.to_toml(false));
      f.set_attr("description",
                 "hardshock homogeneous cooling: ensemble mean (and _stderr, the standard error of "
                 "the mean) per "
                 "sample; T1 = 1/2 at the start of cooling, times in initial mean free times tau1");
      f.set_attr("realizations", static_cast<std::int64_t>(R));
      f.set_attr("restitution", eps_);
      f.set_attr("collision_model", cfg_.string("collision.model"));
      f.set_attr("haff_a2", theory::haff_a2(eps_));
      f.set_attr("haff_rate", theory::haff_rate(eps_));
      f.set_attr("reference", ref_name);
      f.set_attr("clustering_threshold", threshold_);
      auto tds = f.create_dataset<double>("time", {S}, times_);
      tds.set_attr("units", "tau1");
      tds.set_attr("description", "time since the start of cooling, in initial mean free times");
      tds.make_scale("time");
      auto put = [&](const std::string& name, const std::vector<double>& v, const char* units,
                     const char* what) {
        auto ds = f.create_dataset<double>(name, {S}, v);
        ds.set_attr("units", units);
        ds.set_attr("description", what);
        ds.attach_scale(tds, 0);
      };
      const char* kLocal = "local mean free times";
      put("local_time", tl, kLocal, "t' = int_0^t sqrt(T/T1) dt (trapezoid over the samples)");
      put("local_time_stderr", tl_se, kLocal, "standard error of local_time");
      put("temperature", T, "T/T1",
          "granular temperature of the peculiar velocity (box mean subtracted)");
      put("temperature_stderr", T_se, "T/T1", "standard error of temperature");
      put("temperature_coarse", Tc, "T/T1",
          "temperature with the mean velocity of cells of ~16 disks subtracted (m/(m-1) unbiased): "
          "no flow energy");
      put("temperature_coarse_stderr", Tc_se, "T/T1", "standard error of temperature_coarse");
      put("haff_temperature", haff, "T/T1",
          "Haff's law 1/(1 + k t)^2, k = (1 - eps^2)(1 + 3 a2/16)/4");
      put("haff_local_time", haff_local, kLocal, "t'(t) of Haff's law, ln(1 + k t)/k");
      put("reference_temperature", ref, "T/T1",
          "the law the clustering onset is measured against (Haff, or the activated homogeneous "
          "ODE)");
      put("collisions_per_disk", cp, "collisions per disk", "2 C / N since the start of cooling");
      put("collisions_per_disk_stderr", cp_se, "collisions per disk",
          "standard error of collisions_per_disk");
      put("energy_dissipated", ed, "u_rms1^2 per disk (unit mass)",
          "energy lost in collisions since the start");
      put("energy_dissipated_stderr", ed_se, "u_rms1^2 per disk (unit mass)",
          "standard error of energy_dissipated");
      auto per_realization = [&](const std::string& name,
                                 const std::vector<std::vector<double>>& rows, const char* units) {
        std::vector<double> flat;
        flat.reserve(R * S);
        for (const auto& v : rows) flat.insert(flat.end(), v.begin(), v.end());
        auto ds =
            f.create_dataset<double>(name, {R, S}, flat, io::h5::DatasetOptions{false, 4, {}});
        ds.set_attr("units", units);
        return ds;
      };
      per_realization("temperature_per_realization", ratio, "T/T1").attach_scale(tds, 1);
      // The mergeable state (hardshock merge): the realizations and their other series, by
      // realization [index][sample] (samples as in /time).
      f.create_dataset<std::int64_t>("ensemble_state/index", {R}, e.index)
          .set_attr("units", "1 (realization index)");
      for (std::size_t i = 0; i < std::size(kStateSeries); ++i)
        per_realization(std::string("ensemble_state/") + kStateSeries[i].name, e.series[i + 1],
                        kStateSeries[i].units);
      f.close();
    }
    af.commit();
  }
  e.observables.write_file(dir.file("observables.h5"));

  // ------------------------------------------------------------------ summary
  nlohmann::json out;
  out["scenario"] = kName;
  out["realizations"] = R;
  add_geometry(out, g_);
  out["collision_model"] = cfg_.string("collision.model");
  out["restitution"] = eps_;
  out["duration"] = times_.back();
  out["haff_a2"] = theory::haff_a2(eps_);
  out["haff_rate"] = theory::haff_rate(eps_);
  add_ensemble_stats(out, e.scalars);
  out["haff_temperature_ratio"] = haff.back();
  out["haff_local_time"] = haff_local.back();
  out["reference"] = ref_name;
  out["reference_temperature_ratio"] = ref.back();
  out["clustering_threshold"] = threshold_;
  auto num_or_null = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  out["clustering_time"] = num_or_null(t_clust);
  out["clustering_time_local"] = num_or_null(t_clust_local);
  out["clustering_time_coarse"] = num_or_null(t_clust_coarse);
  // Largest departure from the reference in units of the ensemble stderr, and relative.
  double max_dev = 0, max_sigma = 0;
  for (std::size_t s = 0; s < S; ++s) {
    max_dev = std::max(max_dev, std::abs(T[s] / ref[s] - 1.0));
    if (T_se[s] > 0) max_sigma = std::max(max_sigma, std::abs(T[s] - ref[s]) / T_se[s]);
  }
  out["max_relative_departure"] = max_dev;
  out["max_departure_in_stderr"] = R > 1 ? nlohmann::json(max_sigma) : nlohmann::json(nullptr);
  add_totals(out, e.scalars);
  e.observables.summarize(out);
  out["per_realization"] = per_realization_json(e.index, e.scalars);
  return out;
}

}  // namespace

void check_cooling(const Config& cfg) {
  check_config<Cooling>(cfg);
}

nlohmann::json run_cooling(const Config& cfg, const RunOptions& opt, io::OutputDir& dir) {
  if (cfg.string("boundary.x") != "periodic" || cfg.string("boundary.y") != "periodic")
    throw ConfigError(
        "config key '" +
        std::string(cfg.string("boundary.x") != "periodic" ? "boundary.x" : "boundary.y") +
        "' = \"wall\" is not allowed with scenario \"cooling\": allowed periodic");
  return drive(Cooling(cfg), opt, dir);
}

nlohmann::json merge_cooling(const Config& cfg, const std::vector<std::filesystem::path>& parts,
                             io::OutputDir& dir) {
  return merge_parts(Cooling(cfg), parts, dir);
}

}  // namespace hardshock
