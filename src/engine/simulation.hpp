#pragma once
// The event-driven engine. One future event per disk in a calendar queue; events come in the
// kinds of DynamO's split, each with a predict and an execute:
//   pair   (disk–disk collision)           predict: scan/earliest execute: execute_pair
//   local  (disk–wall, disk–piston)        predict: wall_time     execute: execute_wall
//   global (cell crossing of the grid)     predict: in schedule   execute: execute_crossing
//   system (sampling, regrid, halt, ...)   SystemEvent::next_time / SystemEvent::execute
// Disks are never advanced: each stores its position extrapolated to engine time 0, so its
// position at time t is x0 + v t (a velocity change re-anchors x0). Stale pair events are
// dropped lazily by event stamps: a pair prediction is stale once its partner's velocity has
// changed after it. The clock is rebased every 16 tau1 (at fixed marks,
// never at system events) so |v t| stays small and long runs keep precision.
//
// Performance (see bench/bench_engine.cpp): the pair test is vectorised (SSE2 always, AVX2 or
// AVX-512F when the CPU has them, bit-identical results whichever runs; a vector group with no
// approaching hit skips the square root and division), candidates are gathered
// from fixed-capacity cell slot blocks, the per-disk state is two 32-byte records, disks are
// renumbered in cell order every 32 events per disk (callers always see their own order), and
// the loop prefetches the coming events' data up to four stages ahead (records; the cell record
// and the partner's bookkeeping; cells; candidates), as deep as pays on this machine: timed
// trials on the run itself pick the depth (engine/prefetch_tuner.hpp). A crowded cell spills
// beyond its slot block into a short side list rather than growing every block.
//
// Units: lengths lambda1, speeds u_rms1, times tau1, unit mass.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

#include "engine/cell_grid.hpp"
#include "engine/event_queue.hpp"
#include "engine/huge_pages.hpp"
#include "engine/prefetch_tuner.hpp"
#include "physics/collision_rules.hpp"

namespace hardshock {

/// Vector width of the pair test (earliest collision among a cell neighbourhood's candidates):
/// baseline is SSE2 on x86-64 (scalar elsewhere), then 4 and 8 lanes.
enum class PairKernel : std::uint8_t { kBaseline = 0, kAvx2 = 1, kAvx512 = 2 };

struct Disk {
  double x, y, vx, vy;  ///< position at time t, velocity
  double t;             ///< local time of this disk (engine clock)
  std::uint32_t count;  ///< event stamp of the last velocity change (0 right after a grid rebuild)
  std::int32_t cell;
};

/// The box and its boundaries. The -x wall may be a piston moving at constant speed along +x.
struct Boundaries {
  double lx = 1, ly = 1;
  bool periodic_x = false, periodic_y = false;
  double piston_x = 0.0;  ///< piston face position at engine time piston_t (lambda1)
  double piston_t = 0.0;
  double piston_u = 0.0;  ///< piston speed (u_rms1)
  double piston_position(double t) const { return piston_x + piston_u * (t - piston_t); }
};

/// Running totals the engine keeps for every run (since construction or the last reset).
struct EngineCounters {
  std::uint64_t collisions = 0;            ///< disk–disk
  std::uint64_t activated_collisions = 0;  ///< impacts the rule marked activated
  std::uint64_t wall_collisions = 0;
  std::uint64_t piston_collisions = 0;
  std::uint64_t cell_crossings = 0;
  std::uint64_t stale_events = 0;
  std::uint64_t roundoff_kicks = 0;  ///< impacts below round-off, pushed apart (see execute_pair)
  std::uint64_t events = 0;
  double energy_dissipated = 0.0;  ///< sum (1-e^2) gn^2 / 4 (unit mass, u_rms1^2)
  double virial = 0.0;             ///< sum over collisions of d |J|, |J| = (1+e)|gn|/2
  double piston_work = 0.0;        ///< kinetic energy given to the gas by the piston
};

/// What the events were spent on, for tuning (bench_engine prints it): the kinds of events the
/// counters above do not split, and the work per event. Every event is exactly one of
/// collisions, receding, stale_events, cell_crossings, wall_collisions, piston_collisions,
/// idle (tested). Not part of a checkpoint: counted since construction, the last
/// reset_counters() or load_state().
struct EventProfile {
  std::uint64_t receding = 0;  ///< pair events whose pair no longer approached (no impact)
  std::uint64_t idle = 0;      ///< events with nothing pending (a disk with no future event)
  std::uint64_t crossing_repredictions = 0;  ///< crossings whose cached pair was stale: full scan
  std::uint64_t full_scans = 0;              ///< predictions over every neighbour image
  std::uint64_t fresh_scans = 0;  ///< crossing scans of the newly neighbouring images only
  std::uint64_t pair_tests = 0;   ///< candidates tested in all those scans (self padding not)
  /// System events run (sampling, watchers, regrids, ...; not particle events) and the wall time
  /// they took with the sync of every disk before each (seconds; a clock reading, so not
  /// deterministic): what observing costs a run, beside the engine's own time.
  std::uint64_t system_events = 0;
  double system_seconds = 0;
};

/// What a collision observer is told about one disk–disk impact.
struct PairImpact {
  double time;         ///< absolute time (tau1)
  double x, y;         ///< contact point (lambda1)
  double gn;           ///< |g_n| (u_rms1)
  double restitution;  ///< e applied
  bool activated;
  double dissipated;  ///< energy lost (unit mass, u_rms1^2)
  double impulse;     ///< |J| on one disk
  std::int32_t i, j;  ///< the two disks
};

class CollisionObserver {
 public:
  virtual ~CollisionObserver() = default;
  virtual void on_pair(const PairImpact& impact) = 0;
  /// A table the observer touches at every impact of a disk: the record of caller's disk k at
  /// base + k * stride. The engine prefetches the two records of a coming impact with the disks'
  /// own (in a large system they are a cache miss each otherwise). None by default; it must
  /// stay where it is while the observer is set.
  struct PerDisk {
    const unsigned char* base = nullptr;
    std::size_t stride = 0;
  };
  virtual PerDisk per_disk() const { return {}; }
};

class Simulation;
struct EngineState;  // engine/engine_state.hpp

/// A scheduled "system" event: sampling, regridding, piston start, checkpoints.
class SystemEvent {
 public:
  virtual ~SystemEvent() = default;
  /// Absolute time (tau1) of the next occurrence, or +inf for none.
  virtual double next_time() const = 0;
  /// Runs at that time with every disk synchronised to it.
  virtual void execute(Simulation& sim) = 0;
};

class Simulation {
 public:
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  /// Target mean number of disks per neighbour cell when none is given: 0 = automatic, from
  /// the packing fraction (CellGrid::auto_occupancy; per slab for regrid_profile).
  static constexpr double kDefaultCellOccupancy = 0.0;

