// The virial_pressure observable (observe/virial_pressure.hpp) against answers known exactly or
// from kinetic theory: the strip formulas on hand-made sums; the kinetic part unbiased in
// strips of a few disks (synthetic Maxwellian gas); the strips' collisional sums adding up to
// the engine's own virial; in an equilibrium fluid the measured Z against the exact hard-disk
// compressibility (Kolafa-Rottner) at eta = 0.1, 0.4, 0.65; behind a piston-driven shock the
// pressure next to the piston against the force on the piston and the Rayleigh line
// p1 + rho1 D u_p; and exact save/load/merge/HDF5 round trips.
// Units: lengths lambda1, speeds u_rms1, times tau1, T in u_rms1^2, p in rho1 u_rms1^2.
#include "observe/virial_pressure.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "../scenario/equilibrium_helpers.hpp"
#include "io/atomic_file.hpp"
#include "io/hdf5.hpp"
#include "scenario/equilibrium.hpp"
#include "scenario/setup.hpp"
#include "scenario/shock.hpp"
#include "synthetic_gas.hpp"
#include "theory/eos.hpp"

namespace fs = std::filesystem;
using namespace hardshock;
using namespace hardshock::testing;

namespace {

std::string saved(const Observable& o) {
  io::OutArchive ar;
  o.save(ar);
  return ar.bytes();
}

fs::path temp_path(const std::string& tag) {
  return fs::path(::testing::TempDir()) /
         ("hardshock_virial_" + std::to_string(::getpid()) + "_" + tag);
}

}  // namespace

TEST(VirialProfile, StripFieldsAreTheirFormulas) {
  // Two strips of a 2 x 3 box at n1 = 10 per lambda1^2: 60 disks per strip at rho = rho1.
  const VirialStrips g{
      .strips = 2, .width = 2.0, .ly = 3.0, .number_density = 10.0, .packing_fraction = 0.05};
  VirialFrameSums s;
  s.assign(2);
  // Strip 0: 120 disks (rho = 2 rho1), mean velocity (1, 0), peculiar sum of squares 240.
  s.count[0] = 120;
  s.sum_vx[0] = 120;
  s.sum_v2[0] = 120 + 240;
  s.virial[0] = 36.0;
  // Strip 1: one disk: a density, nothing else.
  s.count[1] = 1;
  s.sum_vx[1] = 0.3;
  s.sum_v2[1] = 0.09;
  const double window = 0.5;
  const VirialProfile p = virial_profile(g, s, window);
  const double T = 240.0 / (2 * 119);  // unbiased: sum |c|^2 / (2 (N - 1))
  EXPECT_DOUBLE_EQ(p.density[0], 2.0);
  EXPECT_NEAR(p.temperature[0], T, 1e-14);
  EXPECT_NEAR(p.kinetic[0], 2.0 * T, 1e-13);
  const double coll = 36.0 / (2 * 6.0 * window * 10.0);  // sum d|J| / (2 A dt n1)
  EXPECT_NEAR(p.collisional[0], coll, 1e-14);
  EXPECT_NEAR(p.pressure[0], 2.0 * T + coll, 1e-13);
  EXPECT_NEAR(p.helfand[0], theory::helfand_pressure(2.0, T, 0.1), 1e-12);
  EXPECT_NEAR(p.eos[0], 2.0 * T * theory::kolafa_rottner_z(0.1), 1e-12);
  EXPECT_NEAR(p.compressibility[0], (2.0 * T + coll) / (2.0 * T), 1e-13);
  EXPECT_DOUBLE_EQ(p.density[1], 1.0 / 60);
  EXPECT_TRUE(std::isnan(p.temperature[1]) && std::isnan(p.pressure[1]));
  // Frame 0 closes no window: no collisional part, no measured pressure.
  const VirialProfile p0 = virial_profile(g, s, 0.0);
  EXPECT_TRUE(std::isnan(p0.collisional[0]) && std::isnan(p0.pressure[0]));
  EXPECT_NEAR(p0.kinetic[0], 2.0 * T, 1e-13);
}

