// Simulation (engine/simulation.hpp) through its public interface: tiny scenarios with
// closed-form answers (collision times, grazing geometry, contact and overlap edge cases, wall,
// piston and periodic motion), exact conservation laws, determinism, and a comparison of the
// whole collision sequence with an independent brute-force O(N^2) event-driven reference.
// Units: lengths lambda1, speeds u_rms1, times tau1, unit mass.
#include "engine/simulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "engine/rng.hpp"
#include "io/config.hpp"
#include "physics/initial_state.hpp"
#include "scenario/setup.hpp"

using namespace hardshock;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

Disk disk(double x, double y, double vx, double vy) {
  return Disk{x, y, vx, vy, 0.0, 0, -1};
}

struct Recorder : CollisionObserver {
  std::vector<PairImpact> impacts;
  void on_pair(const PairImpact& p) override { impacts.push_back(p); }
};

Boundaries walls(double lx, double ly) {
  return {.lx = lx, .ly = ly};
}

Boundaries periodic(double lx, double ly) {
  return {.lx = lx, .ly = ly, .periodic_x = true, .periodic_y = true};
}

// Cell occupancies that give one big cell and a fine grid (cells ~ 1.4 d) for the 2-disk tests.
constexpr double kOccupancies[] = {1.0, 0.01};

double momentum(const std::vector<Disk>& d, bool x) {
  double p = 0;
  for (const auto& a : d) p += x ? a.vx : a.vy;
  return p;
}

Config gas_config(std::int64_t n, double eta, bool periodic_box, double aspect = 1.0) {
  Config cfg;
  cfg.set("scenario=equilibrium");
  cfg.set("system.n=" + std::to_string(n));
  cfg.set_value("system.packing_fraction", eta);
  cfg.set_value("system.aspect_ratio", aspect);
  cfg.set("collision.model=elastic");
  cfg.set(std::string("boundary.x=") + (periodic_box ? "periodic" : "wall"));
  cfg.set(std::string("boundary.y=") + (periodic_box ? "periodic" : "wall"));
  cfg.validate();
  return cfg;
}

}  // namespace

// ------------------------------------------------------------------ pair prediction

TEST(PairPrediction, HeadOnCollisionTimeIsAnalytic) {
  for (const double occ : kOccupancies) {
    // d = 1; centres 7 apart, closing speed 1.5: contact after (7 - 1) / 1.5 = 4.
    Simulation sim({disk(5, 10, 1.0, 0), disk(12, 10, -0.5, 0)}, 1.0, walls(20, 20), ElasticRule{},
                   occ);
    Recorder rec;
    sim.set_observer(&rec);
    sim.run_until(4.5);
    ASSERT_EQ(rec.impacts.size(), 1u) << "occupancy " << occ;
    EXPECT_NEAR(rec.impacts[0].time, 4.0, 1e-13);
    EXPECT_NEAR(rec.impacts[0].gn, 1.5, 1e-13);
    EXPECT_NEAR(rec.impacts[0].x, 9.5, 1e-12);  // the contact point, midway between centres
    EXPECT_NEAR(rec.impacts[0].y, 10.0, 1e-12);
    EXPECT_EQ(rec.impacts[0].restitution, 1.0);
    // Equal masses, elastic, head-on: velocities exchanged.
    const auto& d = sim.disks();
    EXPECT_NEAR(d[0].vx, -0.5, 1e-14);
    EXPECT_NEAR(d[1].vx, 1.0, 1e-14);
    EXPECT_NEAR(d[0].x, 9.0 - 0.5 * 0.5, 1e-12);
    EXPECT_NEAR(d[1].x, 10.0 + 0.5, 1e-12);
    EXPECT_EQ(sim.counters().collisions, 1u);
    EXPECT_NEAR(sim.counters().virial, 1.0 * 1.5, 1e-13);  // d |J|, |J| = |g_n| when elastic
  }
}

TEST(PairPrediction, RandomHeadOnPairsInPeriodicAndWalledBoxes) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const double d = 0.2 + 0.8 * u(rng);
    const double L = 20.0;
    const double phi = 2 * std::numbers::pi * u(rng);
    const double ex = std::cos(phi), ey = std::sin(phi);
    const double sep = d + 4.0 * u(rng);  // centre distance
    const double cx = 10.0, cy = 10.0;
    const double s1 = 0.2 + u(rng), s2 = 0.2 + u(rng);  // speeds along the line of centres
    Disk a = disk(cx - 0.5 * sep * ex, cy - 0.5 * sep * ey, s1 * ex, s1 * ey);
    Disk b = disk(cx + 0.5 * sep * ex, cy + 0.5 * sep * ey, -s2 * ex, -s2 * ey);
    const double t_hit = (sep - d) / (s1 + s2);
    const Boundaries box = trial % 2 ? periodic(L, L) : walls(L, L);
    Simulation sim({a, b}, d, box, ElasticRule{}, trial % 3 ? 0.01 : 1.0);
    Recorder rec;
    sim.set_observer(&rec);
    sim.run_until(t_hit * 1.001 + 1e-9);
    ASSERT_EQ(rec.impacts.size(), 1u) << "trial " << trial;
    EXPECT_NEAR(rec.impacts[0].time, t_hit, 1e-12 * (1 + t_hit)) << "trial " << trial;
    EXPECT_NEAR(rec.impacts[0].gn, s1 + s2, 1e-12) << "trial " << trial;
  }
}

TEST(PairPrediction, GrazingPairCollidesOnlyWithImpactParameterBelowDiameter) {
  const double d = 1.0;
  for (const double occ : kOccupancies) {
    for (const double rel : {1e-6, 1e-9}) {
      // A moves along +x at unit speed; B at rest, offset sideways by the impact parameter b.
      const double b_in = d * (1 - rel);
      Simulation hit({disk(5, 10, 1, 0), disk(10, 10 + b_in, 0, 0)}, d, walls(20, 20),
                     ElasticRule{}, occ);
      Recorder rec;
      hit.set_observer(&rec);
      hit.run_until(8.0);
      ASSERT_EQ(rec.impacts.size(), 1u) << "b = d(1 - " << rel << ") must collide";
      const double s = std::sqrt(d * d - b_in * b_in);
      EXPECT_NEAR(rec.impacts[0].time, 5.0 - s, 1e-8) << "rel " << rel;
      // |g_n| = v cos(theta), sin(theta) = b/d.
      EXPECT_NEAR(rec.impacts[0].gn, s / d, 1e-6 * s + 1e-12) << "rel " << rel;

      const double b_out = d * (1 + rel);
      Simulation miss({disk(5, 10, 1, 0), disk(10, 10 + b_out, 0, 0)}, d, walls(20, 20),
                      ElasticRule{}, occ);
      Recorder rec2;
      miss.set_observer(&rec2);
      miss.run_until(8.0);
      EXPECT_EQ(rec2.impacts.size(), 0u) << "b = d(1 + " << rel << ") must miss";
      EXPECT_NEAR(miss.disks()[0].x, 13.0, 1e-12);
      EXPECT_EQ(miss.disks()[1].vx, 0.0);
    }
  }
}

