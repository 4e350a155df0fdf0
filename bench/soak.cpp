// Long-run soundness soak (`make soak`, issue "scale out and survive"):
//   ./build/bin/soak [--collisions C] [--n N] [--eta ETA] [--seed S]
//
// A dense activated gas (default N = 10,000 at eta = 0.4, periodic square box, activated rule
// eps = 0.95 above u* = 1 u_rms1) run for C disk–disk collisions (default 10^9) in chunks of
// about C/100. After every chunk: the overlap audit (no two disks closer than d (1 - 1e-9), every
// disk inside its cell), the energy bookkeeping E0 = E(t) + dissipated (relative residual, should
// stay at round-off), and the resident memory (VmRSS). Prints one line per chunk and a verdict;
// exit 0 only if no overlap was ever found, the residual stayed below 1e-10 and memory after the
// first chunk grew by less than 1 MiB. The gas cools until activation is rare (T/T1 about 0.05,
// ~0.5% of collisions activated): the activated model self-regulates; it never collapses.
// Units: lengths lambda1, speeds u_rms1, times tau1, unit mass.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "engine/lattice_start.hpp"
#include "engine/rng.hpp"
#include "engine/simulation.hpp"
#include "physics/collision_rules.hpp"
#include "physics/initial_state.hpp"

using namespace hardshock;

namespace {

long rss_kib() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      long v = 0;
      in >> v;
      return v;
    }
    in.ignore(1 << 12, '\n');
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  double total = 1e9, eta = 0.4;
  std::size_t n = 10000;
  std::uint64_t seed = 2026;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--collisions") && a + 1 < argc)
      total = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--n") && a + 1 < argc)
      n = std::strtoull(argv[++a], nullptr, 10);
    else if (!std::strcmp(argv[a], "--eta") && a + 1 < argc)
      eta = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--seed") && a + 1 < argc)
      seed = std::strtoull(argv[++a], nullptr, 10);
    else {
      std::fprintf(stderr, "usage: %s [--collisions C] [--n N] [--eta ETA] [--seed S]\n", argv[0]);
      return 2;
    }
  }
  const SystemGeometry g = make_geometry(n, eta, 1.0);
  Rng rng(seed);
  Simulation sim(lattice_start(g, rng), g.diameter, Boundaries{g.lx, g.ly, true, true},
                 ActivatedRestitution{0.95, 1.0});
  const double e0 = sim.kinetic_energy();
  std::printf(
      "soak: N %zu, eta %.3g, activated eps 0.95 above u* 1, %.3g collisions, audit after every "
      "chunk\n",
      n, eta, total);
  std::printf("%6s %12s %10s %10s %9s %10s %9s %8s %10s\n", "chunk", "collisions", "t (tau1)",
              "T/T1", "act frac", "residual", "overlaps", "RSS MiB", "Mcoll/s");
  const double chunk = std::max(1e5, total / 100);
  const auto t0 = std::chrono::steady_clock::now();
  double t = 0, dt = chunk / (0.5 * static_cast<double>(n)) / 2;  // a first guess; adapted below
  std::size_t overlaps = 0;
  double worst_residual = 0;
  long rss_first = -1, rss_max = 0;
  std::uint64_t last = 0;
  for (int k = 1; static_cast<double>(sim.counters().collisions) < total; ++k) {
    const auto w0 = std::chrono::steady_clock::now();
    t += dt;
    sim.run_until(t);
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    const auto& c = sim.counters();
    const double got = static_cast<double>(c.collisions - last);
    last = c.collisions;
    // Aim the next chunk at `chunk` collisions (the gas cools, so the rate per tau1 falls).
    dt *= std::clamp(chunk / std::max(got, 1.0), 0.25, 4.0);
    const std::size_t bad = sim.audit();
    overlaps += bad;
    const double e = sim.kinetic_energy();
    const double residual = std::abs(e0 - e - c.energy_dissipated) / e0;
    worst_residual = std::max(worst_residual, residual);
    const long rss = rss_kib();
    if (rss_first < 0) rss_first = rss;
    rss_max = std::max(rss_max, rss);
    std::printf("%6d %12.4g %10.4g %10.4g %9.4f %10.2e %9zu %8.1f %10.3f\n", k,
                static_cast<double>(c.collisions), sim.time(), e / e0,
                c.collisions ? static_cast<double>(c.activated_collisions) / c.collisions : 0.0,
                residual, bad, rss / 1024.0, got / std::max(w, 1e-9) / 1e6);
    std::fflush(stdout);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long growth = rss_max - rss_first;
  const bool ok = overlaps == 0 && worst_residual < 1e-10 && growth < 1024;
  std::printf(
      "\n%.4g collisions (%.4g activated) in %.1f s (%.3f Mcoll/s): overlaps %zu, worst energy "
      "residual "
      "%.2e, RSS %.1f MiB after the first chunk, %.1f MiB at most (growth %ld KiB): %s\n",
      static_cast<double>(sim.counters().collisions),
      static_cast<double>(sim.counters().activated_collisions), wall,
      static_cast<double>(sim.counters().collisions) / wall / 1e6, overlaps, worst_residual,
      rss_first / 1024.0, rss_max / 1024.0, growth, ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