TEST(VirialPressure, KineticPressureIsUnbiasedInStripsOfFourDisks) {
  // Ideal gas at T = 0.7 with a drift, 4 disks per strip (N - 1 against N is 25% here): the
  // mean over strips and frames of p_kin is n T within 4 SE.
  const double T = 0.7, lx = 200, ly = 1, w = 1;
  const std::size_t per_strip = 4, strips = 200;
  synthetic::Normal normal(7);
  const ObservableSetup setup{.n = per_strip * strips,
                              .lx = lx,
                              .ly = ly,
                              .number_density = static_cast<double>(per_strip) / (w * ly),
                              .t_start = 0,
                              .duration = 0,
                              .realization = 0};
  double sum = 0, sum2 = 0, m = 0;
  for (int frame = 0; frame < 50; ++frame) {
    std::vector<Disk> disks;
    for (std::size_t i = 0; i < strips; ++i)
      for (std::size_t q = 0; q < per_strip; ++q) {
        const auto [vx, vy] = synthetic::maxwellian(normal, T);
        disks.push_back(synthetic::disk(w * (static_cast<double>(i) + 0.25 + 0.15 * q),
                                        0.1 + 0.2 * static_cast<double>(q), vx + 2.0, vy - 1.0));
      }
    Simulation sim(std::move(disks), synthetic::kTinyDiameter, synthetic::box(lx, ly, true),
                   ElasticRule{});
    VirialPressure obs(setup, {.strip = w, .interval = 1, .piston_frame = false});
    obs.finish(sim);  // the single frame at t = 0
    ASSERT_EQ(obs.frames(), 1u);
    const VirialProfile p = obs.profile(0);
    for (std::size_t i = 0; i < strips; ++i) {
      ASSERT_DOUBLE_EQ(p.density[i], 1.0);  // rho = rho1: p_kin is n T in units of n1
      sum += p.kinetic[i];
      sum2 += p.kinetic[i] * p.kinetic[i];
      m += 1;
    }
  }
  const double mean = sum / m, se = std::sqrt((sum2 / m - mean * mean) / (m - 1));
  EXPECT_NEAR(mean, T, 4 * se) << "strip kinetic pressure " << mean << " +- " << se
                               << " vs n T = " << T << " (rho1 u_rms1^2)";
}

TEST(VirialPressure, StripsAddUpToTheEngineVirialOfTheSameImpacts) {
  // An elastic fluid at eta = 0.3: every impact between the first frame and the last lands in
  // exactly one strip, so the strips' sums add up to the engine's own counter.
  EqParams prm;
  prm.n = 600;
  prm.eta = 0.3;
  const Config cfg = equilibrium_config(prm);
  auto sim = make_simulation(cfg, 5);
  sim->run_until(2.0);
  sim->reset_counters();
  const SystemGeometry g = geometry_from(cfg);
  ObservableSetup setup = observable_setup(cfg, g, sim->time(), 3.0);
  setup.realization = 0;
  VirialPressure obs(setup, {.strip = g.lx / 7.3, .interval = 0.25, .piston_frame = false});
  sim->set_observer(obs.collision_observer());
  SystemEvent* sys[] = {obs.system_event()};
  sim->run_until(sim->time() + 3.0, sys);
  obs.finish(*sim);
  ASSERT_EQ(obs.frames(), 13u);
  double total = 0;
  for (std::size_t k = 0; k < obs.frames(); ++k)
    for (double v : obs.frame_sums(k).virial) total += v;
  const double engine = sim->counters().virial;
  EXPECT_GT(engine, 0);
  EXPECT_NEAR(total, engine, 1e-12 * engine)
      << "strips " << total << " vs engine " << engine << " over " << sim->counters().collisions
      << " collisions";
}

struct EosCase {
  double eta, thermalize;
};
class VirialPressureEquilibrium : public ::testing::TestWithParam<EosCase> {};