TEST(PairPrediction, TouchingApproachingPairCollidesAtOnce) {
  for (const double occ : kOccupancies) {
    Simulation sim({disk(5, 10, 1, 0), disk(6, 10, 0, 0)}, 1.0, walls(20, 20), ElasticRule{}, occ);
    Recorder rec;
    sim.set_observer(&rec);
    sim.run_until(0.5);
    ASSERT_EQ(rec.impacts.size(), 1u);
    EXPECT_EQ(rec.impacts[0].time, 0.0);
    EXPECT_NEAR(sim.disks()[0].vx, 0.0, 1e-15);
    EXPECT_NEAR(sim.disks()[1].vx, 1.0, 1e-15);
    EXPECT_NEAR(sim.disks()[1].x, 6.5, 1e-14);
    EXPECT_EQ(sim.audit(), 0u);
  }
}

TEST(PairPrediction, TouchingRecedingOrSlidingPairNeverCollides) {
  for (const double occ : kOccupancies) {
    {
      Simulation sim({disk(5, 10, -1, 0), disk(6, 10, 1, 0)}, 1.0, walls(20, 20), ElasticRule{},
                     occ);
      Recorder rec;
      sim.set_observer(&rec);
      sim.run_until(2.0);
      EXPECT_EQ(rec.impacts.size(), 0u);
      EXPECT_NEAR(sim.disks()[0].x, 3.0, 1e-14);
      EXPECT_NEAR(sim.disks()[1].x, 8.0, 1e-14);
    }
    {
      // Tangential motion at contact: g_n = 0, not approaching.
      Simulation sim({disk(5, 10, 0, 1), disk(6, 10, 0, 0)}, 1.0, walls(20, 20), ElasticRule{},
                     occ);
      Recorder rec;
      sim.set_observer(&rec);
      sim.run_until(2.0);
      EXPECT_EQ(rec.impacts.size(), 0u);
    }
  }
}

TEST(PairPrediction, SlightlyOverlappedApproachingPairCollidesImmediately) {
  for (const double occ : kOccupancies) {
    for (const double overlap : {1e-14, 1e-10, 1e-6}) {
      const double d = 1.0;
      Simulation sim({disk(5, 10, 0.5, 0.1), disk(5 + d * (1 - overlap), 10, -0.5, 0.1)}, d,
                     walls(20, 20), ElasticRule{}, occ);
      Recorder rec;
      sim.set_observer(&rec);
      sim.run_until(0.25);
      ASSERT_EQ(rec.impacts.size(), 1u) << "overlap " << overlap;
      EXPECT_EQ(rec.impacts[0].time, 0.0) << "overlap " << overlap;
      EXPECT_NEAR(sim.disks()[0].vx, -0.5, 1e-12);
      EXPECT_NEAR(sim.disks()[1].vx, 0.5, 1e-12);
      EXPECT_NEAR(sim.disks()[0].vy, 0.1, 1e-15);
    }
    // Overlapped but receding: left alone, they separate.
    Simulation sim({disk(5, 10, -0.5, 0), disk(5.999, 10, 0.5, 0)}, 1.0, walls(20, 20),
                   ElasticRule{}, occ);
    Recorder rec;
    sim.set_observer(&rec);
    sim.run_until(1.0);
    EXPECT_EQ(rec.impacts.size(), 0u);
  }
}

TEST(PairPrediction, CollisionThroughThePeriodicBoundary) {
  for (const double occ : kOccupancies) {
    // Centres 0.6 apart through x = 0, d = 0.4, closing at 2: contact after 0.1.
    const double L = 10.0;
    Simulation sim({disk(0.3, 5, -1, 0), disk(L - 0.3, 5, 1, 0)}, 0.4, periodic(L, L),
                   ElasticRule{}, occ);
    Recorder rec;
    sim.set_observer(&rec);
    sim.run_until(0.2);
    ASSERT_EQ(rec.impacts.size(), 1u);
    EXPECT_NEAR(rec.impacts[0].time, 0.1, 1e-13);
    EXPECT_NEAR(sim.disks()[0].x, 0.3, 1e-13);  // bounced back after reaching 0.2
    EXPECT_NEAR(sim.disks()[1].x, L - 0.3, 1e-13);
  }
}

// ------------------------------------------------------------------ rules applied by the engine

TEST(EngineRules, ActivatedRuleDissipatesAboveThresholdOnly) {
  const CollisionRule rule = ActivatedRestitution{0.5, 3.0};
  {
    // |g_n| = 4 >= u* = 3: e = 0.5. v' = v -/+ (1 + e)/2 g_n: 2 - 0.75 * 4 = -1.
    Simulation sim({disk(5, 10, 2, 0), disk(8, 10, -2, 0)}, 1.0, walls(20, 20), rule);
    sim.run_until(1.0);
    const auto& c = sim.counters();
    EXPECT_EQ(c.collisions, 1u);
    EXPECT_EQ(c.activated_collisions, 1u);
    EXPECT_NEAR(sim.disks()[0].vx, -1.0, 1e-14);
    EXPECT_NEAR(sim.disks()[1].vx, 1.0, 1e-14);
    EXPECT_NEAR(c.energy_dissipated, (1 - 0.25) * 16 / 4, 1e-13);
    EXPECT_NEAR(sim.kinetic_energy(), 4.0 - c.energy_dissipated, 1e-13);
    EXPECT_NEAR(c.virial, 1.0 * 0.75 * 4, 1e-13);
  }
  {
    // |g_n| = 2 < 3: elastic, nothing dissipated, nothing activated.
    Simulation sim({disk(5, 10, 1, 0), disk(8, 10, -1, 0)}, 1.0, walls(20, 20), rule);
    sim.run_until(1.5);
    EXPECT_EQ(sim.counters().collisions, 1u);
    EXPECT_EQ(sim.counters().activated_collisions, 0u);
    EXPECT_EQ(sim.counters().energy_dissipated, 0.0);
    EXPECT_NEAR(sim.disks()[0].vx, -1.0, 1e-14);
  }
}

