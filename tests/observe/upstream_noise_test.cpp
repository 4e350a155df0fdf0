// The upstream_noise observable (observe/upstream_noise.hpp): its structure factor is exactly 1
// for independent disks (each strip weighted by its own count: a mean count biases it by
// 1 + 1/N) and the hard-disk fluid's S0(eta) = (1 - eta)^3 / (1 + eta) at long wavelengths in an
// equilibrium fluid at eta = 0.2; the zone and 'ahead' regions are where the front says, a
// density wave of the zone shows at its mode; merges, saves and HDF5 round trips are exact.
// Units: lengths lambda1, speeds u_rms1, times tau1.
#include "observe/upstream_noise.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "../scenario/equilibrium_helpers.hpp"
#include "engine/rng.hpp"
#include "io/hdf5.hpp"
#include "scenario/setup.hpp"
#include "synthetic_gas.hpp"
#include "theory/eos.hpp"

namespace fs = std::filesystem;
using namespace hardshock;

namespace {

// Bins disks into strips of width w (x from 0) and ny cells along y: counts[strip * ny + j].
std::vector<double> bin(const std::vector<Disk>& disks, double w, std::size_t strips, double ly,
                        std::size_t ny) {
  std::vector<double> c(strips * ny, 0.0);
  for (const Disk& a : disks) {
    const auto s = static_cast<std::size_t>(a.x / w);
    const auto j = std::min(ny - 1, static_cast<std::size_t>(a.y / (ly / static_cast<double>(ny))));
    if (s < strips) c[s * ny + j] += 1;
  }
  return c;
}

struct Running {
  double sum = 0, sum2 = 0, n = 0;
  void add(double v) {
    sum += v;
    sum2 += v * v;
    n += 1;
  }
  double mean() const { return sum / n; }
  double se() const { return std::sqrt((sum2 / n - mean() * mean()) / (n - 1)); }
};

}  // namespace

TEST(UpstreamNoise, StructureFactorOfIndependentDisksIsOne) {
  // 20 disks per strip on average (Poisson in the strip: the strip counts vary), 16 cells.
  Rng rng(3);
  const std::size_t strips = 200, ny = 16;
  const double w = 1, ly = 8, lx = w * static_cast<double>(strips);
  Running s;
  for (int rep = 0; rep < 40; ++rep) {
    std::vector<Disk> d;
    for (int i = 0; i < 20 * 200; ++i)
      d.push_back(synthetic::disk(lx * rng.uniform(), ly * rng.uniform()));
    const RegionSpectrum r = region_spectrum(bin(d, w, strips, ly, ny), ny, 0, strips, 1.0);
    ASSERT_EQ(r.structure.size(), ny / 2);
    for (double v : r.structure) s.add(v);
  }
  EXPECT_NEAR(s.mean(), 1.0, 4 * s.se())
      << "S(k) of Poisson disks " << s.mean() << " +- " << s.se();
}

TEST(UpstreamNoise, LongWavelengthStructureFactorOfTheHardDiskFluidIsS0) {
  // An elastic hard-disk fluid at eta = 0.2 (S0 = 0.427), 4,000 disks in a square box of
  // ~126 d: modes k = 1, 2 have q d = 2 pi k / 126 <= 0.1, where S(q) = S0 (1 + O((q d)^2)).
  hardshock::testing::EqParams p;
  p.n = 4000;
  p.eta = 0.2;
  const Config cfg = hardshock::testing::equilibrium_config(p);
  const SystemGeometry g = geometry_from(cfg);
  auto sim = make_simulation(cfg, 9);
  const std::size_t ny = 32, strips = 4;
  const double w = g.lx / static_cast<double>(strips);
  Running s;
  for (int k = 0; k < 60; ++k) {
    sim->run_until(200.0 + 2.0 * k);  // long modes relax slowly from the lattice start
    const RegionSpectrum r =
        region_spectrum(bin(sim->disks(), w, strips, g.ly, ny), ny, 0, strips, 1);
    s.add(0.5 * (r.structure[0] + r.structure[1]));
  }
  const double s0 = theory::helfand_s0(p.eta);
  EXPECT_NEAR(s.mean(), s0, 4 * s.se() + 0.03 * s0)
      << "S(k = 1, 2) of the eta = 0.2 fluid " << s.mean() << " +- " << s.se() << ", S0 " << s0;
  EXPECT_GT(std::abs(s.mean() - 1.0), 8 * s.se()) << "S(k) indistinguishable from Poisson";
}