TEST_P(VirialPressureEquilibrium, CompressibilityIsTheExactHardDiskZ) {
  // Z = p / (n T) of the box from the observable, 8 realizations, against Kolafa-Rottner (the
  // exact virial coefficients and MD, ~1e-4 in Z), within 4 SE plus that accuracy. Helfand's Z
  // (the paper's) is off by 0.4% at eta 0.1 and 7% at 0.65: the test tells them apart at 0.4.
  EqParams p;
  p.eta = GetParam().eta;
  p.n = 1500;
  p.thermalize = GetParam().thermalize;
  p.duration = 60;
  p.realizations = 8;
  p.seed = 3;
  Config cfg = equilibrium_config(p);
  cfg.set("observe.list=virial_pressure");
  cfg.set("observe.virial_pressure.interval=0.5");
  const auto runs = run_each(cfg);
  const Stat z = stat_of_key(runs, "virial_pressure_compressibility");
  const double kr = theory::kolafa_rottner_z(p.eta);
  const double tol = 4 * z.se + 1e-4 * kr;
  EXPECT_NEAR(z.mean, kr, tol) << "eta " << p.eta << ": measured Z = " << z.mean << " +- " << z.se
                               << ", Kolafa-Rottner " << kr;
  // The scenario's own Z (engine virial over the whole run) is the same measurement over a
  // slightly different window: within 4 SE of each other.
  const Stat zs = stat_of_key(runs, "compressibility");
  EXPECT_NEAR(z.mean, zs.mean, 4 * std::hypot(z.se, zs.se));
  if (p.eta >= 0.4) {
    const double helfand = theory::helfand_z(p.eta);
    EXPECT_GT(std::abs(z.mean - helfand), 4 * z.se)
        << "eta " << p.eta << ": Z = " << z.mean << " indistinguishable from Helfand's " << helfand;
  }
}

INSTANTIATE_TEST_SUITE_P(Densities, VirialPressureEquilibrium,
                         ::testing::Values(EosCase{0.1, 10.0}, EosCase{0.4, 20.0},
                                           EosCase{0.65, 40.0}),
                         [](const auto& info) {
                           return "eta" + std::to_string(static_cast<int>(info.param.eta * 100));
                         });

TEST(VirialPressure, PressureAtThePistonIsTheForceOnItAndTheRayleighLine) {
  // The paper's u_p/u* = 2, eps = 0.95 shock in a channel 2 lambda1 wide (3,480 disks), 6
  // realizations. Momentum: the force per length on the piston (engine: piston work / (u_p t))
  // is p1 + rho1 D u_p for a front moving at D; the virial pressure of the strips next to the
  // piston (piston frame) measures the same stress from the gas side.
  Config cfg;  // paper/grid_r2.0_eps0.95.toml in a narrow channel
  cfg.set("scenario=shock");
  cfg.set("collision.model=activated");
  cfg.set("collision.restitution=0.95");
  cfg.set("collision.threshold=10.0");
  cfg.set("piston.speed=20.0");
  cfg.set("run.piston_displacement=156.0");
  cfg.set("system.n=3480");
  cfg.set_value("system.aspect_ratio", 10.052325581395349 * 30000 / 3480);
  cfg.set("run.realizations=6");
  cfg.set("observe.list=virial_pressure");
  cfg.validate();
  const fs::path out = temp_path("shock");
  fs::remove_all(out);
  nlohmann::json s;
  {
    io::OutputDir dir(out);
    RunOptions opt;
    opt.jobs = 2;
    opt.end_realization = 6;
    s = run_shock(cfg, opt, dir);
    dir.keep();
  }
  const double mech = s.at("virial_pressure_piston_mechanical"),
               mech_se = s.at("virial_pressure_piston_mechanical_stderr");
  const double vir = s.at("virial_pressure_piston"), vir_se = s.at("virial_pressure_piston_stderr");
  const double d = s.at("shock_speed"), d_se = s.at("shock_speed_stderr");
  const double up = cfg.real("piston.speed"), eta1 = cfg.real("system.packing_fraction");
  const double p1 = theory::helfand_pressure(1.0, 0.5, eta1);
  const double rayleigh = p1 + d * up, rayleigh_se = d_se * up;
  EXPECT_NEAR(vir, mech, 4 * std::hypot(vir_se, mech_se))
      << "virial pressure at the piston " << vir << " +- " << vir_se << ", force on it " << mech
      << " +- " << mech_se;
  EXPECT_NEAR(mech, rayleigh, 4 * std::hypot(mech_se, rayleigh_se))
      << "force on the piston " << mech << " +- " << mech_se << ", p1 + rho1 D u_p = " << rayleigh
      << " +- " << rayleigh_se;
  auto f = io::h5::File::open_read(out / "fields.h5");
  EXPECT_EQ(f.open_group("virial_pressure").attr<std::int64_t>("realizations").at(0), 6);
  EXPECT_NE(f.open_dataset("virial_pressure/pressure").attr_string("units").find("rho1"),
            std::string::npos);
  fs::remove_all(out);
}