TEST(EngineRules, TcRuleUsesEachDisksPreviousCollisionTime) {
  // A hits B at t = 1 (neither collided before: inelastic, e = 0.8), B then carries
  // (1 + e)/2 = 0.9 to C, 1 away: t = 1 + 1/0.9, within tc of B's previous collision -> elastic.
  const double eps = 0.8;
  Simulation sim({disk(5, 10, 1, 0), disk(7, 10, 0, 0), disk(9, 10, 0, 0)}, 1.0, walls(30, 20),
                 TcRestitution{eps, 10.0});
  Recorder rec;
  sim.set_observer(&rec);
  sim.run_until(4.0);
  ASSERT_EQ(rec.impacts.size(), 2u);
  EXPECT_NEAR(rec.impacts[0].time, 1.0, 1e-13);
  EXPECT_EQ(rec.impacts[0].restitution, eps);
  EXPECT_NEAR(rec.impacts[1].time, 1.0 + 1.0 / 0.9, 1e-12);
  EXPECT_EQ(rec.impacts[1].restitution, 1.0);
  EXPECT_EQ(sim.counters().activated_collisions, 1u);
  EXPECT_NEAR(sim.disks()[0].vx, 0.1, 1e-14);
  EXPECT_NEAR(sim.disks()[1].vx, 0.0, 1e-14);
  EXPECT_NEAR(sim.disks()[2].vx, 0.9, 1e-14);
}

// ------------------------------------------------------------------ boundaries

namespace {
// Position of a free particle between elastic walls at r and L - r: unfold the motion.
double fold(double x0, double v, double t, double r, double L) {
  const double a = r, w = L - 2 * r;
  double s = std::fmod(x0 - a + v * t, 2 * w);
  if (s < 0) s += 2 * w;
  return a + (s <= w ? s : 2 * w - s);
}
}  // namespace

TEST(Boundaries, WallReflectionFollowsTheUnfoldedPath) {
  {
    // One disk, d = 1: hits x = 9.5 at t = 2.25, y = 7.5 at t = 5.
    Simulation sim({disk(5, 5, 2, 0.5)}, 1.0, walls(10, 8), ElasticRule{});
    sim.run_until(6.0);
    EXPECT_NEAR(sim.disks()[0].x, 2.0, 1e-13);
    EXPECT_NEAR(sim.disks()[0].y, 7.0, 1e-13);
    EXPECT_EQ(sim.disks()[0].vx, -2.0);
    EXPECT_EQ(sim.disks()[0].vy, -0.5);
    EXPECT_EQ(sim.counters().wall_collisions, 2u);
  }
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const double lx = 3 + 5 * u(rng), ly = 2 + 5 * u(rng), d = 0.5;
    const double x0 = d + (lx - 2 * d) * u(rng), y0 = d + (ly - 2 * d) * u(rng);
    const double vx = 4 * (u(rng) - 0.5), vy = 4 * (u(rng) - 0.5);
    Simulation sim({disk(x0, y0, vx, vy)}, d, walls(lx, ly), ElasticRule{}, trial % 2 ? 1.0 : 0.05);
    const double t = 100.0;  // dozens of reflections, and a clock rebase
    sim.run_until(t);
    EXPECT_NEAR(sim.disks()[0].x, fold(x0, vx, t, 0.5 * d, lx), 1e-10) << "trial " << trial;
    EXPECT_NEAR(sim.disks()[0].y, fold(y0, vy, t, 0.5 * d, ly), 1e-10) << "trial " << trial;
    EXPECT_EQ(std::abs(sim.disks()[0].vx), std::abs(vx));
    EXPECT_EQ(std::abs(sim.disks()[0].vy), std::abs(vy));
    EXPECT_NEAR(sim.time(), t, 1e-12);
  }
}

TEST(Boundaries, PeriodicWrapKeepsDisksInTheBox) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const double lx = 3 + 5 * u(rng), ly = 2 + 5 * u(rng);
    const double x0 = lx * u(rng), y0 = ly * u(rng);
    const double vx = 6 * (u(rng) - 0.5), vy = 6 * (u(rng) - 0.5);
    Simulation sim({disk(x0, y0, vx, vy)}, 0.3, periodic(lx, ly), ElasticRule{},
                   trial % 2 ? 1.0 : 0.02);
    const double t = 100.0;
    sim.run_until(t);
    const Disk& a = sim.disks()[0];
    EXPECT_GE(a.x, -1e-12);
    EXPECT_LE(a.x, lx + 1e-12);
    EXPECT_GE(a.y, -1e-12);
    EXPECT_LE(a.y, ly + 1e-12);
    // Same point on the torus as the straight line x0 + v t.
    const double ex = std::remainder(a.x - (x0 + vx * t), lx);
    const double ey = std::remainder(a.y - (y0 + vy * t), ly);
    EXPECT_NEAR(ex, 0.0, 1e-10) << "trial " << trial;
    EXPECT_NEAR(ey, 0.0, 1e-10) << "trial " << trial;
    EXPECT_EQ(a.vx, vx);
    EXPECT_EQ(a.vy, vy);
    EXPECT_EQ(sim.counters().wall_collisions, 0u);
    EXPECT_EQ(sim.audit(), 0u);
  }
}

TEST(Boundaries, PistonReflectsElasticallyInItsFrameAndBooksItsWork) {
  // Piston face at x = 0 moving at u_p = 0.5; disk (r = 0.5) at x = 5 moving at -1:
  // contact when 5 - t - 0.5 = 0.5 t, t = 3; then u' = 2 u_p - u = 2.
  Simulation sim({disk(5, 5, -1, 0.25)}, 1.0, walls(20, 10), ElasticRule{});
  sim.set_piston_speed(0.5);
  const double e0 = sim.kinetic_energy();
  sim.run_until(4.0);
  const auto& c = sim.counters();
  EXPECT_EQ(c.piston_collisions, 1u);
  EXPECT_EQ(c.wall_collisions, 0u);
  EXPECT_NEAR(sim.disks()[0].vx, 2.0, 1e-14);
  EXPECT_EQ(sim.disks()[0].vy, 0.25);
  EXPECT_NEAR(sim.disks()[0].x, 2.0 + 2.0 * 1.0, 1e-12);
  EXPECT_NEAR(sim.piston_position(), 2.0, 1e-14);
  EXPECT_NEAR(c.piston_work, 0.5 * (4.0 - 1.0), 1e-13);
  EXPECT_NEAR(sim.kinetic_energy() - e0, c.piston_work, 1e-13);

  // A disk slower than the piston, moving away from it, is caught up: u = 0.2 < u_p = 0.5.
  Simulation slow({disk(2, 5, 0.2, 0)}, 1.0, walls(20, 10), ElasticRule{});
  slow.set_piston_speed(0.5);
  slow.run_until(6.0);  // contact when 2 + 0.2 t - 0.5 = 0.5 t, t = 5: u' = 0.8
  EXPECT_EQ(slow.counters().piston_collisions, 1u);
  EXPECT_NEAR(slow.disks()[0].vx, 0.8, 1e-14);
  EXPECT_NEAR(slow.disks()[0].x, 3.0 + 0.8, 1e-12);
}

