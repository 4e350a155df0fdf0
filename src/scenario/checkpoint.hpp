#pragma once
// Checkpoint / restart (run.checkpoint_interval, `hardshock run --resume DIR`).
//
// A checkpointed run keeps DIR/checkpoint/ (removed when the run completes):
//   config.toml     the resolved config (what --resume runs; its hash is the run identity)
//   run.json        the non-physics options that fix the outputs (realization range, --check)
//   done_K.bin      realization K, finished: its whole result (never recomputed)
//   partial_K.bin   realization K in progress, as of its last canonical point
//   collapsed_K.bin realization K ended in inelastic collapse: the message (scenario/driver.hpp)
// Every file is written atomically (io/atomic_file) and checksummed (io/archive); a resumed run
// skips done realizations, continues partial ones and starts the others, so its outputs are
// byte-identical to an uninterrupted run. File names carry the global realization index, so
// threads and MPI ranks never share a file and --jobs / rank counts may change on resume.
//
// A "canonical point" is where the uninterrupted run itself rebuilds every derived engine
// state (grid, cell order, queue) from the disks: the shock scenario's regrid events (and the
// regrid at the piston start). A realization in progress is saved at the first canonical point
// after run.checkpoint_interval wall seconds since its last save, or at once after SIGINT /
// SIGTERM, which then stop the run (StopRequested). Phases without canonical points
// (thermalization; equilibrium and cooling) poll the stop flag with a StopPoll event and
// resume from the realization's start.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

#include "engine/simulation.hpp"
#include "io/archive.hpp"

namespace hardshock {

/// Thrown at a stop point once a stop signal arrived (after the checkpoint there is written).
struct StopRequested : std::runtime_error {
  explicit StopRequested(int sig)
      : std::runtime_error("stopped by signal " + std::to_string(sig)), signal(sig) {}
  int signal;
};

/// SIGINT and SIGTERM set the stop flag (a second one of the same kind kills as usual).
void install_stop_handlers();
/// The signal that asked to stop, or 0.
int stop_signal();
/// Sets the flag as a signal would (tests); 0 clears it.
void request_stop(int sig);
inline void throw_if_stopped() {
  if (const int s = stop_signal()) throw StopRequested(s);
}

class Checkpoint {
 public:
  /// dir: DIR/checkpoint (must exist); interval: wall seconds between saves of a realization in
  /// progress; scenario names the files' content; run_id: see run_identity.
  Checkpoint(std::filesystem::path dir, double interval, std::string scenario,
             std::uint64_t run_id);
  static std::filesystem::path dir_of(const std::filesystem::path& run_dir) {
    return run_dir / "checkpoint";
  }
  /// The identity of a run: a hash of its resolved config text (the checkpointed config.toml).
  static std::uint64_t run_identity(const std::string& config_toml) {
    return io::fnv1a64(config_toml);
  }

  const std::filesystem::path& dir() const { return dir_; }
  double interval() const { return interval_; }

  /// A test seam: f is called at every canonical point of every realization in progress (on its
  /// thread, before the save decision), e.g. to request a stop at the n-th point of a run, a
  /// moment defined by the run's progress. Unset by default: one branch per canonical point.
  void on_canonical_point(std::function<void()> f) { canonical_point_ = std::move(f); }
  void reached_canonical_point() const {
    if (canonical_point_) canonical_point_();
  }

  /// Realization k's finished result, if saved.
  template <class R>
  std::optional<R> load_done(std::int64_t k) const {
    R r{};
    if (!load_done(k, r)) return std::nullopt;
    return r;
  }
  /// The same into `r` as built for the run (e.g. holding the observables its archive loads
  /// into); false if not saved.
  template <class R>
  bool load_done(std::int64_t k, R& r) const {
    auto ar = open("done", k);
    if (!ar) return false;
    (*ar)(r);
    ar->expect_end();
    return true;
  }
  /// Saves realization k's finished result and drops its partial state.
  template <class R>
  void save_done(std::int64_t k, const R& r) const {
    io::OutArchive ar;
    ar(r);
    write("done", k, ar);
    std::error_code ec;
    std::filesystem::remove(path("partial", k), ec);
  }
  /// The saved state of realization k in progress (read it in the order it was written).
  std::optional<io::InArchive> load_partial(std::int64_t k) const { return open("partial", k); }
  void save_partial(std::int64_t k, const io::OutArchive& ar) const { write("partial", k, ar); }
  /// Realization k collapsed (collapsed_K.bin): its message, kept like a finished result.
  void save_collapse(std::int64_t k, const std::string& message) const;
  std::optional<std::string> load_collapse(std::int64_t k) const;

 private:
  std::filesystem::path path(const char* kind, std::int64_t k) const;
  std::optional<io::InArchive> open(const char* kind, std::int64_t k) const;
  void write(const char* kind, std::int64_t k, const io::OutArchive& ar) const;
  std::filesystem::path dir_;
  double interval_;
  std::string scenario_;
  std::uint64_t run_id_;
  std::function<void()> canonical_point_;
};

/// When a realization in progress is due for a save: interval wall seconds since its last one
/// (or its start), or a stop request. Asked at every canonical point (and only there).
class CheckpointCadence {
 public:
  bool due(const Checkpoint& c) const {
    c.reached_canonical_point();
    return stop_signal() != 0 ||
           std::chrono::duration<double>(std::chrono::steady_clock::now() - last_).count() >=
               c.interval();
  }
  void saved() { last_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

/// Polls the stop flag every `interval` tau1 of simulated time and throws StopRequested. Only
/// observes (like any system event it cannot change the run), for phases without canonical
/// points.
class StopPoll : public SystemEvent {
 public:
  StopPoll(bool enabled, double t_first, double interval)
      : enabled_(enabled), next_(t_first), interval_(interval) {}
  double next_time() const override { return enabled_ ? next_ : Simulation::kNever; }
  void execute(Simulation&) override {
    next_ += interval_;
    throw_if_stopped();
  }

 private:
  bool enabled_;
  double next_, interval_;
};

}  // namespace hardshock
