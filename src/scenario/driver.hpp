#pragma once
// The one realization and ensemble driver every scenario runs on: the engine's idiom one level
// up (Simulation::loop<Rule> is written once and instantiated per collision rule;
// drive<Scenario> is written once and instantiated per scenario).
//
// A scenario is a small type S (scenario/equilibrium.cpp, cooling.cpp, shock.cpp):
//   using Realization = ...;  // one realization's whole result; serialize(Ar&) (done_K.bin)
//   using Ensemble = ...;     // fold(Realization&&) in realization order
//   static constexpr const char* kName;
//   const Config& config() const;
//   Realization prepare(std::int64_t k) const;   // realization k before it runs (its
//                                                // observables built): what done_K.bin loads into
//   void run(Realization&, const RealizationContext&) const;  // its phases (scenario/phases.hpp)
//   Ensemble ensemble() const;                   // empty, ready for folds and parts
//   void absorb(Ensemble&, const std::filesystem::path& part) const;  // a part's files: another
//                                                // disjoint set of realizations, in any order
//   nlohmann::json write(const Ensemble&, io::OutputDir&) const;      // the outputs; the summary
//
// The driver gives every scenario alike:
//  - the realization range (--realizations-range), seeds from (run.seed, index);
//  - threads (--jobs), results folded in realization order, so any --jobs is bit-identical;
//  - checkpoints: a finished realization is kept in done_K.bin and never rerun; the stop flag is
//    polled at every realization's start (a scenario with canonical points saves partial states
//    itself, through RealizationContext::checkpoint());
//  - inelastic collapse: realizations after the first collapsing one are skipped, those before it
//    all run, and the run ends with the lowest-numbered one's message whatever the thread count
//    (a collapsed realization is kept in its checkpoint too);
//  - MPI: each rank runs a contiguous block of realizations as a part in DIR/.rankR, written as a
//    --realizations-range run writes it; rank 0 absorbs the parts as `hardshock merge` does
//    (merge_parts), so MPI, job arrays and threads write the same files;
//  - the progress board (ProgressBoard::realization_done).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/rng.hpp"
#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "observe/cooling_collapse.hpp"
#include "parallel/mpi.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/ensemble.hpp"
#include "scenario/setup.hpp"

