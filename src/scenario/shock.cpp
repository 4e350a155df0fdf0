#include "scenario/shock.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/engine_state.hpp"
#include "engine/rng.hpp"
#include "io/archive.hpp"
#include "observe/cooling_collapse.hpp"
#include "observe/observer_list.hpp"
#include "observe/strip_sampler.hpp"
#include "observe/transverse_sampler.hpp"
#include "parallel/mpi.hpp"
#include "scenario/driver.hpp"
#include "scenario/phases.hpp"
#include "scenario/shock_ensemble.hpp"
#include "scenario/thermal_cache.hpp"
#include "stats/line_fit.hpp"
#include "theory/shock.hpp"

namespace hardshock {
namespace {

// Travel of the shock front in the piston frame between two regrids by default (lambda1;
// neighbour.regrid_interval = 0). The grid moves with the piston, so the layout goes stale as
// the front runs ahead of the piston at D - u_p; the elastic Hugoniot's D bounds the real
// (relaxing, slower) front from above, so regrids come at least this often.
constexpr double kRegridFrontTravel = 2.0;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double default_regrid_interval(double up, double eta1) {
  if (!(up > 0)) return 0.0;
  const double gap = theory::elastic_shock(up, eta1).shock_speed - up;  // front speed, piston frame
  return gap > 0 ? kRegridFrontTravel / gap : kRegridFrontTravel / up;
}

// The strip fields the realization reads (kStripFieldNames order), found by name.
std::size_t strip_field(const char* name) {
  const auto it = std::find(kStripFieldNames.begin(), kStripFieldNames.end(), name);
  if (it == kStripFieldNames.end()) throw std::logic_error(std::string("no strip field ") + name);
  return static_cast<std::size_t>(it - kStripFieldNames.begin());
}
/// The fields of a strip profile the realization reads, by index.
struct StripFieldIndex {
  std::size_t count = strip_field("count"), density = strip_field("density"),
              velocity_x = strip_field("velocity_x"), temperature = strip_field("temperature");
};
constexpr bool kPistonFrame = true;  // strip_values: positions from the piston face

/// Calls a function at fixed absolute times (snapshots, grids, regrids).
class AtTimes : public SystemEvent {
 public:
  AtTimes(std::vector<double> times, std::function<void(Simulation&, std::size_t)> f)
      : times_(std::move(times)), f_(std::move(f)) {}
  double next_time() const override { return k_ < times_.size() ? times_[k_] : Simulation::kNever; }
  void execute(Simulation& sim) override { f_(sim, k_++); }
  template <class Ar>
  void serialize(Ar& ar) {  // checkpoints: how far along the times it is
    ar(k_);
  }

 private:
  std::vector<double> times_;
  std::function<void(Simulation&, std::size_t)> f_;
  std::size_t k_ = 0;
};

std::vector<double> evenly(double t0, double dt, std::size_t n) {
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = t0 + dt * static_cast<double>(k);
  return t;
}

}  // namespace

namespace {

/// scenario = "shock" on the driver (scenario/driver.hpp): thermalize with the piston at rest,
/// then drive it; the drive phase has canonical points (its regrids), where a checkpointed
/// realization saves its state and resumes from.
class Shock {
 public:
  static constexpr const char* kName = "shock";
  using Realization = ShockRealization;
  using Ensemble = ShockEnsemble;

