#include "scenario/equilibrium.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "observe/equilibrium_sampler.hpp"
#include "observe/observable_set.hpp"
#include "observe/observer_list.hpp"
#include "scenario/driver.hpp"
#include "scenario/phases.hpp"
#include "scenario/summary_stats.hpp"

namespace hardshock {

namespace {

/// scenario = "equilibrium" on the driver (scenario/driver.hpp): thermalize, then measure.
class Equilibrium {
 public:
  static constexpr const char* kName = "equilibrium";
  /// One realization's result: its scalars and its observables' states (ObservableSet::save).
  struct Realization {
    std::int64_t index = 0;
    Scalars scalars;
    std::vector<std::string> observables;
    template <class Ar>
    void serialize(Ar& ar) {  // checkpoints (done_K.bin; io/archive.hpp)
      ar(scalars, observables);
    }
  };
  struct Ensemble {
    std::vector<std::int64_t> index;
    std::vector<Scalars> scalars;
    ObservableSet observables;
    void fold(Realization&& r) {
      index.push_back(r.index);
      scalars.push_back(std::move(r.scalars));
      observables.merge_saved(r.observables);
    }
  };

  explicit Equilibrium(const Config& cfg)
      : cfg_(cfg),
        g_(geometry_from(cfg)),
        t_th_(cfg.real("run.thermalize")),
        dur_(cfg.real("run.duration")),
        dt_(cfg.real("sampling.interval")),
        measurement_(observable_setup(cfg, g_, t_th_, dur_)) {}
  const Config& config() const { return cfg_; }
  Realization prepare(std::int64_t k) const { return Realization{.index = k}; }
  /// Built first: a bad observe.* key is a ConfigError before any realization runs.
  Ensemble ensemble() const {
    return Ensemble{.observables = ObservableSet(cfg_, kName, measurement_)};
  }
  void run(Realization& r, const RealizationContext& ctx) const;
  void absorb(Ensemble& e, const std::filesystem::path& part) const;
  nlohmann::json write(const Ensemble& e, io::OutputDir& dir) const;

