// Correctness check to run after every engine optimisation (single thread, plain main):
//   ./build/bin/engine_check [--quick]
// 1. Elastic equilibrium, periodic square box, N = 10,000 at eta = 0.1 and 0.4: after 5 tau1 of
//    thermalization, over 20 tau1, the collision frequency ratio
//      (2 collisions / (N t)) / (sqrt(2 pi) d n u_rms)
//    against Henderson's contact value b2 = (1 - 7 eta/16)/(1 - eta)^2 (within 0.5%), the
//    relative energy drift (< 1e-12) and the overlap audit (0), audited every tau1.
// 2. Determinism: two runs from the same seed give bit-identical disks.
// 3. A fingerprint (hash of every disk's bits after a short run) to compare engine versions:
//    a change that keeps the arithmetic exact keeps the fingerprint.
// Exit status 0 only if every check passes.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <vector>

#include "engine/lattice_start.hpp"
#include "engine/rng.hpp"
#include "engine/simulation.hpp"
#include "physics/initial_state.hpp"
#include "theory/eos.hpp"

using namespace hardshock;

namespace {

std::uint64_t fingerprint(const std::vector<Disk>& disks) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    h = (h ^ b) * 1099511628211ULL;
  };
  for (const Disk& d : disks) {
    mix(d.x);
    mix(d.y);
    mix(d.vx);
    mix(d.vy);
  }
  return h;
}

Simulation make(std::size_t n, double eta, std::uint64_t seed, double occupancy) {
  const SystemGeometry g = make_geometry(n, eta, 1.0);
  Rng rng(seed);
  return Simulation(lattice_start(g, rng), g.diameter, Boundaries{g.lx, g.ly, true, true},
                    ElasticRule{}, occupancy);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  double occupancy = Simulation::kDefaultCellOccupancy;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[a], "--occupancy") && a + 1 < argc)
      occupancy = std::atof(argv[++a]);
    else {
      std::fprintf(stderr, "usage: %s [--quick] [--occupancy X]\n", argv[0]);
      return 2;
    }
  }
  bool ok = true;
  const std::size_t n = quick ? 4000 : 10000;
  const double t_therm = 5.0, t_run = quick ? 10.0 : 20.0;
  std::printf("equilibrium: N = %zu, %.0f + %.0f tau1, cell occupancy %.3g%s\n", n, t_therm, t_run,
              occupancy, occupancy > 0 ? "" : " (automatic)");
  std::printf("%6s %10s %10s %9s %10s %6s\n", "eta", "ratio", "b2", "rel.err", "dE/E", "audit");
  for (const double eta : {0.1, 0.4}) {
    const SystemGeometry g = make_geometry(n, eta, 1.0);
    Simulation sim = make(n, eta, 2024, occupancy);
    sim.run_until(t_therm);
    sim.reset_counters();
    const double e0 = sim.kinetic_energy();
    std::size_t problems = 0;
    for (double t = t_therm + 1.0; t <= t_therm + t_run + 1e-9; t += 1.0) {
      sim.run_until(t);
      problems += sim.audit();
    }
    const double e1 = sim.kinetic_energy();
    const double u_rms = std::sqrt(2.0 * e1 / static_cast<double>(n));
    const double rate =
        2.0 * static_cast<double>(sim.counters().collisions) / (static_cast<double>(n) * t_run);
    const double ratio =
        rate / (std::sqrt(2.0 * std::numbers::pi) * g.diameter * g.number_density * u_rms);
    const double b2 = hardshock::theory::enskog_b2(eta);
    const double err = ratio / b2 - 1.0;
    const double drift = std::abs(e1 - e0) / e0;
    const bool pass = std::abs(err) < 0.005 && drift < 1e-12 && problems == 0;
    ok = ok && pass;
    std::printf("%6.3f %10.5f %10.5f %+8.3f%% %10.1e %6zu%s\n", eta, ratio, b2, 100.0 * err, drift,
                problems, pass ? "" : "  FAIL");
  }
  // Determinism and the version fingerprint.
  {
    Simulation a = make(1000, 0.4, 7, occupancy), b = make(1000, 0.4, 7, occupancy);
    a.run_until(3.0);
    b.run_until(3.0);
    const std::uint64_t fa = fingerprint(a.disks()), fb = fingerprint(b.disks());
    const bool same = fa == fb && a.counters().events == b.counters().events;
    ok = ok && same;
    std::printf("determinism (N = 1000, eta = 0.4, 3 tau1): %s\n",
                same ? "identical" : "DIFFERENT  FAIL");
    for (const double eta : {0.012, 0.1, 0.4, 0.65}) {
      Simulation s = make(1000, eta, 11, occupancy);
      s.run_until(1.0);
      std::printf("fingerprint eta %5.3f (N = 1000, 1 tau1): %016llx  collisions %llu\n", eta,
                  static_cast<unsigned long long>(fingerprint(s.disks())),
                  static_cast<unsigned long long>(s.counters().collisions));
    }
  }
  std::printf("%s\n", ok ? "engine_check: PASS" : "engine_check: FAIL");
  return ok ? 0 : 1;
}