  /// Disks must be inside the box and not overlap; diameter in lambda1. cell_occupancy is the
  /// target mean number of disks per neighbour cell (<= 0: automatic).
  Simulation(std::vector<Disk> disks, double diameter, const Boundaries& box, CollisionRule rule,
             double cell_occupancy = kDefaultCellOccupancy);

  /// Runs events up to absolute time t_end (tau1), executing system events on the way;
  /// all disks are synchronised to t_end on return.
  void run_until(double t_end, std::span<SystemEvent* const> system_events = {});

  /// Absolute time now (tau1).
  double time() const { return origin_ + now_; }
  /// Disks in the caller's order, as of the last sync() (run_until and system events call it;
  /// it only copies the state out, so observing never changes a run).
  const std::vector<Disk>& disks() const { return disks_; }
  void sync();

  /// Sets the piston speed from now on (u_rms1) and re-predicts; a grid moving with the piston
  /// (regrid_profile) is rebuilt in the new piston frame.
  void set_piston_speed(double u);
  double piston_position() const { return box_.piston_position(now_); }
  const Boundaries& boundaries() const { return box_; }
  double diameter() const { return diameter_; }
  const EngineCounters& counters() const { return counters_; }
  void reset_counters() {
    counters_ = {};
    profile_ = {};
  }
  const EventProfile& profile() const { return profile_; }
  void set_observer(CollisionObserver* obs) {
    observer_ = obs;
    observed_ = obs ? obs->per_disk() : CollisionObserver::PerDisk{};
  }

  /// Rebuilds the neighbour grid: uniform cells for the mean density over the whole box, at
  /// rest; or slabs following the density profile along x (bins of width `bin` lambda1) in the
  /// piston's frame: the grid spans [piston, lx] and moves with the piston. Why the moving
  /// frame: shocked gas streams at the piston speed, and a grid at rest would see it cross
  /// cells by that bulk motion (in the headline case five crossings per collision); in the
  /// piston frame only the dilute gas ahead of the shock streams through the (large) cells.
  void regrid_uniform();
  void regrid_profile(double bin);
  /// Lab x (lambda1) of the neighbour grid's origin now, and its speed (u_rms1).
  double grid_origin() const { return grid_x_ + grid_u_ * now_; }
  double grid_speed() const { return grid_u_; }
  /// The neighbour grid. Its membership lists hold internal disk indices (cell order, not the
  /// order of disks()).
  const CellGrid& grid() const { return grid_; }