TEST(Boundaries, DensityAdaptedGridMovesWithThePiston) {
  // Two disks riding along with the piston (vx = u_p, vy = 0) never cross a cell face of a
  // grid in the piston frame; a grid at rest sees them cross one column after another.
  const double up = 3.0;
  const std::vector<Disk> riders = {disk(5, 3, up, 0), disk(9, 7, up, 0)};
  // Cells of about 2 lambda1 in both (0.02 disks per cell at this density).
  Simulation moving(riders, 1.0, walls(40, 10), ElasticRule{}, 0.02);
  moving.set_piston_speed(up);
  moving.regrid_profile(2.0);
  EXPECT_EQ(moving.grid_speed(), up);
  EXPECT_EQ(moving.grid_origin(), moving.piston_position());
  moving.run_until(8.0);  // the riders move 24 lambda1 with the piston, short of the far wall
  EXPECT_EQ(moving.counters().cell_crossings, 0u);
  EXPECT_EQ(moving.counters().piston_collisions, 0u);
  EXPECT_EQ(moving.audit(), 0u);
  EXPECT_DOUBLE_EQ(moving.grid_origin(), moving.piston_position());

  Simulation resting(riders, 1.0, walls(40, 10), ElasticRule{}, 0.02);
  resting.set_piston_speed(up);
  resting.run_until(8.0);
  EXPECT_EQ(resting.grid_speed(), 0.0);
  EXPECT_GE(resting.counters().cell_crossings, 2u * 10u);  // 24 lambda1 through 2-wide cells
  EXPECT_EQ(resting.audit(), 0u);
  for (std::size_t k = 0; k < riders.size(); ++k) {
    EXPECT_DOUBLE_EQ(moving.disks()[k].x, riders[k].x + up * 8.0);
    EXPECT_DOUBLE_EQ(resting.disks()[k].x, riders[k].x + up * 8.0);
  }
}

TEST(Boundaries, GridFollowsThePistonWhenItsSpeedChanges) {
  // A grid built in the frame of a fast piston must not be left ahead of a slower one (the
  // disks between the two would be outside it): set_piston_speed rebuilds it in the new frame.
  const Config cfg = gas_config(600, 0.05, false, 4.0);
  auto sim = make_simulation(cfg, 4);
  sim->run_until(1.0);
  const double lx = sim->boundaries().lx;
  sim->set_piston_speed(3.0);
  sim->regrid_profile(4 * sim->diameter());
  sim->run_until(sim->time() + 0.1 * lx / 3.0);
  ASSERT_EQ(sim->audit(), 0u);
  sim->set_piston_speed(0.5);
  EXPECT_EQ(sim->grid_speed(), 0.5);
  EXPECT_DOUBLE_EQ(sim->grid_origin(), sim->piston_position());
  sim->run_until(sim->time() + 0.2 * lx);
  EXPECT_EQ(sim->audit(), 0u);
  for (const auto& a : sim->disks())
    ASSERT_GE(a.x, sim->piston_position() + 0.5 * sim->diameter() * (1 - 1e-9));
}

TEST(Boundaries, PistonCompressedGasEnergyBalanceAndNoOverlaps) {
  // An elastic gas pushed by the piston: the kinetic energy gained equals the piston work
  // exactly (no dissipation), no disk passes the piston or another disk, also across regrids
  // onto density-adapted slabs.
  const Config cfg = gas_config(600, 0.05, false, 4.0);
  auto sim = make_simulation(cfg, 9);
  sim->run_until(2.0);
  const double e0 = sim->kinetic_energy();
  sim->reset_counters();
  const double lx = sim->boundaries().lx;
  const double up = 3.0;
  sim->set_piston_speed(up);
  const double t0 = sim->time();
  const double t_end = t0 + 0.4 * lx / up;
  int regrids = 0;
  for (double t = t0; t < t_end;) {
    t = std::min(t_end, t + 0.05 * lx / up);
    sim->run_until(t);
    ASSERT_EQ(sim->audit(), 0u) << "at t = " << t;
    const double piston = sim->piston_position();
    for (const auto& a : sim->disks()) ASSERT_GE(a.x, piston + 0.5 * sim->diameter() * (1 - 1e-9));
    sim->regrid_profile(4 * sim->diameter());
    ++regrids;
  }
  EXPECT_GT(sim->grid().slabs().size(), 1u);
  const auto& c = sim->counters();
  EXPECT_GT(c.piston_collisions, 100u);
  const double e1 = sim->kinetic_energy();
  EXPECT_NEAR(e1 - e0, c.piston_work, 1e-11 * e1)
      << "gained " << e1 - e0 << " vs piston work " << c.piston_work;
  EXPECT_GT(e1, 1.5 * e0);
}

TEST(EventProfile, EveryEventIsOfExactlyOneKindAndScansAddUp) {
  // A piston-compressed gas in a walled box, regridded on the way: every kind of event occurs.
  // Each event is exactly one kind; each impact and receding pair re-predicts both disks, every
  // other event one (a crossing by its fresh images unless its cached pair went stale), and
  // every rebuild (set_piston_speed, regrid_profile) predicts all N.
  const Config cfg = gas_config(600, 0.05, false, 4.0);
  auto sim = make_simulation(cfg, 5);
  sim->run_until(1.0);
  sim->reset_counters();
  const double lx = sim->boundaries().lx, up = 3.0;
  sim->set_piston_speed(up);
  std::uint64_t rebuilds = 1;
  const double t0 = sim->time();
  for (int k = 1; k <= 6; ++k) {
    sim->run_until(t0 + k * 0.05 * lx / up);
    sim->regrid_profile(4 * sim->diameter());
    ++rebuilds;
  }
  const auto& c = sim->counters();
  const auto& p = sim->profile();
  EXPECT_GT(c.collisions, 0u);
  EXPECT_GT(c.cell_crossings, 0u);
  EXPECT_GT(c.stale_events, 0u);
  EXPECT_GT(c.wall_collisions, 0u);
  EXPECT_GT(c.piston_collisions, 0u);
  EXPECT_GT(p.crossing_repredictions, 0u);
  const std::uint64_t kinds = c.collisions + p.receding + c.stale_events + c.cell_crossings +
                              c.wall_collisions + c.piston_collisions + p.idle;
  EXPECT_EQ(kinds, c.events) << "collisions " << c.collisions << " receding " << p.receding
                             << " stale " << c.stale_events << " crossings " << c.cell_crossings
                             << " walls " << c.wall_collisions << " piston " << c.piston_collisions
                             << " idle " << p.idle;
  const std::uint64_t n = sim->disks().size();
  EXPECT_EQ(p.full_scans, 2 * (c.collisions + p.receding) + c.stale_events + c.wall_collisions +
                              c.piston_collisions + p.crossing_repredictions + n * rebuilds);
  EXPECT_EQ(p.fresh_scans, c.cell_crossings - p.crossing_repredictions);
  EXPECT_GT(p.pair_tests, p.full_scans);  // several candidates per full scan at eta 0.05
  sim->reset_counters();
  EXPECT_EQ(sim->profile().full_scans, 0u);
}