  explicit Shock(const Config& cfg);
  const Config& config() const { return cfg_; }
  Realization prepare(std::int64_t k) const {
    Realization r;
    r.index = k;
    // The observables of observe.list over the driven phase (built before a checkpoint loads).
    r.observables = make_shock_observables(cfg_, setup_, k);
    return r;
  }
  Ensemble ensemble() const {
    Ensemble e;
    e.setup = setup_;
    return e;
  }
  void run(Realization& r, const RealizationContext& ctx) const {
    const Shock* const members[] = {this};
    Realization* const rs[] = {&r};
    run_shared(members, rs, ctx);
  }
  /// Realization ctx.index of every member m with rs[m] set, made on one trajectory: the
  /// members are of one trajectory class (shock_trajectory_class), so each one's realization
  /// is the one its own run() makes, byte for byte. The trajectory runs as long as the longest
  /// member; each member ends where its own run would (duration or stop_front_fraction) and
  /// is measured there. Checkpoints and --check: one member only.
  static void run_shared(std::span<const Shock* const> members, std::span<Realization* const> rs,
                         const RealizationContext& ctx);
  /// Whether the regrid after this run's last one would fall before its end (its run_until
  /// stops at t_th + duration + 1e-12; with duration / interval a hair below a whole number the
  /// rounding puts the next regrid there). A longer run's trajectory regrids there and this one's
  /// does not, so it cannot share (shock_trajectory_class).
  bool regrid_at_its_end() const { return regrid_ > 0 && regrid_times(1).back() <= end_stop(); }
  void absorb(Ensemble& e, const std::filesystem::path& part) const {
    e.merge(load_shock_ensemble(part.string(), cfg_));
  }
  nlohmann::json write(const Ensemble& e, io::OutputDir& dir) const {
    return write_shock_outputs(cfg_, e, dir);
  }

 private:
  struct Leg;
  /// Per sample: the shock front, the peak temperature and the temperature at the piston
  /// (NaN for the samples a halted run did not take).
  void add_series(Realization& r, std::size_t taken) const;
  /// The realization's scalars measured on its strips at the end (and its own late D).
  void add_end_state(Realization& r, std::size_t taken) const;
  /// Particle frames at sampling.snapshot_times, coarse 2D grids at sampling.grid_times (the
  /// first sampling.snapshot_realizations realizations only).
  AtTimes snapshot_taker(Realization& r) const;
  AtTimes grid_taker(Realization& r) const;
  TransverseSampler transverse_sampler() const;
  /// Its regrids (engine times): every regrid_ from the piston start while within its duration,
  /// and `beyond` more after them; none without regrids.
  std::vector<double> regrid_times(std::size_t beyond = 0) const {
    if (!(regrid_ > 0)) return {};
    return evenly(t_th_ + regrid_, regrid_, static_cast<std::size_t>(duration_ / regrid_) + beyond);
  }
  /// The engine time its run_until ends at when it runs its whole duration.
  double end_stop() const { return t_th_ + duration_ + 1e-12; }