  /// Overlap and consistency audit: returns the number of problems found (and counts them).
  /// An overlap is a pair closer than d (1 - tolerance).
  std::size_t audit(double tolerance = 1e-9);

  double kinetic_energy() const;  ///< sum v^2 / 2 (unit mass)
  std::size_t bytes_per_disk() const;

  /// Checkpoints (engine/engine_state.cpp). save_state() is allowed only at a canonical point:
  /// right after a regrid_uniform() / regrid_profile(), before any event (a set_piston_speed()
  /// in between is fine), because there the grid, the disk order within cells and the queue
  /// are rebuilt from the disk state alone. load_state() puts a saved state into a Simulation
  /// built with the same N, diameter, box, rule and occupancy, then repeats that rebuild: the
  /// run continues bit for bit as the one that saved it.
  EngineState save_state() const;
  void load_state(const EngineState& s);
  /// The same state at any moment between events, for a run that rebuilds its grid right after
  /// restoring it (scenario/thermal_cache.hpp): load_state_for_rebuild() restores the disks,
  /// clocks and counters and leaves everything a rebuild re-derives (cells, the order within
  /// them, predictions, stamps, queue) to the regrid_uniform() / regrid_profile() that must
  /// come next; that rebuild continues bit for bit as the saving run's rebuild at that moment
  /// does. Until then only set_piston_speed() (which leaves its predicting to that rebuild),
  /// sync(), disks() and the accessors may be used; running throws.
  EngineState save_state_for_rebuild() const;
  void load_state_for_rebuild(const EngineState& s);

  /// The calendar's buckets per span, as log2 (engine/event_queue.hpp), from the next grid
  /// rebuild on: CalendarQueue::kAutoSpans (the default: the far tier from kFarTierMinIds
  /// disks) or a fixed one, for tests that run the far tier with few disks. The queue's layout
  /// never changes a run (tested): events pop in (time, disk) order whatever tier they wait in.
  void set_queue_spans(int log2) { queue_spans_ = log2; }

  /// Stamps restart (with every prediction made afresh) when they reach this many events; a
  /// smaller period than the default 2^30 is for tests of that restart.
  static constexpr std::uint32_t kStampRefresh = 1u << 30;
  void set_stamp_refresh(std::uint32_t events) {
    stamp_refresh_ = std::max<std::uint32_t>(2, events);
  }

  /// The pair-test kernel: the widest the CPU has by default (HARDSHOCK_PAIR_KERNEL=baseline|
  /// avx2|avx512 in the environment caps it, for A/B timings). Every kernel does the same IEEE
  /// operations in the same order per pair, so the choice never changes a run (tested).
  /// set_pair_kernel caps at what the CPU has; returns the kernel in use from now on.
  PairKernel set_pair_kernel(PairKernel k);
  static PairKernel widest_pair_kernel();
  /// The widest, capped by HARDSHOCK_PAIR_KERNEL: what a new Simulation uses.
  static PairKernel default_pair_kernel();

  /// How far ahead the event loop prefetches (engine/prefetch_tuner.hpp). kAuto, the default,
  /// times the depths in turn on the run's own events and runs the fastest; the environment's
  /// HARDSHOCK_PREFETCH=near|light|deep sets the default, for A/B timings (anything else:
  /// auto). Prefetching
  /// never changes a run (tested), whatever depth runs when. `spans` sets kAuto's trial and
  /// epoch lengths (tests use short ones).
  void set_prefetch(Prefetch p, const PrefetchTuner::Spans& spans = {});
  Prefetch prefetch_setting() const { return prefetch_; }
  Prefetch prefetch_depth() const { return depth_; }  ///< the depth in use now
  const PrefetchTuner& prefetch_tuner() const { return tuner_; }
  /// kAuto, or what HARDSHOCK_PREFETCH says: what a new Simulation uses.
  static Prefetch default_prefetch();

  /// Inelastic collapse guard: stop if a single disk takes part in more than this many
  /// collisions within one mean event interval (0 = off).
  struct CollapseError : std::runtime_error {
    using std::runtime_error::runtime_error;
  };