// ------------------------------------------------------------------ conservation, determinism

TEST(Conservation, ElasticEnergyAndMomentumToRoundOffWithCleanAudit) {
  for (const double eta : {0.05, 0.4}) {
    const Config cfg = gas_config(1000, eta, true);
    auto sim = make_simulation(cfg, 3);
    const double e0 = sim->kinetic_energy();
    const double px0 = momentum(sim->disks(), true), py0 = momentum(sim->disks(), false);
    ASSERT_NEAR(px0, 0.0, 1e-12);
    for (int k = 1; k <= 10; ++k) {
      sim->run_until(10.0 * k);  // 100 tau1 in all: past the clock rebase at 64
      ASSERT_EQ(sim->audit(), 0u) << "eta " << eta << " t " << sim->time();
    }
    const auto& c = sim->counters();
    // One collision per disk per tau1 by the choice of units: N/2 per tau1.
    EXPECT_GT(c.collisions, 1000u * 100 / 2 * 0.9);
    const double n_ops = static_cast<double>(c.collisions);
    const double e1 = sim->kinetic_energy();
    // Round-off: each collision perturbs its pair's energy by a few ulps of O(1) numbers.
    EXPECT_NEAR(e1, e0, 8 * kEps * n_ops + 1e-12 * e0) << "eta " << eta;
    EXPECT_NEAR(momentum(sim->disks(), true), px0, 4 * kEps * std::sqrt(n_ops) * 10 + 1e-12);
    EXPECT_NEAR(momentum(sim->disks(), false), py0, 4 * kEps * std::sqrt(n_ops) * 10 + 1e-12);
    EXPECT_EQ(c.energy_dissipated, 0.0);
    EXPECT_EQ(c.wall_collisions, 0u);
  }
}

TEST(Conservation, ElasticEnergyConservedWithWalls) {
  const Config cfg = gas_config(800, 0.2, false, 3.0);
  auto sim = make_simulation(cfg, 4);
  const double e0 = sim->kinetic_energy();
  sim->run_until(50.0);
  EXPECT_EQ(sim->audit(), 0u);
  EXPECT_GT(sim->counters().wall_collisions, 100u);
  EXPECT_NEAR(sim->kinetic_energy(), e0, 8 * kEps * sim->counters().collisions + 1e-12 * e0);
}

TEST(Determinism, SameSeedGivesIdenticalDisks) {
  const Config cfg = gas_config(500, 0.2, true);
  auto a = make_simulation(cfg, 77);
  auto b = make_simulation(cfg, 77);
  auto c = make_simulation(cfg, 78);
  a->run_until(30.0);
  b->run_until(30.0);
  c->run_until(30.0);
  ASSERT_EQ(a->disks().size(), b->disks().size());
  bool any_diff = false;
  for (std::size_t i = 0; i < a->disks().size(); ++i) {
    const Disk &p = a->disks()[i], &q = b->disks()[i], &r = c->disks()[i];
    ASSERT_EQ(p.x, q.x) << "disk " << i;
    ASSERT_EQ(p.y, q.y) << "disk " << i;
    ASSERT_EQ(p.vx, q.vx) << "disk " << i;
    ASSERT_EQ(p.vy, q.vy) << "disk " << i;
    any_diff = any_diff || p.x != r.x || p.vx != r.vx;
  }
  EXPECT_EQ(a->counters().collisions, b->counters().collisions);
  EXPECT_EQ(a->counters().events, b->counters().events);
  EXPECT_TRUE(any_diff) << "a different seed gave the same state";
}

namespace {

// What a run did, for bit-for-bit comparisons: every impact, the event count, the end state.
struct RunRecord {
  Recorder rec;
  std::uint64_t events = 0;
  std::vector<Disk> final_state;
};

// A system event every `every` tau1 that only looks (every disk synchronised, nothing changed).
struct Ticker : SystemEvent {
  double every, next;
  explicit Ticker(double dt) : every(dt), next(dt) {}
  double next_time() const override { return next; }
  void execute(Simulation&) override { next += every; }
};

// Runs sim to t_end, recording; with a Ticker every tick tau1 if tick > 0.
RunRecord record_run(Simulation& sim, double t_end, double tick = 0.0) {
  RunRecord r;
  sim.set_observer(&r.rec);
  Ticker ticker(tick > 0 ? tick : Simulation::kNever);
  SystemEvent* sys[] = {&ticker};
  sim.run_until(t_end,
                tick > 0 ? std::span<SystemEvent* const>(sys) : std::span<SystemEvent* const>{});
  sim.set_observer(nullptr);
  r.events = sim.counters().events;
  r.final_state = sim.disks();
  return r;
}

void expect_same_run(const RunRecord& ref, const RunRecord& other) {
  ASSERT_EQ(other.rec.impacts.size(), ref.rec.impacts.size());
  EXPECT_EQ(other.events, ref.events);
  for (std::size_t m = 0; m < ref.rec.impacts.size(); ++m) {
    const PairImpact &p = ref.rec.impacts[m], &q = other.rec.impacts[m];
    ASSERT_TRUE(p.time == q.time && p.i == q.i && p.j == q.j && p.gn == q.gn)
        << "impact " << m << ": reference t = " << p.time << " (" << p.i << ", " << p.j
        << "), other t = " << q.time << " (" << q.i << ", " << q.j << ")";
  }
  for (std::size_t i = 0; i < ref.final_state.size(); ++i) {
    const Disk &p = ref.final_state[i], &q = other.final_state[i];
    ASSERT_TRUE(p.x == q.x && p.y == q.y && p.vx == q.vx && p.vy == q.vy) << "disk " << i;
  }
}

}  // namespace

// Every pair-test kernel (SSE2, 4-lane AVX2, 8-lane AVX-512) does the same IEEE operations per
// pair, so the choice must never change a run: the same impacts at the same times, the same
// final state, bit for bit. Dense periodic gas: full scans of ~8 candidates (both vector groups
// of AVX-512 in use) and shifted scans at the periodic edges; a walled box for the wall paths.
TEST(Determinism, EveryPairKernelGivesTheSameRun) {
  const PairKernel widest = Simulation::widest_pair_kernel();
  if (widest == PairKernel::kBaseline) GTEST_SKIP() << "this CPU has only the baseline kernel";
  for (const bool periodic_box : {true, false}) {
    const Config cfg = gas_config(3000, 0.5, periodic_box);
    std::vector<RunRecord> runs;
    for (int k = 0; k <= static_cast<int>(widest); ++k) {
      auto sim = make_simulation(cfg, 21);
      ASSERT_EQ(sim->set_pair_kernel(static_cast<PairKernel>(k)), static_cast<PairKernel>(k));
      sim->regrid_uniform();  // every prediction made again with this kernel
      runs.push_back(record_run(*sim, 40.0));
      ASSERT_GT(runs.back().rec.impacts.size(), 20000u);
    }
    for (int k = 1; k <= static_cast<int>(widest); ++k) {
      SCOPED_TRACE("kernel " + std::to_string(k) + " against the baseline, periodic " +
                   std::to_string(periodic_box));
      expect_same_run(runs[0], runs[k]);
    }
  }
}