 private:
  const Config& cfg_;
  SystemGeometry g_;
  double t_th_, dur_, dt_;
  ObservableSetup measurement_;
};

void Equilibrium::run(Realization& r, const RealizationContext& ctx) const {
  auto sim = make_simulation(cfg_, ctx.seed);
  CollapseGuard guard =
      make_collapse_guard(cfg_, g_.n, 0.0, "realization " + std::to_string(ctx.index));
  sim->set_observer(&guard);
  const auto start = std::chrono::steady_clock::now();
  // No canonical points here: a stop abandons the realization, which a resume starts over.
  PhaseWatch watch(ctx, 0.0, t_th_ + dur_, dt_, dt_, kName);
  // ---- phase 1: thermalize
  const Thermalized th = thermalize(*sim, t_th_, watch);
  // ---- phase 2: measure
  const auto measure_start = std::chrono::steady_clock::now();
  EquilibriumSampler sampler(t_th_, dt_);
  // The observables only read the run: with them or without, every other output is the same.
  ObservableSet observables(cfg_, kName, measurement_);
  std::vector<SystemEvent*> sys = {&sampler, &watch.audit, &watch.progress, &watch.stop};
  std::vector<CollisionObserver*> observers = {&guard};
  observables.add_hooks(sys, observers);
  ObserverList all_observers(observers);
  if (observers.size() > 1) sim->set_observer(&all_observers);
  sim->run_until(t_th_ + dur_, sys);
  const double measure_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - measure_start).count();
  sampler.sample(*sim);  // the final state too
  observables.finish(*sim);
  sim->set_observer(&guard);
  if (ctx.options.check) watch.audit.execute(*sim);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto& c = sim->counters();
  const double n = static_cast<double>(g_.n);
  const double area = g_.lx * g_.ly;
  const double T = sampler.temperature();
  const double u_rms = std::sqrt(2.0 * T);
  const double p = g_.number_density * T + c.virial / (2.0 * area * dur_);
  const double omega_b =
      std::sqrt(2.0 * std::numbers::pi) * g_.diameter * g_.number_density * u_rms;
  const double coll_rate = 2.0 * static_cast<double>(c.collisions) / (n * dur_);
  const double e1 = sim->kinetic_energy();
  Scalars& s = r.scalars;
  s["collisions"] = static_cast<double>(c.collisions);
  s["activated_collisions"] = static_cast<double>(c.activated_collisions);
  s["energy_dissipated"] = c.energy_dissipated;
  s["events"] = static_cast<double>(c.events);
  s["wall_seconds"] = wall;
  // Wall-clock rates (summary_stats.hpp, kWallClockScalars): the whole realization, and the
  // measurement's engine time alone (its wall time less the system events': syncs, samplers).
  const double system_wall = std::min(sim->profile().system_seconds, measure_wall);
  s["collisions_per_second"] =
      static_cast<double>(th.collisions + c.collisions) / std::max(wall, 1e-9);
  s["engine_collisions_per_second"] =
      static_cast<double>(c.collisions) / std::max(measure_wall - system_wall, 1e-9);
  s["sampling_fraction"] = measure_wall > 0 ? system_wall / measure_wall : 0.0;
  s["temperature"] = T;
  s["compressibility"] = p / (g_.number_density * T);
  s["collision_frequency_ratio"] = coll_rate / omega_b;
  s["velocity_kurtosis"] = sampler.kurtosis();
  add_thermalized_scalars(s, th);
  s["activated_fraction"] =
      c.collisions ? static_cast<double>(c.activated_collisions) / c.collisions : 0.0;
  // Energy bookkeeping: final - initial + dissipated - piston work, relative to the initial.
  const double e0 = th.kinetic_energy;
  s["energy_residual"] = (e1 - e0 + c.energy_dissipated - c.piston_work) / e0;
  s["max_momentum_per_disk"] = sampler.max_momentum();
  s["overlap_problems"] = static_cast<double>(watch.audit.problems());
  s["bytes_per_disk"] = static_cast<double>(sim->bytes_per_disk());
  observables.scalars(s);
  r.observables = observables.save();
}

void Equilibrium::absorb(Ensemble& e, const std::filesystem::path& part) const {
  auto [index, scalars] = read_part_table(part);
  merge_in_order(e.scalars, std::move(scalars), merge_index(e.index, index));
  if (!e.observables.empty()) e.observables.merge_file(part / "observables.h5");
}

nlohmann::json Equilibrium::write(const Ensemble& e, io::OutputDir& dir) const {
  e.observables.write_file(dir.file("observables.h5"));
  nlohmann::json out;
  out["scenario"] = kName;
  out["realizations"] = e.scalars.size();
  add_geometry(out, g_);
  add_ensemble_stats(out, e.scalars);
  add_totals(out, e.scalars);
  out["activated_fraction"] = activated_fraction(e.scalars);
  e.observables.summarize(out);
  out["per_realization"] = per_realization_json(e.index, e.scalars);
  return out;
}

}  // namespace

void check_equilibrium(const Config& cfg) {
  check_config<Equilibrium>(cfg);
}

nlohmann::json run_equilibrium(const Config& cfg, const RunOptions& opt, io::OutputDir& dir) {
  return drive(Equilibrium(cfg), opt, dir);
}

nlohmann::json run_equilibrium(const Config& cfg, const RunOptions& opt) {
  // The outputs go to a scratch directory that is removed (one process: under MPI every rank
  // would need the same one).
  static std::atomic<int> calls{0};
  io::OutputDir scratch(
      std::filesystem::temp_directory_path() /
      ("hardshock_equilibrium_" + std::to_string(::getpid()) + "_" + std::to_string(calls++)));
  return drive(Equilibrium(cfg), opt, scratch);
}

nlohmann::json merge_equilibrium(const Config& cfg, const std::vector<std::filesystem::path>& parts,
                                 io::OutputDir& dir) {
  return merge_parts(Equilibrium(cfg), parts, dir);
}

}  // namespace hardshock