 private:
  // Internal disk state, split in two 32-byte records. Kin is all a pair test reads: the
  // position extrapolated to engine time 0, so the position at any time t is x0 + vx t and no
  // disk ever needs advancing (the clock is rebased often enough to keep |vx t| small). Ev is
  // the disk's own bookkeeping. Internal order is spatial (sorted by cell, re-sorted now and
  // then); ev_[k].orig is the caller's index of internal disk k, and disks_ (the caller's view,
  // in the caller's order) is refreshed by sync().
  struct alignas(32) Kin {
    double x0, y0, vx, vy;
  };
  struct alignas(32) Ev {
    double pair_time;      // earliest known disk-disk collision (engine clock), or kNever
    std::int32_t partner;  // its partner (internal index), -1 if none
    // Stamps (stamp_ below) instead of per-disk counters: checking a prediction needs the
    // partner's record then, but making one never reads the partner's bookkeeping (a cache
    // miss per prediction with counters).
    std::uint32_t predicted;  // stamp when the pair was predicted: stale if partner.changed > it
    std::uint32_t changed;    // stamp of the last velocity change
    std::int32_t cell;
    std::uint8_t pending;  // the queued event: kind in bits 0-1, face in bits 2-3
    // The caller's index (in the record's padding: an impact's observers need it, and a
    // separate array was another cache line per disk of every collision of a large system).
    std::int32_t orig;
  };
  static_assert(sizeof(Ev) == 32);
  enum Kind : std::uint8_t { kNone = 0, kPair = 1, kWall = 2, kCross = 3 };

  template <class Rule>
  void loop(const Rule& rule, double t_end, std::span<SystemEvent* const> sys);
  template <class Rule>
  void execute_pair(const Rule& rule, std::int32_t i);
  void execute_wall(std::int32_t i, int face);
  void execute_crossing(std::int32_t i, int face);

  double x_at(const Kin& k) const { return k.x0 + k.vx * now_; }
  // The grid frame: grid x = (x0 - grid_x_) + (vx - grid_u_) t. With the grid at rest
  // (grid_x_ = grid_u_ = 0) this is exactly x_at, so a resting grid runs as it always did.
  double grid_x_at(const Kin& k) const { return (k.x0 - grid_x_) + (k.vx - grid_u_) * now_; }
  double y_at(const Kin& k) const { return k.y0 + k.vy * now_; }
  // New velocity for a disk at (x, y) now: keeps the trajectory through that point.
  void set_velocity(Kin& k, double x, double y, double vx, double vy) const {
    k.vx = vx;
    k.vy = vy;
    k.x0 = x - vx * now_;
    k.y0 = y - vy * now_;
  }
  void min_image(double& dx, double& dy) const {
    if (box_.periodic_x) {
      if (dx > 0.5 * box_.lx)
        dx -= box_.lx;
      else if (dx < -0.5 * box_.lx)
        dx += box_.lx;
    }
    if (box_.periodic_y) {
      if (dy > 0.5 * box_.ly)
        dy -= box_.ly;
      else if (dy < -0.5 * box_.ly)
        dy += box_.ly;
    }
  }
  // The earliest impact on the wall faces in `faces` (bit f: face f, as wall_faces_).
  void wall_time(const Kin& a, unsigned faces, double& t, int& face) const;
  // Which walls a disk may reach before it leaves its cell, beyond its cell's own outer faces:
  // bit 0 the piston (-x) unless its face is the grid's left edge, bit 1 the far wall (+x)
  // unless it is the grid's right edge. Set with the grid frame (set_wall_reach).
  void set_wall_reach();
  void scan(std::int32_t i, std::int32_t cell, const CellGrid::CellClass& k,
            std::span<const CellGrid::Image> images, bool shifted);
  // Base: the cell (a cell without anchors) or its CellGrid::Origins; by value, so the stores
  // of candidates cannot alias it.
  template <std::size_t K, bool kTags, class Base>
  std::size_t gather(Base base, std::span<const CellGrid::Image> images);
  template <class Base>
  std::size_t gather_any(Base base, std::span<const CellGrid::Image> images);
  std::size_t earliest(std::int32_t i, std::size_t n, const CellGrid::Offset* img,
                       double& best) const;
  std::size_t earliest_avx2(std::int32_t i, std::size_t n, const CellGrid::Offset* img,
                            bool shifted, double& best) const;
  std::size_t earliest_avx512(std::int32_t i, std::size_t n, double& best) const;
  std::span<const CellGrid::Image> pending_images(const Ev& e, const CellGrid::CellClass& k) const;
  void prefetch_cell(std::int32_t c) const;
  void prefetch_cells(std::int32_t cell, const CellGrid::CellClass& k,
                      std::span<const CellGrid::Image> images) const;
  void prefetch_members(std::int32_t cell, const CellGrid::CellClass& k,
                        std::span<const CellGrid::Image> images) const;
  template <class Base>  // as gather
  void prefetch_members_from(Base base, std::span<const CellGrid::Image> images) const;
  void prefetch_cell_record(std::int32_t j) const;
  void prefetch_neighbourhood(std::int32_t j) const;
  void prefetch_candidates(std::int32_t j) const;
  void predict(std::int32_t i);  // full: every neighbour image
  void schedule(std::int32_t i);
  void predict_all();
  void place_in_grid();
  void resort();
  void rebase();