// The calendar's far tier (engine/event_queue.hpp: from 2^19 disks, appends instead of list
// links for events beyond the present span) must never change a run: events pop in (time,
// disk) order whichever tier they waited in. Here with spans of one and of 8 buckets against
// the lists alone, through re-sorts (the far entries are renamed), clock rebases (the queue is
// rebuilt) and regrids; a walled box adds wall events, the periodic box shifted images.
TEST(Determinism, EveryCalendarLayoutGivesTheSameRun) {
  for (const bool periodic_box : {true, false}) {
    const Config cfg = gas_config(3000, 0.3, periodic_box);
    std::vector<RunRecord> runs;
    for (const int spans : {CalendarQueue::kAutoSpans, 0, 3}) {
      auto sim = make_simulation(cfg, 23);
      sim->set_queue_spans(spans);
      sim->regrid_uniform();  // the queue rebuilt in this layout
      runs.push_back(record_run(*sim, 40.0, 0.7));
      ASSERT_GT(runs.back().rec.impacts.size(), 20000u);
    }
    for (std::size_t k = 1; k < runs.size(); ++k) {
      SCOPED_TRACE("layout " + std::to_string(k) + " against the lists, periodic " +
                   std::to_string(periodic_box));
      expect_same_run(runs[0], runs[k]);
    }
  }
}

// Prefetching only moves data towards the core: no depth, and no switching between depths in
// the middle of a run (the tuner's trials, shortened here so that they switch hundreds of
// times), may change a run. Light and deep walk the calendar's buckets ahead; the run goes
// through system events (the tuner pauses), re-sorts and clock rebases; a walled box adds wall
// events, and the periodic box the shifted images.
TEST(Determinism, EveryPrefetchDepthGivesTheSameRun) {
  const Prefetch depths[] = {Prefetch::kNear, Prefetch::kLight, Prefetch::kDeep, Prefetch::kAuto};
  constexpr PrefetchTuner::Spans kSpans{
      .trial = 64, .passes = 4, .min_epoch = 256, .max_epoch = 1024};
  for (const bool periodic_box : {true, false}) {
    const Config cfg = gas_config(3000, 0.3, periodic_box);
    std::vector<RunRecord> runs;
    for (const Prefetch depth : depths) {
      auto sim = make_simulation(cfg, 23);
      sim->set_prefetch(depth, kSpans);
      ASSERT_EQ(sim->prefetch_setting(), depth);
      runs.push_back(record_run(*sim, 40.0, 0.25));
      ASSERT_GT(runs.back().rec.impacts.size(), 20000u);
      // At least one re-sort (every 32 events per disk) and two rebases (every 16 tau1).
      ASSERT_GT(runs.back().events, 32u * 3000u);
      if (depth == Prefetch::kAuto) {
        // The trials are counted in events, so how many rounds ran is known.
        EXPECT_GE(sim->prefetch_tuner().rounds(),
                  runs.back().events /
                      (PrefetchTuner::kDepths * kSpans.passes * kSpans.trial + kSpans.max_epoch));
      } else {
        EXPECT_EQ(sim->prefetch_depth(), depth);
        EXPECT_EQ(sim->prefetch_tuner().rounds(), 0u);
      }
    }
    for (std::size_t k = 1; k < runs.size(); ++k) {
      SCOPED_TRACE("prefetch " + std::to_string(k) + " against near, periodic " +
                   std::to_string(periodic_box));
      expect_same_run(runs[0], runs[k]);
    }
  }
}

// ------------------------------------------------------------------ brute-force reference

namespace {

struct RefImpact {
  double time, x, y, gn;
};

// Hits of each wall in a brute-force run: the piston (-x face), the far wall (+x), the y walls.
struct RefWallHits {
  std::size_t piston = 0, far = 0, y = 0;
};

// Independent O(N^2)-per-event EDMD in a walled box: every pair and wall checked at every step,
// all disks advanced together. The -x wall may be a piston with its face at x = piston_u t.
std::vector<RefImpact> brute_force(std::vector<Disk> d, double diameter, const Boundaries& box,
                                   double t_end, double piston_u = 0.0,
                                   RefWallHits* hits = nullptr) {
  const double lx = box.lx, ly = box.ly;
  const bool px = box.periodic_x, py = box.periodic_y;
  auto image = [&](double& dx, double& dy) {
    if (px) dx -= lx * std::round(dx / lx);
    if (py) dy -= ly * std::round(dy / ly);
  };
  std::vector<RefImpact> out;
  const double r = 0.5 * diameter, s2 = diameter * diameter;
  double t = 0;
  const std::size_t n = d.size();
  for (;;) {
    double best = std::numeric_limits<double>::infinity();
    int kind = -1;  // 0 pair, 1 wall x (or piston), 2 wall y
    std::size_t bi = 0, bj = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Disk& a = d[i];
      if (!px && a.vx < piston_u) {
        const double w = std::max(0.0, a.x - r - piston_u * t) / (piston_u - a.vx);
        if (w < best) {
          best = w;
          kind = 1;
          bi = i;
        }
      }
      if (!px && a.vx > 0) {
        const double w = std::max(0.0, lx - r - a.x) / a.vx;
        if (w < best) {
          best = w;
          kind = 1;
          bi = i;
        }
      }
      if (!py && a.vy < 0) {
        const double w = std::max(0.0, a.y - r) / -a.vy;
        if (w < best) {
          best = w;
          kind = 2;
          bi = i;
        }
      }
      if (!py && a.vy > 0) {
        const double w = std::max(0.0, ly - r - a.y) / a.vy;
        if (w < best) {
          best = w;
          kind = 2;
          bi = i;
        }
      }
      for (std::size_t j = i + 1; j < n; ++j) {
        const Disk& b = d[j];
        double dx = a.x - b.x, dy = a.y - b.y;
        image(dx, dy);
        const double dvx = a.vx - b.vx, dvy = a.vy - b.vy;
        const double bd = dx * dvx + dy * dvy;
        if (bd >= 0) continue;
        const double c = dx * dx + dy * dy - s2;
        double tt;
        if (c <= 0) {
          tt = 0;
        } else {
          const double v2 = dvx * dvx + dvy * dvy, disc = bd * bd - v2 * c;
          if (disc <= 0) continue;
          tt = c / (-bd + std::sqrt(disc));
        }
        if (tt < best) {
          best = tt;
          kind = 0;
          bi = i;
          bj = j;
        }
      }
    }
    if (t + best > t_end) return out;
    t += best;
    for (auto& a : d) {
      a.x += a.vx * best;
      a.y += a.vy * best;
      if (px) a.x -= lx * std::floor(a.x / lx);
      if (py) a.y -= ly * std::floor(a.y / ly);
    }
    if (kind == 1) {
      const bool at_piston = d[bi].x < 0.5 * lx;
      d[bi].vx = at_piston ? 2 * piston_u - d[bi].vx : -d[bi].vx;
      if (hits) ++(at_piston ? hits->piston : hits->far);
    } else if (kind == 2) {
      d[bi].vy = -d[bi].vy;
      if (hits) ++hits->y;
    } else {
      Disk &a = d[bi], &b = d[bj];
      double nx = a.x - b.x, ny = a.y - b.y;
      image(nx, ny);
      const double inv = 1 / std::hypot(nx, ny);
      nx *= inv;
      ny *= inv;
      const double gn = (a.vx - b.vx) * nx + (a.vy - b.vy) * ny;
      a.vx -= gn * nx;
      a.vy -= gn * ny;
      b.vx += gn * nx;
      b.vy += gn * ny;
      out.push_back({t, b.x + 0.5 * diameter * nx, b.y + 0.5 * diameter * ny, -gn});
    }
  }
}