namespace hardshock {

/// What the driver hands one realization.
struct RealizationContext {
  std::int64_t index;  ///< the global realization index
  std::uint64_t seed;  ///< realization_seed(run.seed, index)
  const RunOptions& options;
  /// Where the realization saves and resumes partial states (null: no checkpoints).
  Checkpoint* checkpoint() const { return options.checkpoint; }
  /// Whether phases without canonical points poll the stop flag (a checkpointed run).
  bool stoppable() const { return options.checkpoint != nullptr; }
};

/// [first, end) of the realizations this run makes (RunOptions' range, else all).
inline void realization_range(const Config& cfg, const RunOptions& opt, std::int64_t& first,
                              std::int64_t& end) {
  first = opt.first_realization;
  end = opt.end_realization < 0 ? cfg.integer("run.realizations") : opt.end_realization;
}

/// Runs realizations [first, end) of `s` in this process and folds them in realization order.
template <class S>
typename S::Ensemble run_realizations(const S& s, std::int64_t first, std::int64_t end,
                                      const RunOptions& opt) {
  using R = typename S::Realization;
  Checkpoint* const ck = opt.checkpoint;
  const auto seed = static_cast<std::uint64_t>(s.config().integer("run.seed"));
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  std::atomic<std::int64_t> first_failed{kNone};
  std::mutex failures_mutex;
  std::map<std::int64_t, std::string> failures;  // collapse messages by realization
  auto failed = [&](std::int64_t k, std::string message) {
    {
      std::lock_guard lock(failures_mutex);
      failures.emplace(k, std::move(message));
    }
    std::int64_t cur = first_failed.load();
    while (k < cur && !first_failed.compare_exchange_weak(cur, k)) {
    }
  };
  auto one = [&](std::int64_t k) -> std::optional<R> {
    if (k > first_failed.load()) return std::nullopt;  // skipped: an earlier one collapsed
    R r = s.prepare(k);
    if (ck) {
      if (auto message = ck->load_collapse(k)) {
        failed(k, std::move(*message));
        return std::nullopt;
      }
      if (ck->load_done(k, r)) return r;
      throw_if_stopped();
    }
    try {
      s.run(r, RealizationContext{.index = k,
                                  .seed = realization_seed(seed, static_cast<std::uint64_t>(k)),
                                  .options = opt});
    } catch (const InelasticCollapseError& e) {
      // The simulation is mid-event and is dropped with the scenario's scope.
      if (ck) ck->save_collapse(k, e.what());
      failed(k, e.what());
      return std::nullopt;
    }
    if (ck) ck->save_done(k, r);
    return r;
  };
  typename S::Ensemble ensemble = s.ensemble();
  run_ensemble_ordered<std::optional<R>>(first, end, opt.jobs, one, [&](std::optional<R>&& r) {
    if (r) ensemble.fold(std::move(*r));
  });
  if (const std::int64_t k = first_failed.load(); k != kNone)
    throw InelasticCollapseError(failures.at(k));  // the lowest-numbered one
  return ensemble;
}

/// Absorbs the parts (run directories of disjoint realizations of one config, in any order) into
/// one ensemble and writes it to `dir`: `hardshock merge`, and rank 0 under MPI.
template <class S>
nlohmann::json merge_parts(const S& s, const std::vector<std::filesystem::path>& parts,
                           io::OutputDir& dir) {
  typename S::Ensemble all = s.ensemble();
  for (const auto& p : parts) s.absorb(all, p);
  return s.write(all, dir);
}

/// The checks scenario S makes only when it builds its parts (its observables' keys, say): what
/// a run of `cfg` would reject as bad input (ConfigError), found without running or writing
/// anything (`hardshock batch` checks a whole plan this way before its first run).
template <class S>
void check_config(const Config& cfg) {
  const S s(cfg);
  (void)s.ensemble();
  (void)s.prepare(0);
}

/// Runs the scenario's ensemble (this process's share of it under MPI), writes its outputs to
/// `dir` (rank 0) and returns the summary (empty on other ranks).
template <class S>
nlohmann::json drive(const S& s, const RunOptions& opt, io::OutputDir& dir) {
  std::int64_t first = 0, end = 0;
  realization_range(s.config(), opt, first, end);
  if (parallel::size() == 1) return s.write(run_realizations(s, first, end, opt), dir);
  namespace fs = std::filesystem;
  long long a = 0, b = 0;
  parallel::my_block(first, end, a, b);
  auto part = [&](int r) { return dir.path() / (".rank" + std::to_string(r)); };
  if (b > a) {
    RunOptions mine = opt;
    mine.first_realization = a;
    mine.end_realization = b;
    mine.progress = parallel::rank() == 0 ? opt.progress : ProgressMode::Off;
    io::OutputDir pd(part(parallel::rank()));
    const nlohmann::json summary = s.write(run_realizations(s, a, b, mine), pd);
    // Last: a part with a summary is complete.
    io::write_text_atomic(pd.file("summary.json"), summary.dump());
    pd.keep();
  }
  parallel::barrier();
  nlohmann::json result;
  if (parallel::rank() == 0) {
    std::vector<fs::path> parts;
    for (int r = 0; r < parallel::size(); ++r)
      if (fs::exists(part(r) / "summary.json")) parts.push_back(part(r));
    result = merge_parts(s, parts, dir);
    for (int r = 0; r < parallel::size(); ++r) fs::remove_all(part(r));
  }
  parallel::barrier();
  return result;
}

}  // namespace hardshock