  HugeVector<Kin> kin_;
  HugeVector<Ev> ev_;
  std::vector<Disk> disks_;               // the caller's view, refreshed by sync()
  std::vector<double> last_collision_;    // per disk, for history-dependent rules (TC)
  std::vector<std::int32_t> cand_;        // scan scratch: candidate partners
  std::vector<std::uint16_t> cand_img_;   // and the image each was found through
  std::vector<CellGrid::Offset> shifts_;  // scan scratch: the shift of each image, by tag
  double diameter_, sigma2_;
  Boundaries box_;
  CollisionRule rule_;
  double occupancy_;
  unsigned wall_faces_ = 0;  // bit f: face f of the box is a wall (not periodic)
  unsigned open_walls_ = 3;  // walls every cell may reach (set_wall_reach); y walls never are
  PairKernel kernel_ = PairKernel::kBaseline;    // the pair kernel's vector width
  Prefetch prefetch_ = Prefetch::kAuto;          // the setting
  Prefetch depth_ = Prefetch::kNear;             // the depth the loop runs now
  PrefetchTuner tuner_;                          // kAuto: the trials and the winner
  std::uint64_t tune_mark_ = ~std::uint64_t{0};  // events_total_ at the end of the tuner's span
  void tune_prefetch();
  std::int32_t ahead_ = -1;   // disk whose records were prefetched at the previous event
  std::int32_t ahead2_ = -1;  // disk whose cell record was prefetched at the previous event
  std::int32_t ahead3_ = -1;  // disk whose neighbour cells were prefetched at the previous event
                              // (deep)
  CellGrid grid_;
  CalendarQueue queue_;
  EngineCounters counters_;
  EventProfile profile_;
  CollisionObserver* observer_ = nullptr;
  CollisionObserver::PerDisk observed_;  // observer_'s per-disk table, prefetched for impacts
  double now_ = 0.0;                     // engine clock, relative to origin_
  double origin_ = 0.0;                  // absolute time of engine clock zero
  std::uint64_t next_resort_ = 0;        // events_total_ at the next spatial re-sort
  std::uint64_t events_total_ = 0;       // events since construction (not reset with the counters)
  // Event stamp: +1 at every event and every predict_all, so within one stamp all velocity
  // changes precede all predictions. Reset at every grid rebuild (with every `changed`), and
  // whenever it reaches kStampRefresh, so it never wraps.
  std::uint32_t stamp_ = 0;
  std::uint32_t stamp_refresh_ = kStampRefresh;
  int queue_spans_ = CalendarQueue::kAutoSpans;
  void refresh_stamps();
  // What disks_ was last synced from (sync() skips a copy that would change nothing):
  // events_total_, view_version_ (bumped by whatever rewrites a disk's cell or stamp without
  // an event: a stamp refresh, every rebuild, a restore) and the clock. The constructor's view
  // holds no valid mark.
  struct SyncMark {
    std::uint64_t events = ~std::uint64_t{0}, version = 0;
    double now = 0.0, origin = 0.0;
    bool operator==(const SyncMark&) const = default;
  };
  SyncMark synced_;
  std::uint64_t view_version_ = 0;
  // load_state_for_rebuild() ran and no rebuild since: nothing is in the grid or predicted.
  bool rebuild_pending_ = false;
  void restore_disks(const EngineState& s);  // the part of a load both kinds share
  // The last grid rebuild, for save_state: regrid_profile's bin (0: uniform), and the event
  // count and clock then.
  double rebuilt_bin_ = 0.0;
  // The grid frame: lab x of the grid origin at engine time 0 (lambda1) and the grid's speed.
  double grid_x_ = 0.0, grid_u_ = 0.0;
  std::uint64_t rebuilt_events_ = ~std::uint64_t{0};
  double rebuilt_now_ = 0.0, rebuilt_origin_ = 0.0;
};

}  // namespace hardshock