namespace {
// A shocked-looking gas: moving at u_p in [0, 10) with a density wave of mode 2 along y, at
// rest and uniform beyond; the piston face at x = 0.
std::vector<Disk> shocked(std::uint64_t seed, double up, double ly) {
  Rng rng(seed);
  std::vector<Disk> d;
  for (int i = 0; i < 40000; ++i) {
    const double x = 10.0 * rng.uniform(), y = ly * rng.uniform();
    const double keep = 0.5 * (1 + 0.8 * std::cos(2 * std::numbers::pi * 2 * y / ly));
    if (rng.uniform() < keep) d.push_back(synthetic::disk(x, y, up, 0));
  }
  for (int i = 0; i < 8000; ++i)
    d.push_back(synthetic::disk(10.0 + 20.0 * rng.uniform(), ly * rng.uniform()));
  return d;
}
UpstreamNoise make(std::int64_t k) {
  const ObservableSetup setup{
      .n = 0, .lx = 30, .ly = 8, .t_start = 0, .duration = 1.0, .realization = k};
  return UpstreamNoise(setup, {.strip = 0.5,
                               .cell = 0.5,
                               .interval = 1.0,
                               .gap = 1.0,
                               .depth = 8.0,
                               .piston_speed = 3.0,
                               .number_density = 8000 / (20.0 * 8)});
}
}  // namespace

TEST(UpstreamNoise, LateFramesSeparateTheZoneFromTheGasAhead) {
  // Drive the observable through a simulation of free-streaming disks (tiny diameter): frame 0
  // at t = 0 and frame 1 at t = 1 (the late third of a unit duration).
  const double up = 3.0, ly = 8;
  Simulation sim(shocked(7, up, ly), synthetic::kTinyDiameter, synthetic::box(30, ly, true),
                 ElasticRule{});
  UpstreamNoise obs = make(0);
  SystemEvent* sys[] = {obs.system_event()};
  sim.run_until(1.0, sys);
  obs.finish(sim);
  ObservableScalars sc;
  obs.scalars(sc);
  // The zone moved with the piston (at rest here: the piston face stays at 0, the gas moved
  // 3 lambda1): its wave is at mode 2, Ly/2 = 4; the gas ahead is uniform (S ~ 1).
  EXPECT_DOUBLE_EQ(sc.at("upstream_noise_zone_peak_wavelength"), ly / 2);
  EXPECT_NEAR(sc.at("upstream_noise_ahead_s"), 1.0, 0.25);
}

namespace {
UpstreamNoise realization(std::int64_t k) {
  Simulation sim(shocked(20 + static_cast<std::uint64_t>(k), 3.0, 8), synthetic::kTinyDiameter,
                 synthetic::box(30, 8, true), ElasticRule{});
  UpstreamNoise obs = make(k);
  SystemEvent* sys[] = {obs.system_event()};
  sim.run_until(1.0, sys);
  obs.finish(sim);
  return obs;
}
std::string bytes_of(const UpstreamNoise& o, const fs::path& p) {
  {
    auto f = io::h5::File::create(p);
    auto g = f.create_group("upstream_noise");
    o.write(g);
    f.close();
  }
  std::string out;
  auto f = io::h5::File::open_read(p);
  for (const char* n : {"initial", "ahead", "zone"})
    for (const std::string ds :
         {std::string(n), std::string(n) + "_stderr", std::string(n) + "_per_realization"}) {
      const auto v = f.open_dataset("upstream_noise/" + ds).read<double>().data;
      out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
    }
  return out;
}
}  // namespace

TEST(UpstreamNoise, MergesSavesAndHdf5RoundTripsAreExactAndOrderFree) {
  UpstreamNoise a = make(-1), b = make(-1);
  for (std::int64_t k : {0, 1, 2}) a.merge(realization(k));
  for (std::int64_t k : {2, 0, 1}) {
    UpstreamNoise r = realization(k), copy = make(k);
    io::OutArchive out;
    r.save(out);
    io::InArchive in(out.bytes(), "test");
    copy.load(in);
    b.merge(copy);
  }
  const fs::path pa =
      fs::path(::testing::TempDir()) / ("un_a_" + std::to_string(::getpid()) + ".h5");
  const fs::path pb =
      fs::path(::testing::TempDir()) / ("un_b_" + std::to_string(::getpid()) + ".h5");
  const std::string ca = bytes_of(a, pa);
  EXPECT_EQ(ca, bytes_of(b, pb));
  UpstreamNoise c = make(-1);
  {
    auto f = io::h5::File::open_read(pa);
    c.read(f.open_group("upstream_noise"));
  }
  EXPECT_EQ(bytes_of(c, pb), ca);
  EXPECT_THROW(c.merge(realization(1)), std::runtime_error);  // merged twice
  fs::remove(pa);
  fs::remove(pb);
}
