#pragma once
// The collision models by name: the one place a rule of physics/collision_rules.hpp is given
// its config name, its parameters (key, default, range, unit, help: the config schema is built
// from them) and what the kinetic theory knows of it (the cooling reference of the cooling
// scenario and the continuum model of `hardshock hydro` read that, never the model's name).
//
// Adding a rule: its struct in collision_rules.hpp (and the CollisionRule variant), one entry
// in kCollisionModels (collision_models.cpp), its parameters in kCollisionParameters if new.
#include <functional>
#include <limits>
#include <span>
#include <string_view>

#include "physics/collision_rules.hpp"
#include "theory/cooling_reference.hpp"

namespace hardshock {

/// One parameter of the collision models (a config key "collision.<name>").
struct CollisionParameter {
  std::string_view key;            ///< full config key, e.g. "collision.restitution"
  std::string_view default_value;  ///< TOML literal
  double min, max;
  bool min_open, max_open;  ///< exclusive bounds
  std::string_view unit, help;
};

/// The homogeneous cooling law a model follows (theory/cooling_reference.hpp).
using theory::CoolingTheory;

/// Reads a parameter's value by key (the config, in practice).
using ParameterReader = std::function<double(std::string_view key)>;

struct CollisionModel {
  std::string_view name;  ///< value of collision.model
  std::string_view help;  ///< one clause for the schema's help text
  CollisionRule (*make)(const ParameterReader& p);
  CoolingTheory theory;
  /// The restitution depends on the impact alone (false: on the disks' history, as TC's), so a
  /// continuum model can use it locally.
  bool local;
  /// The restitution the theory uses (1 for elastic).
  double (*restitution)(const ParameterReader& p);
  /// The activation threshold u* the theory uses (u_rms1; 0 for models without one).
  double (*threshold)(const ParameterReader& p);
};

/// The parameters, in schema order.
std::span<const CollisionParameter> collision_parameters();
/// The models, in the order the schema lists them.
std::span<const CollisionModel> collision_models();
/// The model named `name`; nullptr for none.
const CollisionModel* find_collision_model(std::string_view name);

}  // namespace hardshock