  const Config& cfg_;
  SystemGeometry g_;
  ShockSetup setup_;
  double up_, t_th_, duration_, dt_, w_;
  std::size_t samples_;
  double regrid_;  // tau1 between regrids (0: none)
  std::int64_t snapshot_realizations_;
  double gcell_, ustar_, stop_fraction_;
  double min_count_;  // half the disks a strip holds at the initial density
  ReferenceState ref_;
  double bin_;  // density profile bins of the regrids (lambda1)
  StripFieldIndex field_;
};

Shock::Shock(const Config& cfg)
    : cfg_(cfg),
      g_(geometry_from(cfg)),
      setup_(ShockSetup::from(cfg)),
      up_(cfg.real("piston.speed")),
      t_th_(cfg.real("run.thermalize")),
      duration_(setup_.duration),
      dt_(cfg.real("sampling.interval")),
      w_(cfg.real("sampling.strip_width")),
      samples_(setup_.samples),
      snapshot_realizations_(cfg.integer("sampling.snapshot_realizations")),
      gcell_(cfg.real("sampling.grid_cell")),
      ustar_(cfg.real("collision.threshold")),
      stop_fraction_(cfg.real("run.stop_front_fraction")),
      min_count_(0.5 * g_.number_density * w_ * g_.ly),
      ref_{g_.number_density, g_.packing_fraction, 0.5, g_.ly},
      bin_(std::max(4 * g_.diameter, 0.5)) {
  // Regrids (tau1 apart): by default whenever the elastic shock front has moved 2 lambda1 in
  // the piston frame (0.185 tau1 in the headline case, 1.9 tau1 at u_p = 1). None with the
  // piston at rest.
  const double regrid_set = cfg.real("neighbour.regrid_interval");
  regrid_ = regrid_set > 0 ? regrid_set : default_regrid_interval(up_, g_.packing_fraction);
}

AtTimes Shock::snapshot_taker(Realization& r) const {
  std::vector<double> times;
  if (r.index < snapshot_realizations_)  // the first realizations of the whole ensemble
    for (double t : cfg_.reals("sampling.snapshot_times"))
      if (t <= duration_) times.push_back(t_th_ + t);
  return AtTimes(std::move(times), [this, &r](Simulation& s, std::size_t) {
    ShockFrame f{s.time() - t_th_, s.piston_position(), {}, {}, {}, {}};
    for (const Disk& a : s.disks()) {
      f.x.push_back(a.x);
      f.y.push_back(a.y);
      f.vx.push_back(a.vx);
      f.vy.push_back(a.vy);
    }
    r.frames.push_back(std::move(f));
  });
}

AtTimes Shock::grid_taker(Realization& r) const {
  std::vector<double> times;
  if (r.index < snapshot_realizations_)
    for (double t : cfg_.reals("sampling.grid_times"))
      if (t <= duration_) times.push_back(t_th_ + t);
  return AtTimes(std::move(times), [this, &r](Simulation& s, std::size_t) {
    ShockGrid gr{s.time() - t_th_,
                 static_cast<std::size_t>(std::ceil(g_.lx / gcell_)),
                 static_cast<std::size_t>(std::ceil(g_.ly / gcell_)),
                 {},
                 {},
                 {}};
    std::vector<double> cnt(gr.nx * gr.ny, 0.0), sx(cnt), sy(cnt);
    for (const Disk& a : s.disks()) {
      const auto i =
          std::min<std::size_t>(gr.nx - 1, static_cast<std::size_t>(std::max(0.0, a.x / gcell_)));
      const auto j =
          std::min<std::size_t>(gr.ny - 1, static_cast<std::size_t>(std::max(0.0, a.y / gcell_)));
      cnt[j * gr.nx + i] += 1;
      sx[j * gr.nx + i] += a.vx;
      sy[j * gr.nx + i] += a.vy;
    }
    const double per_cell = g_.number_density * gcell_ * gcell_;
    gr.density.resize(cnt.size());
    gr.ux.assign(cnt.size(), kNaN);
    gr.uy.assign(cnt.size(), kNaN);
    for (std::size_t c = 0; c < cnt.size(); ++c) {
      gr.density[c] = cnt[c] / per_cell;
      if (cnt[c] > 0) {
        gr.ux[c] = sx[c] / cnt[c];
        gr.uy[c] = sy[c] / cnt[c];
      }
    }
    r.grids.push_back(std::move(gr));
  });
}

TransverseSampler Shock::transverse_sampler() const {
  // Packing fraction per disk in one transverse cell (w x Ly/ny): eta = count * this.
  const double cell_h = g_.ly / std::max(2.0, std::floor(g_.ly / gcell_));
  return TransverseSampler(t_th_, dt_, samples_, w_, gcell_, g_.lx, g_.ly, up_, min_count_,
                           g_.packing_fraction / (g_.number_density * w_ * cell_h));
}

/// One member's part of a shared drive: its samplers and takers on the trajectory, and where
/// its own run would stop.
struct Shock::Leg {
  Leg(const Shock& shock, Realization& realization)
      : s(shock),
        r(realization),
        strips(s.t_th_, s.dt_, s.samples_, s.w_, s.g_.lx),
        transverse(s.transverse_sampler()),
        snapper(s.snapshot_taker(r)),
        gridder(s.grid_taker(r)) {}
  const Shock& s;
  Realization& r;
  StripSampler strips;
  TransverseSampler transverse;
  AtTimes snapper, gridder;
  std::size_t chunk = 0;  // with run.stop_front_fraction: the sample the run is checked after
  bool done = false;

