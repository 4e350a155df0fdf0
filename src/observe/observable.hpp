#pragma once
// An observable plugin: one self-contained type that samples a realization, is saved in its
// checkpoints, merges exactly across realizations, ranks and job-array parts, and writes its
// own HDF5 group (units on every dataset) and its own summary keys. Scenarios find observables
// by name in the registry (observe/registry.hpp) and run the ones the config lists.
//
// Rules (the engine's idiom, one level up):
//  - An observable only reads the simulation (the engine's SystemEvent / CollisionObserver
//    interfaces); it never changes the dynamics, so adding one leaves every other output
//    bit-identical.
//  - Its ensemble state merges by exact addition (integer counts, ExactSum), so the merged
//    result does not depend on the order, the thread count, the rank or the job-array split.
//  - It owns its name, its config keys (under "observe.<name>." in the schema), its HDF5
//    group "/<name>" and its summary keys (prefixed "<name>_").
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "io/archive.hpp"
#include "io/hdf5.hpp"

namespace hardshock {

/// What an observable is built from: the box and the measurement phase of one realization.
struct ObservableSetup {
  std::size_t n = 0;                          ///< disks
  double lx = 0, ly = 0;                      ///< box (lambda1)
  bool periodic_x = true, periodic_y = true;  ///< minimum image along each axis
  double diameter = 0;                        ///< d (lambda1)
  double number_density = 0;                  ///< n = N / (Lx Ly) (lambda1^-2)
  double packing_fraction = 0;                ///< eta
  double t_start = 0;                         ///< engine time the measurement starts (tau1)
  double duration = 0;                        ///< length of the measurement (tau1)
  double interval = 0;                        ///< sampling.interval (tau1)
  /// The realization this instance samples (its per-realization series are kept in this
  /// order when ensembles merge), or -1 for an ensemble that only receives merges.
  std::int64_t realization = -1;
};

/// Strips of width `width` tiling [0, lx) (lambda1; the last one may be partial), at least one:
/// max(1, ceil(lx / width - 1e-9)).
inline std::size_t strip_count(double lx, double width) {
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(lx / width - 1e-9)));
}

/// Per-realization scalars: the driver reports their ensemble mean and `_stderr`.
using ObservableScalars = std::map<std::string, double>;

class Observable {
 public:
  virtual ~Observable() = default;
  /// The registry name, also the HDF5 group and the summary-key prefix.
  virtual std::string name() const = 0;
  /// Sampling hooks over the measurement phase (nullptr: none).
  virtual SystemEvent* system_event() { return nullptr; }
  virtual CollisionObserver* collision_observer() { return nullptr; }
  /// At the end of the measurement phase, every disk synchronised to the end time.
  virtual void finish(const Simulation& /*sim*/) {}
  /// This realization's summary scalars (keys "<name>_...").
  virtual void scalars(ObservableScalars& /*out*/) const {}

  /// Checkpoints and transport (done_K.bin, MPI gather): the whole state, sampling progress
  /// and sums. load() is given an archive that save() of the same configuration wrote.
  virtual void save(io::OutArchive& ar) const = 0;
  virtual void load(io::InArchive& ar) = 0;
  /// Adds another observable's sums (the same name and configuration): another realization,
  /// or a part of the ensemble from another rank or job.
  virtual void merge(const Observable& other) = 0;
  /// Writes the ensemble into `group` (its own, "/<name>"), with `units` on every dataset, and
  /// the raw sums beside the derived fields, so that read() restores the state exactly.
  virtual void write(io::h5::Group& group) const = 0;
  /// Restores the ensemble sums from a group write() made (`hardshock merge` of job parts, the
  /// MPI ranks' partial files); merge() then adds further parts.
  virtual void read(const io::h5::Group& group) = 0;
  /// Ensemble summary keys ("<name>_..."), written beside the per-realization means.
  virtual void summarize(nlohmann::json& /*summary*/) const {}
};

/// What every observable type does alike, written once (CRTP): name() is `Derived::kName`,
/// save() and load() write and read the type's one checkpoint visitor `serialize(Ar&)`
/// (io/archive.hpp; after loading, `Derived::check_loaded()`, where the type has one, throws
/// io::ArchiveError for a state saved with another configuration), and merge() hands the other
/// observable, of the same type, to `Derived::merge_same`. `Base` is Observable or one of its
/// refinements (SampledObservable).
template <class Derived, class Base = Observable>
class ObservableOf : public Base {
 public:
  using Base::Base;
  std::string name() const final { return Derived::kName; }
  void save(io::OutArchive& ar) const final { ar(static_cast<const Derived&>(*this)); }
  void load(io::InArchive& ar) final {
    auto& self = static_cast<Derived&>(*this);
    ar(self);
    if constexpr (requires { self.check_loaded(); }) self.check_loaded();
  }
  void merge(const Observable& other) final {
    static_cast<Derived&>(*this).merge_same(dynamic_cast<const Derived&>(other));
  }
};

/// Checkpoint visitor for the observables of one realization (io/archive.hpp): each one's
/// name and save() bytes. Loading needs the same list already built from the same config.
inline void serialize_observables(io::OutArchive& ar,
                                  const std::vector<std::unique_ptr<Observable>>& list) {
  ar(static_cast<std::uint64_t>(list.size()));
  for (const auto& o : list) {
    io::OutArchive one;
    o->save(one);
    ar(o->name(), one.bytes());
  }
}
inline void serialize_observables(io::InArchive& ar,
                                  std::vector<std::unique_ptr<Observable>>& list) {
  std::uint64_t n = 0;
  ar(n);
  if (n != list.size())
    throw io::ArchiveError("checkpoint holds " + std::to_string(n) + " observables, the config " +
                           std::to_string(list.size()));
  for (auto& o : list) {
    std::string name, bytes;
    ar(name, bytes);
    if (name != o->name())
      throw io::ArchiveError("checkpoint holds observable \"" + name +
                             "\" where the config has \"" + o->name() + "\"");
    io::InArchive one(std::move(bytes), name);
    o->load(one);
    one.expect_end();
  }
}

}  // namespace hardshock
