// The driver side of the observables (observe/observable_set, observe/registry): which ones a
// scenario runs, and that a realization's saved states, their merge in any order and the HDF5
// file written and read back are exact (what checkpoints, MPI ranks and job-array merges need).
#include "observe/observable_set.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/rng.hpp"
#include "synthetic_gas.hpp"

namespace fs = std::filesystem;
using namespace hardshock;

namespace {

ObservableSetup setup(std::size_t n, double l) {
  return ObservableSetup{.n = n,
                         .lx = l,
                         .ly = l,
                         .periodic_x = true,
                         .periodic_y = true,
                         .diameter = 1.0,
                         .number_density = static_cast<double>(n) / (l * l),
                         .packing_fraction = 0.0,
                         .t_start = 0.0,
                         .duration = 10.0,
                         .interval = 1.0};
}

std::vector<std::string> names(const ObservableSet& s) {
  std::vector<std::string> out;
  for (const auto& o : s.observables()) out.push_back(o->name());
  return out;
}

// One realization's saved states: three samples of random positions (tiny engine disks, the
// observables' own diameter 1) and Maxwellian velocities, driven through the Observable hooks.
std::vector<std::string> realization(const Config& cfg, std::size_t n, double l,
                                     synthetic::Normal& normal) {
  ObservableSet set(cfg, "equilibrium", setup(n, l));
  std::vector<SystemEvent*> events;
  std::vector<CollisionObserver*> observers;
  set.add_hooks(events, observers);
  EXPECT_EQ(events.size(), set.observables().size());
  std::unique_ptr<Simulation> last;
  for (int s = 0; s < 3; ++s) {
    std::vector<Disk> d;
    for (std::size_t i = 0; i < n; ++i) {
      const auto [vx, vy] = synthetic::maxwellian(normal, 0.5);
      d.push_back(synthetic::disk(l * normal.rng().uniform(), l * normal.rng().uniform(), vx, vy));
    }
    auto box = synthetic::box(l, l, true);
    box.periodic_x = true;
    last = std::make_unique<Simulation>(std::move(d), synthetic::kTinyDiameter, box, ElasticRule{});
    for (SystemEvent* e : events) e->execute(*last);
  }
  set.finish(*last);
  ObservableScalars sc;
  set.scalars(sc);
  EXPECT_TRUE(sc.count("pair_correlation_contact"));
  EXPECT_TRUE(sc.count("velocity_distribution_a2"));
  return set.save();
}

}  // namespace

TEST(ObservableSet, ScenariosRunTheirDefaultsOrTheListedOnes) {
  Config cfg;
  const auto s = setup(100, 20.0);
  // g(r) costs 20-40% of an equilibrium run: there it runs only when asked for.
  EXPECT_EQ(names(ObservableSet(cfg, "equilibrium", s)),
            (std::vector<std::string>{"velocity_distribution"}));
  EXPECT_EQ(names(ObservableSet(cfg, "cooling", s)),
            (std::vector<std::string>{"pair_correlation", "velocity_distribution"}));
  const auto shock = names(ObservableSet(cfg, "shock", s));  // the shock's own, if any
  EXPECT_EQ(std::count(shock.begin(), shock.end(), "pair_correlation"), 0);
  cfg.set("observe.list=velocity_distribution");
  EXPECT_EQ(names(ObservableSet(cfg, "cooling", s)),
            (std::vector<std::string>{"velocity_distribution"}));
  cfg.set("observe.list=none");
  EXPECT_TRUE(ObservableSet(cfg, "equilibrium", s).empty());
  cfg.set("observe.list=pair_correlation");
  EXPECT_THROW(ObservableSet(cfg, "shock", s), ConfigError);  // not a shock observable
}

TEST(ObservableSet, SavedStatesMergeInAnyOrderAndTheFileReadsBackExactly) {
  Config cfg;
  cfg.set("observe.list=pair_correlation, velocity_distribution");
  const std::size_t n = 400;
  const double l = 25.0;
  synthetic::Normal normal(9);
  std::vector<std::vector<std::string>> parts;
  for (int k = 0; k < 4; ++k) parts.push_back(realization(cfg, n, l, normal));
  ObservableSet forward(cfg, "equilibrium", setup(n, l)), backward(cfg, "equilibrium", setup(n, l));
  for (const auto& p : parts) forward.merge_saved(p);
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) backward.merge_saved(*it);
  EXPECT_EQ(forward.save(), backward.save());
  // Two job-array parts (realizations 0-1 and 2-3) written and merged from their files equal
  // the whole ensemble, bit for bit.
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("hardshock_observable_set_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (int part = 0; part < 2; ++part) {
    ObservableSet s(cfg, "equilibrium", setup(n, l));
    s.merge_saved(parts[2 * part]);
    s.merge_saved(parts[2 * part + 1]);
    s.write_file(dir / ("part" + std::to_string(part) + ".h5"));
  }
  ObservableSet merged(cfg, "equilibrium", setup(n, l));
  merged.merge_file(dir / "part0.h5");
  merged.merge_file(dir / "part1.h5");
  EXPECT_EQ(merged.save(), forward.save());
  nlohmann::json a, b;
  merged.summarize(a);
  forward.summarize(b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.at("pair_correlation_samples").get<int>(), 12);
  fs::remove_all(dir);
}
