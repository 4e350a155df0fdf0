// Engine throughput benchmark (single thread, plain main): `make bench` or
//   ./build/bin/bench_engine [--quick] [--occupancy X] [--seed S]
//
// Elastic equilibrium disks in a periodic square box, started on a lattice and thermalized for a
// few collisions per disk before timing. Setup and thermalization are excluded from the times.
// Table 1: N = 32,400 at eta = 0.012, 0.1, 0.4, 0.65: collisions per second, events per
//          collision, wall time of the measured segment.
// Table 2: cost per collision (ns) against N at eta = 0.1.
// Both report Simulation::bytes_per_disk(). Before them, the host's memory latency (a pointer
// chase through 1-64 MiB, bench/memory_probe.hpp): a large system's rate depends on it; and how
// many misses the core keeps in flight (1-32 chases at once through 64 MiB).
//   ./build/bin/bench_engine --memory        the two memory lines alone
//   ./build/bin/bench_engine --memory --single N ETA COLL   the two lines, then the one run
// The measured run is split into segments; the rate printed is the median over segments (the
// machine is noisy), with the best segment alongside.
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "engine/lattice_start.hpp"
#include "engine/rng.hpp"
#include "engine/simulation.hpp"
#include "memory_probe.hpp"
#include "physics/collision_rules.hpp"
#include "physics/initial_state.hpp"

using namespace hardshock;

