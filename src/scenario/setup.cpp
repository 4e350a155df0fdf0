#include "scenario/setup.hpp"

#include "engine/lattice_start.hpp"

namespace hardshock {

SystemGeometry geometry_from(const Config& cfg) {
  return make_geometry(static_cast<std::size_t>(cfg.integer("system.n")),
                       cfg.real("system.packing_fraction"), cfg.real("system.aspect_ratio"));
}

CollisionRule rule_from(const Config& cfg) {
  return collision_model_of(cfg).make(parameters_of(cfg));
}

const CollisionModel& collision_model_of(const Config& cfg) {
  const CollisionModel* m = find_collision_model(cfg.string("collision.model"));
  if (!m)  // the schema's choices are the models: only a stale schema gets here
    throw ConfigError("config key 'collision.model' = \"" + cfg.string("collision.model") +
                      "\" names no collision model");
  return *m;
}

ParameterReader parameters_of(const Config& cfg) {
  return [&cfg](std::string_view key) { return cfg.real(std::string(key)); };
}

CoolingTheoryInputs cooling_theory_of(const Config& cfg) {
  const CollisionModel& model = collision_model_of(cfg);
  const ParameterReader p = parameters_of(cfg);
  return {
      .theory = model.theory, .restitution = model.restitution(p), .threshold = model.threshold(p)};
}

Boundaries boundaries_from(const Config& cfg, const SystemGeometry& g) {
  Boundaries b;
  b.lx = g.lx;
  b.ly = g.ly;
  b.periodic_x = cfg.string("boundary.x") == "periodic";
  b.periodic_y = cfg.string("boundary.y") == "periodic";
  return b;
}

std::unique_ptr<Simulation> make_simulation(const Config& cfg, std::uint64_t seed) {
  const SystemGeometry g = geometry_from(cfg);
  Rng rng(seed);
  return std::make_unique<Simulation>(lattice_start(g, rng), g.diameter, boundaries_from(cfg, g),
                                      rule_from(cfg), cfg.real("neighbour.cell_occupancy"));
}

ObservableSetup observable_setup(const Config& cfg, const SystemGeometry& g, double t_start,
                                 double duration) {
  const Boundaries b = boundaries_from(cfg, g);
  return ObservableSetup{.n = g.n,
                         .lx = g.lx,
                         .ly = g.ly,
                         .periodic_x = b.periodic_x,
                         .periodic_y = b.periodic_y,
                         .diameter = g.diameter,
                         .number_density = g.number_density,
                         .packing_fraction = g.packing_fraction,
                         .t_start = t_start,
                         .duration = duration,
                         .interval = cfg.real("sampling.interval")};
}

CollapseGuard make_collapse_guard(const Config& cfg, std::size_t n, double time_origin,
                                  std::string label, CollapseGuard::Window window) {
  CollapseGuard guard(n, static_cast<std::uint32_t>(cfg.integer("collapse.collisions")),
                      cfg.real("collapse.window"), time_origin, window);
  guard.set_label(std::move(label));
  return guard;
}

}  // namespace hardshock