// A dense block of disks in the left part of a walled box that expands into the empty rest:
// the density profile makes regrid_profile build slabs of different cell sizes.
std::vector<Disk> expanding_block(std::size_t nx, std::size_t ny, double spacing, double d,
                                  std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Disk> out;
  for (std::size_t i = 0; i < nx; ++i)
    for (std::size_t j = 0; j < ny; ++j) {
      const double phi = rng.angle();
      const double speed = 0.5 + rng.uniform();
      out.push_back(disk(d + i * spacing + 0.1 * spacing * rng.uniform(),
                         d + j * spacing + 0.1 * spacing * rng.uniform(), speed * std::cos(phi),
                         speed * std::sin(phi)));
    }
  return out;
}

// The engine's impacts against the reference's, in time order (near-simultaneous impacts at
// different places may be executed in either order), over the reference's impacts before
// t_cut: time (engine time minus t0), contact point (modulo the periodic box) and |g_n|.
void expect_reference_impacts(std::vector<PairImpact> got, const std::vector<RefImpact>& ref,
                              double t0, double t_cut, const Boundaries& box) {
  std::sort(got.begin(), got.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
  std::size_t m = 0;
  while (m < ref.size() && ref[m].time < t_cut) ++m;
  ASSERT_GT(m, 200u);
  ASSERT_GE(got.size(), m);
  for (std::size_t k = 0; k < m; ++k) {
    const double ex =
        box.periodic_x ? std::remainder(got[k].x - ref[k].x, box.lx) : got[k].x - ref[k].x;
    const double ey =
        box.periodic_y ? std::remainder(got[k].y - ref[k].y, box.ly) : got[k].y - ref[k].y;
    ASSERT_NEAR(got[k].time - t0, ref[k].time, 1e-8) << "impact " << k << " of " << m;
    ASSERT_NEAR(ex, 0.0, 1e-7) << "impact " << k << " of " << m;
    ASSERT_NEAR(ey, 0.0, 1e-7) << "impact " << k << " of " << m;
    ASSERT_NEAR(got[k].gn, ref[k].gn, 1e-7) << "impact " << k << " of " << m;
  }
}

}  // namespace

TEST(BruteForce, CollisionSequenceMatchesAnIndependentReference) {
  const double d = 0.5;
  struct Setup {
    const char* name;
    Boundaries box;
    std::size_t nx, ny;
    double spacing, t_end;
  };
  const Setup setups[] = {
      {"walls, expanding block", walls(24.0, 6.0), 12, 8, 0.7, 2.5},
      {"periodic, expanding block", periodic(14.0, 7.0), 12, 10, 0.6, 1.2},
  };
  for (const Setup& su : setups) {
    const auto start = expanding_block(su.nx, su.ny, su.spacing, d, 21);
    const auto ref = brute_force(start, d, su.box, su.t_end);
    ASSERT_GT(ref.size(), 200u) << su.name;
    // kFineRestamped: the event stamps restart every 7 events (every prediction made afresh),
    // as they do every 2^30 events in a long run, so stale-event detection across a restart
    // is checked against the reference too.
    enum Grid { kOneBigCell, kFine, kSlabs, kFineRestamped };
    for (const Grid grid : {kOneBigCell, kFine, kSlabs, kFineRestamped}) {
      SCOPED_TRACE(std::string(su.name) + ", grid " + std::to_string(grid));
      Simulation sim(start, d, su.box, ElasticRule{}, grid == kOneBigCell ? 1e3 : 0.2);
      if (grid == kFineRestamped) sim.set_stamp_refresh(7);
      if (grid == kSlabs) {
        sim.regrid_profile(1.0);
        ASSERT_GT(sim.grid().slabs().size(), 1u);
      }
      Recorder rec;
      sim.set_observer(&rec);
      sim.run_until(su.t_end);
      // Compare the impacts well before t_end.
      expect_reference_impacts(rec.impacts, ref, 0.0, 0.9 * su.t_end, su.box);
      EXPECT_EQ(sim.audit(), 0u);
    }
  }
}

// A piston driven into the block, in a grid at rest (the piston moves through its columns) and
// in a grid moving with the piston (the far wall moves through it): a disk meets a wall only
// from a cell the wall touches or moves through, which is what the engine's wall pruning
// (Simulation::set_wall_reach) relies on; the impacts must still be the reference's.
TEST(BruteForce, PistonDrivenCollisionSequenceMatchesTheReference) {
  const double d = 0.5, up = 1.2, t_end = 2.0;
  const Boundaries box = walls(9.5, 6.0);
  const auto start = expanding_block(12, 8, 0.7, d, 33);
  RefWallHits hits;
  const auto ref = brute_force(start, d, box, t_end, up, &hits);
  // Every wall is met many times, or the comparison would not test them.
  ASSERT_GT(hits.piston, 20u);
  ASSERT_GT(hits.far, 5u);
  ASSERT_GT(hits.y, 20u);
  enum Grid { kAtRest, kPistonFrame };
  for (const Grid grid : {kAtRest, kPistonFrame}) {
    SCOPED_TRACE(grid == kAtRest ? "grid at rest" : "grid in the piston frame");
    Simulation sim(start, d, box, ElasticRule{}, 0.2);
    sim.set_piston_speed(up);
    if (grid == kPistonFrame) {
      sim.regrid_profile(1.0);
      ASSERT_EQ(sim.grid_speed(), up);
    } else {
      ASSERT_EQ(sim.grid_speed(), 0.0);
    }
    Recorder rec;
    sim.set_observer(&rec);
    sim.run_until(t_end);
    EXPECT_GT(sim.counters().piston_collisions, 20u);
    // (The compressed gas collides often: round-off grows past 1e-7 by 0.9 t_end.)
    expect_reference_impacts(rec.impacts, ref, 0.0, 0.75 * t_end, box);
    EXPECT_EQ(sim.audit(), 0u);
  }
}