  /// Sample by sample while it may halt on the front (stop_front_fraction), then its end.
  bool checking_front() const { return s.stop_fraction_ > 0 && chunk < s.samples_; }
  double next_stop() const {
    return checking_front() ? s.t_th_ + static_cast<double>(chunk) * s.dt_ + 1e-9 * s.dt_
                            : s.end_stop();
  }
  /// Whether the front (lab frame) has passed stop_front_fraction of the box at sample chunk.
  bool front_passed(const Simulation& sim) const {
    std::vector<double> u, cnt;
    strip_values(strips.record(), chunk, s.ref_, s.w_, kPistonFrame, s.field_.velocity_x, u);
    strip_values(strips.record(), chunk, s.ref_, s.w_, kPistonFrame, s.field_.count, cnt);
    const double front = shock_front(u, cnt, s.up_, s.w_, s.min_count_);
    return std::isfinite(front) && front + sim.piston_position() > s.stop_fraction_ * s.g_.lx;
  }
};

void Shock::run_shared(std::span<const Shock* const> members, std::span<Realization* const> rs,
                       const RealizationContext& ctx) {
  std::size_t lead_m = members.size();  // the member running longest: its regrids and watch
  for (std::size_t m = 0; m < members.size(); ++m)
    if (rs[m] && (lead_m == members.size() || members[m]->duration_ > members[lead_m]->duration_))
      lead_m = m;
  if (lead_m == members.size()) return;
  const Shock& lead = *members[lead_m];
  const std::int64_t k = ctx.index;
  Checkpoint* const ck = ctx.checkpoint();
  if ((ck || ctx.options.check) && members.size() != 1)
    throw std::logic_error("Shock::run_shared: checkpoints and --check take one member");
  auto start = std::chrono::steady_clock::now();
  auto sim = make_simulation(lead.cfg_, ctx.seed);
  // Times in a collapse message: since the piston started (negative in the thermalization).
  CollapseGuard guard =
      make_collapse_guard(lead.cfg_, lead.g_.n, lead.t_th_, "realization " + std::to_string(k));
  sim->set_observer(&guard);
  // Thermalization (and a piston phase without regrids) has no canonical points: it can only
  // stop, and a resume starts the realization over.
  PhaseWatch watch(ctx, 0.0, lead.t_th_ + lead.duration_, lead.dt_, lead.dt_, kName);
  std::deque<Leg> legs;  // (a deque: the system events point into its elements)
  for (std::size_t m = 0; m < members.size(); ++m)
    if (rs[m]) legs.emplace_back(*members[m], *rs[m]);
  // Checkpoints are taken at canonical points (scenario/checkpoint.hpp): the regrids.
  const double t_th = lead.t_th_, regrid = lead.regrid_, bin = lead.bin_;
  std::function<void(Simulation&)> at_canonical = [](Simulation&) {};
  AtTimes regridder(lead.regrid_times(), [&](Simulation& s, std::size_t) {
    s.regrid_profile(bin);
    at_canonical(s);
  });
  double e0 = 0.0;
  VelocityMoments thermalized;  // at the end of the thermalization
  // The realization's state beyond the engine, in one visitor for saving and loading (one
  // member: see above).
  Leg& one = legs.front();
  auto state = [&](auto& ar) {
    double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ar(e0, thermalized.kurtosis, thermalized.kurtosis_stderr, one.chunk, wall, watch.audit,
       one.strips, one.transverse, regridder, one.snapper, one.gridder, one.r.frames, one.r.grids);
    serialize_observables(ar, one.r.observables);
    if constexpr (std::decay_t<decltype(ar)>::loading)
      start = std::chrono::steady_clock::now() -
              std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                  std::chrono::duration<double>(wall));
  };
  CheckpointCadence cadence;
  if (ck && regrid > 0)
    at_canonical = [&](Simulation& s) {
      if (!cadence.due(*ck)) return;
      io::OutArchive ar;
      ar(s.save_state());
      state(ar);
      ck->save_partial(k, ar);
      cadence.saved();
      throw_if_stopped();
    };
  std::optional<io::InArchive> resumed;
  if (ck) resumed = ck->load_partial(k);
  if (resumed) {
    EngineState es;
    (*resumed)(es);
    sim->load_state(es);
    state(*resumed);
    resumed->expect_end();
  } else {
    // ---- phase 1: thermalize, the piston at rest (through the thermal cache only when the
    // regrid below follows: the cache's exactness rests on that rebuild)
    const Thermalized th = regrid > 0 ? thermalize_cached(*sim, t_th, watch, ctx, lead.cfg_)
                                      : thermalize(*sim, t_th, watch);
    e0 = th.kinetic_energy;
    thermalized = th.moments;
    sim->set_piston_speed(lead.up_);
    if (regrid > 0) {
      sim->regrid_profile(bin);
      at_canonical(*sim);
    }
  }
  // ---- phase 2: drive the piston, each member observing until its own end. The lists keep
  // every member's events in the order its own run has them (its samplers, the regrids, its
  // takers, the watchers, its observables), so ties fall as they would alone; the observers
  // never change the trajectory (Simulation::disks()).
  std::vector<CollisionObserver*> watching;
  std::vector<SystemEvent*> sys;
  std::optional<ObserverList> observers;
  auto attach = [&] {
    watching.clear();
    sys.clear();
    for (Leg& l : legs)
      if (!l.done) {
        watching.push_back(&l.strips);
        sys.push_back(&l.strips);
        sys.push_back(&l.transverse);
      }
    watching.push_back(&guard);
    sys.push_back(&regridder);
    for (Leg& l : legs)
      if (!l.done) {
        sys.push_back(&l.snapper);
        sys.push_back(&l.gridder);
      }
    sys.push_back(&watch.audit);
    sys.push_back(&watch.progress);
    for (Leg& l : legs)
      if (!l.done)
        for (const auto& o : l.r.observables) {
          if (CollisionObserver* c = o->collision_observer()) watching.push_back(c);
          if (SystemEvent* e = o->system_event()) sys.push_back(e);
        }
    if (regrid <= 0) sys.push_back(&watch.stop);
    observers.emplace(watching);
    sim->set_observer(&*observers);
  };
  auto finish = [&](Leg& l, std::size_t taken) {
    Realization& r = l.r;
    if (ctx.options.check) watch.audit.execute(*sim);
    for (const auto& o : r.observables) o->finish(*sim);
    const auto& c = sim->counters();
    const double e1 = sim->kinetic_energy();
    r.strips = l.strips.take();
    r.strips.truncate(taken);  // a halted run's untaken samples: freed (kept results stay small)
    r.transverse = l.transverse.take();
    l.s.add_series(r, taken);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    auto& sc = r.scalars;
    sc["collisions"] = static_cast<double>(c.collisions);
    sc["activated_collisions"] = static_cast<double>(c.activated_collisions);
    sc["energy_dissipated"] = c.energy_dissipated;
    sc["piston_work"] = c.piston_work;
    sc["energy_residual"] = (e1 - e0 + c.energy_dissipated - c.piston_work) / std::max(e1, e0);
    sc["wall_seconds"] = wall;
    sc["collisions_per_second"] = static_cast<double>(c.collisions) / std::max(wall, 1e-9);
    sc["overlap_problems"] = static_cast<double>(watch.audit.problems());
    add_thermalized_scalars(sc, Thermalized{.kinetic_energy = e0, .moments = thermalized});
    l.s.add_end_state(r, taken);
    for (const auto& o : r.observables) o->scalars(sc);
    l.done = true;
  };
  attach();
  for (;;) {
    double t_stop = Simulation::kNever;
    for (const Leg& l : legs)
      if (!l.done) t_stop = std::min(t_stop, l.next_stop());
    if (t_stop == Simulation::kNever) break;  // every member has finished
    sim->run_until(t_stop, sys);
    bool finished = false;
    for (Leg& l : legs) {
      if (l.done || l.next_stop() != t_stop) continue;
      if (!l.checking_front()) {
        finish(l, l.s.samples_);
        finished = true;
      } else if (!l.front_passed(*sim)) {
        ++l.chunk;
      } else if (l.chunk + 1 < l.s.samples_) {  // halted: the samples after it are not taken
        finish(l, l.chunk + 1);
        finished = true;
      } else {
        l.chunk = l.s.samples_;  // halted at the last sample: it runs to its end as if not
      }
    }
    if (finished) attach();
  }
}

void Shock::add_series(Realization& r, std::size_t taken) const {
  std::vector<double> u, cnt, T;
  for (std::size_t s = 0; s < samples_; ++s) {
    if (s >= taken) {
      r.front.push_back(kNaN);
      r.peak_t.push_back(kNaN);
      r.piston_t.push_back(kNaN);
      continue;
    }
    strip_values(r.strips, s, ref_, w_, kPistonFrame, field_.velocity_x, u);
    strip_values(r.strips, s, ref_, w_, kPistonFrame, field_.count, cnt);
    strip_values(r.strips, s, ref_, w_, kPistonFrame, field_.temperature, T);
    r.front.push_back(shock_front(u, cnt, up_, w_, min_count_));
    double peak = kNaN;
    for (double v : T)
      if (std::isfinite(v) && !(v <= peak)) peak = v;
    r.peak_t.push_back(peak);
    r.piston_t.push_back(T.empty() ? kNaN : T[0]);
  }
}

void Shock::add_end_state(Realization& r, std::size_t taken) const {
  auto& sc = r.scalars;
  // Late shock speed of this realization (lab frame: distance from piston + piston path).
  std::vector<double> lab(samples_);
  for (std::size_t s = 0; s < samples_; ++s) lab[s] = r.front[s] + up_ * r.strips.time[s];
  bool reached = false;
  const std::size_t from = fit_window(lab, g_.lx, reached);
  sc["shock_speed"] = stats::fit_line(r.strips.time, lab, from, r.strips.time.size()).slope;
  sc["front_reached_far_wall"] = reached ? 1.0 : 0.0;
  // End state next to the piston and on the plateau between piston and shock (final sample).
  std::vector<double> rho, T;
  strip_values(r.strips, taken - 1, ref_, w_, kPistonFrame, field_.density, rho);
  strip_values(r.strips, taken - 1, ref_, w_, kPistonFrame, field_.temperature, T);
  sc["end_time"] = r.strips.time[taken - 1];
  sc["density_ratio_piston"] = rho[0];
  // T next to the piston (u_rms1^2; T1 = 1/2) over E_A = u*^2 / 2.
  sc["piston_kinetic_energy_over_activation"] =
      ustar_ > 0 ? (0.5 * T[0]) / (0.5 * ustar_ * ustar_) : kNaN;
  const double front = r.front[taken - 1];
  double pr = 0, pt = 0, pn = 0;
  if (std::isfinite(front))
    // The plateau: gas shocked in the second half of the run, clear of the formation layer
    // at the piston (shocked while the shock was still forming) and of the front itself.
    for (auto s = static_cast<std::size_t>(0.4 * front / w_);
         (static_cast<double>(s) + 1) * w_ < 0.8 * front; ++s) {
      if (!std::isfinite(T[s])) continue;
      pr += rho[s];
      pt += T[s];
      pn += 1;
    }
  sc["post_shock_density_ratio"] = pn > 0 ? pr / pn : kNaN;
  sc["post_shock_temperature_ratio"] = pn > 0 ? pt / pn : kNaN;
}

}  // namespace