namespace {

struct Result {
  double rate_median = 0;  // collisions / s
  double rate_best = 0;
  double rate_cpu = 0;  // collisions per second of this thread's CPU time (robust to load)
  double events_per_collision = 0;
  double crossings_per_collision = 0;
  // Per collision: stale pair events, crossings whose cached pair was stale (a full re-scan),
  // wall/receding/idle events (none in a periodic box, but counted), candidates tested.
  double stale_per_collision = 0, repredicted_crossings_per_collision = 0;
  double other_per_collision = 0, pair_tests_per_collision = 0;
  double wall = 0;   // s, measured segment
  double setup = 0;  // s, construction + thermalization
  std::uint64_t collisions = 0;
  std::size_t bytes_per_disk = 0;
  std::size_t audit = 0;
  double energy_drift = 0;
  // The prefetch depth: the tuner's last winner under the default, auto (with its rounds of
  // trials), else the depth fixed by HARDSHOCK_PREFETCH.
  std::string prefetch;
};

const char* prefetch_name(Prefetch p) {
  const char* names[] = {"near", "light", "deep", "auto"};
  return names[static_cast<int>(p)];
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// One run: n disks at packing fraction eta; `collisions` measured over `segments` pieces.
Result run_one(std::size_t n, double eta, double occupancy, std::uint64_t collisions,
               double thermalize_per_disk, int segments, std::uint64_t seed, bool do_audit) {
  Result r;
  const auto t_setup = std::chrono::steady_clock::now();
  const SystemGeometry g = make_geometry(n, eta, 1.0);
  Rng rng(seed);
  Simulation sim(lattice_start(g, rng), g.diameter, Boundaries{g.lx, g.ly, true, true},
                 ElasticRule{}, occupancy);
  // In these units the Enskog collision frequency per disk is 1/tau1: N/2 collisions per tau1.
  const double per_tau = 0.5 * static_cast<double>(n);
  sim.run_until(thermalize_per_disk);  // one collision per disk per tau1
  r.setup = seconds_since(t_setup);
  sim.reset_counters();
  const double e0 = sim.kinetic_energy();
  const double seg_dt = static_cast<double>(collisions) / per_tau / segments;
  std::vector<double> rates;
  double t = sim.time();
  const double cpu0 = thread_cpu_seconds();
  std::uint64_t prev = 0;
  for (int s = 0; s < segments; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    t += seg_dt;
    sim.run_until(t);
    const double w = seconds_since(t0);
    r.wall += w;
    const std::uint64_t c = sim.counters().collisions;
    rates.push_back(static_cast<double>(c - prev) / std::max(w, 1e-9));
    prev = c;
  }
  r.rate_cpu =
      static_cast<double>(sim.counters().collisions) / std::max(thread_cpu_seconds() - cpu0, 1e-9);
  std::sort(rates.begin(), rates.end());
  r.rate_median = rates[rates.size() / 2];
  r.rate_best = rates.back();
  const auto& cnt = sim.counters();
  r.collisions = cnt.collisions;
  r.events_per_collision = cnt.collisions ? static_cast<double>(cnt.events) / cnt.collisions : 0;
  r.crossings_per_collision =
      cnt.collisions ? static_cast<double>(cnt.cell_crossings) / cnt.collisions : 0;
  const auto& pr = sim.profile();
  const double nc = static_cast<double>(std::max<std::uint64_t>(cnt.collisions, 1));
  r.stale_per_collision = static_cast<double>(cnt.stale_events) / nc;
  r.repredicted_crossings_per_collision = static_cast<double>(pr.crossing_repredictions) / nc;
  r.other_per_collision =
      static_cast<double>(cnt.wall_collisions + cnt.piston_collisions + pr.receding + pr.idle) / nc;
  r.pair_tests_per_collision = static_cast<double>(pr.pair_tests) / nc;
  r.bytes_per_disk = sim.bytes_per_disk();
  r.energy_drift = std::abs(sim.kinetic_energy() - e0) / e0;
  if (do_audit) r.audit = sim.audit();
  if (sim.prefetch_setting() == Prefetch::kAuto)
    r.prefetch = std::string(prefetch_name(sim.prefetch_tuner().winner())) + "/" +
                 std::to_string(sim.prefetch_tuner().rounds());
  else
    r.prefetch = prefetch_name(sim.prefetch_depth());
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  double occupancy = -1;  // < 0: the engine default (constructor argument left at its default)
  std::uint64_t seed = 12345;
  bool scaling = true, table = true;
  std::size_t single_n = 0;  // --single N ETA COLL: one run, for profiling
  double single_eta = 0;
  std::uint64_t single_coll = 0;
  bool memory = false;  // --memory: the two memory lines (alone, or before --single's run)
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[a], "--occupancy") && a + 1 < argc)
      occupancy = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--seed") && a + 1 < argc)
      seed = std::strtoull(argv[++a], nullptr, 10);
    else if (!std::strcmp(argv[a], "--no-scaling"))
      scaling = false;
    else if (!std::strcmp(argv[a], "--no-table"))
      table = false;
    else if (!std::strcmp(argv[a], "--memory"))
      memory = true;
    else if (!std::strcmp(argv[a], "--single") && a + 3 < argc) {
      single_n = std::strtoull(argv[++a], nullptr, 10);
      single_eta = std::atof(argv[++a]);
      single_coll = std::strtoull(argv[++a], nullptr, 10);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--quick] [--occupancy X] [--seed S] [--no-scaling] [--no-table] "
                   "[--single N ETA COLL] [--memory]\n",
                   argv[0]);
      return 2;
    }
  }
  auto run = [&](std::size_t n, double eta, std::uint64_t coll, double therm, int segs,
                 bool audit) {
    return run_one(n, eta, occupancy < 0 ? Simulation::kDefaultCellOccupancy : occupancy, coll,
                   therm, segs, seed, audit);
  };

  std::printf("hardshock bench_engine%s: elastic disks, periodic square box, single thread\n",
              quick ? " (--quick)" : "");
  if (occupancy >= 0)
    std::printf("cell occupancy %.3g (explicit)\n", occupancy);
  else
    std::printf(
        "cell occupancy: engine default (%s)\n",
        Simulation::kDefaultCellOccupancy > 0 ? "fixed" : "automatic, from the packing fraction");

  {
    // Which processors this run may use and which kernel runs: on a shared VM the two vCPUs have
    // been measured up to 1.35x apart, so a table is only comparable with one from the same CPU
    // (pin with taskset -c K).
    cpu_set_t set;
    CPU_ZERO(&set);
    std::string allowed;
    if (sched_getaffinity(0, sizeof set, &set) == 0)
      for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) allowed += (allowed.empty() ? "" : ",") + std::to_string(c);
    const char* names[] = {"baseline (SSE2)", "AVX2", "AVX-512F"};
    const bool tuned = Simulation::default_prefetch() == Prefetch::kAuto;
    std::printf("cpus allowed: %s (started on %d); pair kernel: %s; prefetch: %s\n",
                allowed.c_str(), sched_getcpu(),
                names[static_cast<int>(Simulation::default_pair_kernel())],
                tuned ? "auto (below: the tuner's last winner/its rounds of trials)"
                      : prefetch_name(Simulation::default_prefetch()));
  }

  if (memory || single_n == 0) {
    // Measured where the rates are (same CPU, just before them).
    std::printf("memory latency, one dependent load through a working set of:");
    for (const bench::MemoryLatency& m : bench::probe_memory())
      std::printf(" %zu MiB %.0f ns;", m.bytes >> 20, m.ns_per_load);
    std::printf(
        " (the last-level cache serves this host where 16 MiB is well below 64 MiB; a large "
        "system's rate depends on it)\n");
    const std::vector<bench::MemoryParallelism> par = bench::probe_parallelism();
    std::printf("misses in flight, independent chases through 64 MiB, time per load:");
    for (const bench::MemoryParallelism& m : par)
      std::printf(" %zu chase%s %.1f ns;", m.chases, m.chases == 1 ? "" : "s", m.ns_per_load);
    std::printf(" (%.1fx the one chase's rate with %zu)\n",
                par.front().ns_per_load / par.back().ns_per_load, par.back().chases);
    std::fflush(stdout);
    if (single_n == 0 && memory) return 0;
  }

  bool ok = true;
  if (single_n > 0) {
    const Result r = run(single_n, single_eta, single_coll, 5.0, 5, true);
    std::printf(
        "N %zu eta %.4g: %.3f Mcoll/s (best %.3f, cpu %.3f), %.3f ev/coll (per collision: %.3f "
        "crossings, %.3f of them re-predicting, %.3f stale, %.3f other; %.1f pair tests), "
        "wall %.2f s, setup %.2f s, %zu B/disk, audit %zu, dE/E %.1e, prefetch %s\n",
        single_n, single_eta, r.rate_median / 1e6, r.rate_best / 1e6, r.rate_cpu / 1e6,
        r.events_per_collision, r.crossings_per_collision, r.repredicted_crossings_per_collision,
        r.stale_per_collision, r.other_per_collision, r.pair_tests_per_collision, r.wall, r.setup,
        r.bytes_per_disk, r.audit, r.energy_drift, r.prefetch.c_str());
    return r.audit == 0 ? 0 : 1;
  }
  if (table) {
    const std::size_t n = 32400;
    const double etas[] = {0.012, 0.1, 0.4, 0.65};
    const double targets[] = {1.0e6, 1.5e6, 2.0e6, 3.0e6};
    const std::uint64_t coll = quick ? 2'000'000 : 20'000'000;
    std::printf("\nN = %zu, %llu collisions measured after ~5 collisions/disk of thermalization\n",
                n, static_cast<unsigned long long>(coll));
    std::printf(
        "(per collision: cross/c cell crossings, repred/c crossings that re-predicted "
        "(stale cached pair), stale/c stale pair events, tests/c pair tests)\n");
    std::printf("%7s %9s %9s %9s %8s %8s %9s %8s %8s %8s %8s %7s %6s %9s %9s\n", "eta", "Mcoll/s",
                "best", "cpu", "target", "ev/coll", "cross/c", "repred/c", "stale/c", "tests/c",
                "wall s", "B/disk", "audit", "dE/E", "prefetch");
    for (int k = 0; k < 4; ++k) {
      const Result r = run(n, etas[k], coll, 5.0, 5, true);
      std::printf(
          "%7.3f %9.3f %9.3f %9.3f %8.1f %8.3f %9.3f %8.3f %8.3f %8.1f %8.2f %7zu %6zu "
          "%9.1e %9s%s\n",
          etas[k], r.rate_median / 1e6, r.rate_best / 1e6, r.rate_cpu / 1e6, targets[k] / 1e6,
          r.events_per_collision, r.crossings_per_collision, r.repredicted_crossings_per_collision,
          r.stale_per_collision, r.pair_tests_per_collision, r.wall, r.bytes_per_disk, r.audit,
          r.energy_drift, r.prefetch.c_str(),
          r.rate_median >= targets[k] ? "" : "  (below target)");
      ok = ok && r.audit == 0;
      std::fflush(stdout);
    }
  }
  if (scaling) {
    const std::size_t ns[] = {1000, 10000, 100000, 1000000};
    const std::uint64_t coll = quick ? 2'000'000 : 10'000'000;
    std::printf("\neta = 0.1, %llu collisions measured per N\n",
                static_cast<unsigned long long>(coll));
    std::printf("%9s %10s %10s %10s %8s %8s %8s %7s %8s %8s %9s\n", "N", "ns/coll", "Mcoll/s",
                "cpu ns/c", "ev/coll", "wall s", "setup s", "B/disk", "vs 1e4", "cpu vs",
                "prefetch");
    double ref = 0, ref_cpu = 0;
    for (const std::size_t n : ns) {
      const Result r = run(n, 0.1, coll, 2.0, 5, false);
      const double ns_per = 1e9 / r.rate_median, cpu_ns = 1e9 / r.rate_cpu;
      if (n == 10000) {
        ref = ns_per;
        ref_cpu = cpu_ns;
      }
      char rel[32] = "", rel_cpu[32] = "";
      if (ref > 0) {
        std::snprintf(rel, sizeof rel, "%+.0f%%", 100.0 * (ns_per / ref - 1.0));
        std::snprintf(rel_cpu, sizeof rel_cpu, "%+.0f%%", 100.0 * (cpu_ns / ref_cpu - 1.0));
      }
      std::printf("%9zu %10.1f %10.3f %10.1f %8.3f %8.2f %8.2f %7zu %8s %8s %9s\n", n, ns_per,
                  r.rate_median / 1e6, cpu_ns, r.events_per_collision, r.wall, r.setup,
                  r.bytes_per_disk, rel, rel_cpu, r.prefetch.c_str());
      std::fflush(stdout);
    }
  }
  return ok ? 0 : 1;
}