// The same comparison after the engine has rebased its clock (it does so once past 64 tau1):
// the brute-force reference starts from the engine's own state at t0 and both run on.
TEST(BruteForce, CollisionSequenceAfterClockRebaseMatchesTheReference) {
  const double d = 0.5;
  for (const Boundaries& box : {periodic(12.0, 8.0), walls(12.0, 8.0)}) {
    SCOPED_TRACE(box.periodic_x ? "periodic" : "walls");
    Simulation sim(expanding_block(14, 9, 0.6, d, 5), d, box, ElasticRule{}, 0.3);
    const double t0 = 70.0;
    sim.run_until(t0);
    ASSERT_EQ(sim.audit(), 0u);
    std::vector<Disk> start = sim.disks();
    const double span = 1.5;
    const auto ref = brute_force(start, d, box, span);
    Recorder rec;
    sim.set_observer(&rec);
    sim.run_until(t0 + span);
    expect_reference_impacts(rec.impacts, ref, t0, 0.9 * span, box);
  }
}

// A long dense run through many clock rebases and grid re-sorts with frequent audits: no
// overlap, and the collision count over [t0, t1] agrees with N/2 per tau1 times g/b2 (the
// units make the Enskog rate one collision per disk per tau1) within 5 Poisson-like standard
// deviations plus Henderson's 0.1% model error at eta = 0.3.
TEST(Conservation, LongDenseRunStaysOverlapFreeThroughRebases) {
  const Config cfg = gas_config(1500, 0.3, true);
  auto sim = make_simulation(cfg, 8);
  sim->run_until(20.0);
  sim->reset_counters();
  const double e0 = sim->kinetic_energy();
  for (int k = 1; k <= 30; ++k) {
    sim->run_until(20.0 + 10.0 * k);
    ASSERT_EQ(sim->audit(), 0u) << "t = " << sim->time();
  }
  const double c = static_cast<double>(sim->counters().collisions);
  const double expected = 0.5 * 1500 * 300.0;
  EXPECT_NEAR(c, expected, 5 * std::sqrt(expected) + 1e-3 * expected);
  EXPECT_NEAR(sim->kinetic_energy(), e0, 8 * kEps * c + 1e-12 * e0);
}

TEST(Crowding, CrowdedCellsThatAreSeveralImagesScanInBoundsAndStayOverlapFree) {
  // 96 disks packed into a band of a 40 x 4 box, periodic along y, whose grid is sized for the
  // mean density: the band's cells hold far more than a slot block (they spill), and with one
  // row of cells each cell is several of its own images. The scan buffer must hold every
  // spilled member once per image (it did not: a heap overflow, seen under valgrind).
  std::vector<Disk> d;
  for (int q = 0; q < 64; ++q) {
    const double x = 20.0 + 4.0 * (q + 0.5) / 64;
    for (int r = 0; r < (x < 22 ? 2 : 1); ++r)
      d.push_back(disk(x, 0.3 + 3.4 * (r + 0.5 * (q % 2)) / 2, std::cos(0.7 * q + r),
                       std::sin(1.3 * q - r)));
  }
  Boundaries box = walls(40.0, 4.0);
  box.periodic_y = true;
  Simulation sim(std::move(d), 1e-3, box, ElasticRule{});
  const double e0 = sim.kinetic_energy();
  sim.run_until(3.0);
  EXPECT_EQ(sim.audit(), 0u);
  EXPECT_GT(sim.counters().collisions + sim.counters().wall_collisions, 0u);
  EXPECT_NEAR(sim.kinetic_energy(), e0, 1e-12 * e0);
}

// ------------------------------------------------------------------ the caller's view

namespace {

// Copies disks() when it runs, at fixed times.
struct ViewTaker : SystemEvent {
  std::vector<double> times;
  std::size_t next = 0;
  std::vector<std::vector<Disk>> seen;
  explicit ViewTaker(std::vector<double> t) : times(std::move(t)) {}
  double next_time() const override { return next < times.size() ? times[next] : kNever; }
  void execute(Simulation& sim) override {
    seen.push_back(sim.disks());
    ++next;
  }
  static constexpr double kNever = Simulation::kNever;
};

void expect_same_view(const std::vector<Disk>& a, const std::vector<Disk>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].x, b[k].x) << what << ", disk " << k;
    ASSERT_EQ(a[k].y, b[k].y) << what << ", disk " << k;
    ASSERT_EQ(a[k].vx, b[k].vx) << what << ", disk " << k;
    ASSERT_EQ(a[k].t, b[k].t) << what << ", disk " << k;
    ASSERT_EQ(a[k].count, b[k].count) << what << ", disk " << k;
    ASSERT_EQ(a[k].cell, b[k].cell) << what << ", disk " << k;
  }
}

}  // namespace

// sync() skips the copy when nothing it shows has changed. What a system event sees must not
// depend on that: a second observer at the same times sees what one alone sees, and a rebuild
// between events (new cells, every stamp restarted at 0) shows in the next view.
TEST(CallerView, SharedSystemEventTimesAndRebuildsShowTheStateNow) {
  const Config cfg = gas_config(400, 0.2, false);
  const std::vector<double> times = {0.5, 1.0, 1.0, 1.5};
  auto alone = make_simulation(cfg, 5);
  auto both = make_simulation(cfg, 5);
  ViewTaker solo(times), first(times), second(times);
  SystemEvent* one[] = {&solo};
  SystemEvent* two[] = {&first, &second};
  alone->run_until(2.0, one);
  both->run_until(2.0, two);
  ASSERT_EQ(solo.seen.size(), times.size());
  ASSERT_EQ(second.seen.size(), times.size());
  for (std::size_t s = 0; s < times.size(); ++s) {
    expect_same_view(solo.seen[s], first.seen[s], "the first of two observers");
    expect_same_view(solo.seen[s], second.seen[s], "the second of two observers");
  }

  // A rebuild with no event since the last view: cells and stamps change all the same.
  auto sim = make_simulation(cfg, 5);
  sim->run_until(1.0);
  std::size_t stamped = 0;
  for (const Disk& d : sim->disks()) stamped += d.count != 0;
  ASSERT_GT(stamped, 0u) << "the test needs disks whose stamp a rebuild restarts";
  sim->regrid_profile(0.5);
  sim->sync();
  for (std::size_t k = 0; k < sim->disks().size(); ++k) {
    const Disk& d = sim->disks()[k];
    ASSERT_EQ(d.count, 0u) << "disk " << k << ": the view kept its stamp from before the rebuild";
    const std::int32_t cell = sim->grid().locate(d.x - sim->grid_origin(), d.y);
    ASSERT_EQ(d.cell, cell) << "disk " << k << ": the view kept its cell from before the rebuild";
  }
}