void check_shock(const Config& cfg) {
  check_config<Shock>(cfg);
}

nlohmann::json run_shock(const Config& cfg, const RunOptions& opt, io::OutputDir& dir) {
  return drive(Shock(cfg), opt, dir);
}

nlohmann::json merge_shock(const Config& cfg, const std::vector<std::filesystem::path>& parts,
                           io::OutputDir& dir) {
  return merge_parts(Shock(cfg), parts, dir);
}

std::string shock_trajectory_class(const Config& cfg) {
  std::string material;
  if (Shock(cfg).regrid_at_its_end())  // a class of its own: where it ends is not neutral here
    material += "ends at a regrid: run.duration = " + cfg.flat().at("run.duration") +
                ", run.piston_displacement = " + cfg.flat().at("run.piston_displacement") + "\n";
  for (const auto& [key, value] : cfg.flat())
    if (!key_in(kTrajectoryNeutralKeys, key)) material += key + " = " + value + "\n";
  return material;
}

std::vector<std::size_t> run_shock_groups(const std::vector<std::vector<SharedShockRun>>& groups,
                                          const RunOptions& opt, const SharedRunDone& done) {
  if (opt.checkpoint || opt.check || parallel::size() != 1 || opt.first_realization != 0 ||
      opt.end_realization >= 0)
    throw std::logic_error(
        "run_shock_groups: no checkpoints, --check, realization ranges or MPI ranks");
  struct Group {
    const std::vector<SharedShockRun>* runs = nullptr;
    std::vector<Shock> members;
    std::vector<std::int64_t> realizations;
    std::vector<ShockEnsemble> ensembles;
    std::uint64_t seed = 0;
    std::int64_t first_task = 0, tasks = 0;  // its realizations in the pool: [first, first + tasks)
    std::atomic<bool> collapsed{false};
  };
  std::deque<Group> gs;  // (not movable: the atomic)
  std::int64_t total = 0;
  for (const auto& runs : groups) {
    Group& g = gs.emplace_back();
    g.runs = &runs;
    g.members.reserve(runs.size());
    for (const SharedShockRun& run : runs) {
      if (shock_trajectory_class(run.cfg) != shock_trajectory_class(runs.front().cfg))
        throw std::logic_error("run_shock_groups: a group mixes trajectory classes");
      const Shock& m = g.members.emplace_back(run.cfg);
      g.realizations.push_back(run.cfg.integer("run.realizations"));
      g.ensembles.push_back(m.ensemble());
      g.tasks = std::max(g.tasks, g.realizations.back());
    }
    g.seed = static_cast<std::uint64_t>(runs.empty() ? 0 : runs.front().cfg.integer("run.seed"));
    g.first_task = total;
    total += g.tasks;
  }
  struct Task {
    Group* group = nullptr;
    std::int64_t k = 0;
    std::vector<std::optional<ShockRealization>> rs;  // per member (none: beyond its count)
  };
  auto one = [&](std::int64_t t) {
    std::size_t q = 0;
    while (t >= gs[q].first_task + gs[q].tasks) ++q;
    Group& g = gs[q];
    Task task{.group = &g, .k = t - g.first_task, .rs = {}};
    if (g.collapsed) return task;  // skipped: its runs are made again alone
    task.rs.resize(g.members.size());
    std::vector<const Shock*> members;
    std::vector<ShockRealization*> rs;
    for (std::size_t m = 0; m < g.members.size(); ++m) {
      if (task.k < g.realizations[m]) task.rs[m] = g.members[m].prepare(task.k);
      members.push_back(&g.members[m]);
      rs.push_back(task.rs[m] ? &*task.rs[m] : nullptr);
    }
    try {
      Shock::run_shared(
          members, rs,
          RealizationContext{.index = task.k,
                             .seed = realization_seed(g.seed, static_cast<std::uint64_t>(task.k)),
                             .options = opt});
    } catch (const InelasticCollapseError&) {
      g.collapsed = true;
      task.rs.clear();
    }
    return task;
  };
  // Folded in pool order, that is per group in realization order; a group's runs are written
  // when its last realization is folded (under the pool's lock: one writer at a time).
  run_ensemble_ordered<Task>(0, total, opt.jobs, one, [&](Task&& task) {
    Group& g = *task.group;
    if (g.collapsed) return;
    for (std::size_t m = 0; m < task.rs.size(); ++m)
      if (task.rs[m]) g.ensembles[m].fold(std::move(*task.rs[m]));
    if (task.k + 1 < g.tasks) return;
    for (std::size_t m = 0; m < g.members.size(); ++m) {
      const SharedShockRun& run = (*g.runs)[m];
      io::OutputDir dir(run.out);
      nlohmann::json summary = g.members[m].write(g.ensembles[m], dir);
      g.ensembles[m] = ShockEnsemble{};  // written: its memory back
      done(run, dir, std::move(summary));
    }
  });
  std::vector<std::size_t> collapsed;
  for (std::size_t q = 0; q < gs.size(); ++q)
    if (gs[q].collapsed) collapsed.push_back(q);
  return collapsed;
}

}  // namespace hardshock