namespace {
// Realization k of a small equilibrium fluid, sampled over 4 frames.
std::unique_ptr<VirialPressure> realization(const Config& cfg, std::int64_t k) {
  const SystemGeometry g = geometry_from(cfg);
  auto sim = make_simulation(cfg, 100 + static_cast<std::uint64_t>(k));
  sim->run_until(1.0);
  ObservableSetup setup = observable_setup(cfg, g, 1.0, 0.6);
  setup.realization = k;
  auto obs = std::make_unique<VirialPressure>(
      setup, VirialPressure::Options{.strip = g.lx / 5, .interval = 0.2, .piston_frame = false});
  sim->set_observer(obs->collision_observer());
  SystemEvent* sys[] = {obs->system_event()};
  sim->run_until(1.6, sys);
  obs->finish(*sim);
  return obs;
}
std::unique_ptr<VirialPressure> blank(const Config& cfg) {
  const SystemGeometry g = geometry_from(cfg);
  return std::make_unique<VirialPressure>(
      observable_setup(cfg, g, 1.0, 0.6),
      VirialPressure::Options{.strip = g.lx / 5, .interval = 0.2, .piston_frame = false});
}
// Every field's mean and standard error as bytes (NaN where undefined compares equal).
std::map<std::string, std::string> contents(const VirialPressure& v, const fs::path& p) {
  {
    auto f = io::h5::File::create(p);
    auto g = f.create_group("virial_pressure");
    v.write(g);
    f.close();
  }
  std::map<std::string, std::string> out;
  auto f = io::h5::File::open_read(p);
  for (const std::string& name : VirialPressure::field_names())
    for (const std::string& ds : {name, name + "_stderr"}) {
      const auto v = f.open_dataset("virial_pressure/" + ds).read<double>().data;
      out[ds].assign(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
    }
  return out;
}
}  // namespace

TEST(VirialPressure, SaveLoadMergeAndHdf5RoundTripsAreExactAndOrderFree) {
  EqParams prm;
  prm.n = 300;
  prm.eta = 0.2;
  const Config cfg = equilibrium_config(prm);
  // Merged 0, 1, 2 in order against 2, 0, 1 (with a save/load of each on the way).
  auto a = blank(cfg), b = blank(cfg);
  for (std::int64_t k : {0, 1, 2}) a->merge(*realization(cfg, k));
  for (std::int64_t k : {2, 0, 1}) {
    auto r = realization(cfg, k);
    auto copy = blank(cfg);
    io::InArchive in(saved(*r), "test");
    copy->load(in);
    b->merge(*copy);
  }
  EXPECT_EQ(saved(*a), saved(*b));
  const fs::path pa = temp_path("a.h5"), pb = temp_path("b.h5");
  const auto ca = contents(*a, pa);
  // Read back, then merge a fourth realization: the same as merging all four in memory.
  auto c = blank(cfg);
  {
    auto f = io::h5::File::open_read(pa);
    c->read(f.open_group("virial_pressure"));
  }
  EXPECT_EQ(contents(*c, pb), ca);
  auto r3 = realization(cfg, 3);
  a->merge(*r3);
  c->merge(*r3);
  EXPECT_EQ(contents(*a, pa), contents(*c, pb));
  double p11 = 0;  // frame 1, strip 1: a measured pressure
  std::memcpy(&p11, ca.at("pressure").data() + (5 + 1) * sizeof(double), sizeof(double));
  EXPECT_GT(p11, 0);
  fs::remove(pa);
  fs::remove(pb);
}
