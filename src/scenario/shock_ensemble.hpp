#pragma once
// The ensemble of a shock experiment: what every realization contributes (strip fields, shock
// front, transverse measure, scalars, and for the first realizations particle snapshots and 2D
// grids), how realizations and partial ensembles combine, and the files written from it.
//
// Combining is exact and order-independent for the fields (ExactSum) and concatenates the
// per-realization series in realization order, so one run, a threaded run, a job-array merge and
// an MPI run of the same config and seed write identical fields.h5 and snapshots.h5.
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "observe/observable.hpp"
#include "observe/strip_sampler.hpp"
#include "observe/transverse_sampler.hpp"

namespace hardshock {

struct ShockFrame {
  double time;    ///< tau1 since the piston started
  double piston;  ///< piston position (lambda1)
  std::vector<double> x, y, vx, vy;
  template <class Ar>
  void serialize(Ar& ar) {  // checkpoints (io/archive.hpp)
    ar(time, piston, x, y, vx, vy);
  }
};

struct ShockGrid {
  double time;
  std::size_t nx, ny;
  std::vector<double> density, ux, uy;  ///< rho/rho1 and mean velocity (u_rms1) per cell, lab frame
  template <class Ar>
  void serialize(Ar& ar) {
    ar(time, nx, ny, density, ux, uy);
  }
};

struct ShockRealization {
  std::int64_t index = 0;
  StripRecord strips;
  TransverseRecord transverse;
  std::vector<double> front, peak_t, piston_t;  ///< per sample
  std::vector<ShockFrame> frames;
  std::vector<ShockGrid> grids;
  std::map<std::string, double> scalars;
  /// The observables of observe.list (built from the config before a checkpoint loads).
  std::vector<std::unique_ptr<Observable>> observables;
  template <class Ar>
  void serialize(Ar& ar) {
    ar(index, strips, transverse, front, peak_t, piston_t, frames, grids, scalars);
    serialize_observables(ar, observables);
  }
};

/// Fixed facts of a shock run that follow from its config.
struct ShockSetup {
  double up, duration, dt, strip_width, grid_cell, ustar;
  std::size_t samples;
  ReferenceState ref;
  double lx, ly, diameter;
  std::size_t n;
  double t_thermalize;  ///< engine time the piston starts (tau1)
  bool periodic_x, periodic_y;
  static ShockSetup from(const Config& cfg);
  /// What the observables of the driven phase are built from (realization -1: an ensemble).
  ObservableSetup observable_setup(std::int64_t realization) const;
};

/// The observables observe.list asks for in the shock scenario, for realization k (-1: an
/// ensemble that only receives merges).
std::vector<std::unique_ptr<Observable>> make_shock_observables(const Config& cfg,
                                                                const ShockSetup& s,
                                                                std::int64_t realization);

/// The samples a shock speed is fitted over (by stats::fit_line, stats/line_fit.hpp): the last
/// third of those before the front comes within 2 lambda1 of the far wall (lab-frame positions in
/// `lab`, later ones set to NaN).
std::size_t fit_window(std::vector<double>& lab, double lx, bool& reached);

class ShockEnsemble {
 public:
  /// Adds one realization (realizations must arrive in increasing index).
  void fold(ShockRealization&& r);
  /// Adds a partial ensemble of other realizations (disjoint indices).
  void merge(ShockEnsemble&& other);
  std::size_t realizations() const { return index.size(); }

  ShockSetup setup{};  ///< of the config (ShockSetup::from), what fold reduces with
  StripFields piston, lab;
  std::vector<double> times;
  std::vector<std::int64_t> index;
  std::vector<std::vector<double>> fronts, peaks, pistons, tvar, twave, tzone, spectra;
  std::size_t modes = 0;
  std::vector<std::map<std::string, double>> scalars;
  std::vector<ShockRealization> kept;  ///< frames and grids of the first realizations only
  /// The observables' ensembles (observe.list), in registry order; each writes its own group.
  std::vector<std::unique_ptr<Observable>> observables;
};

/// Writes DIR/fields.h5 (with the mergeable "ensemble_state" group) and DIR/snapshots.h5, and
/// returns the summary.
nlohmann::json write_shock_outputs(const Config& cfg, const ShockEnsemble& e, io::OutputDir& dir);

/// Reads the partial ensemble of a finished run directory (fields.h5 ensemble_state, the grids
/// and snapshots of its kept realizations, the groups of the observables `cfg` lists). Throws
/// std::runtime_error with the path on failure.
ShockEnsemble load_shock_ensemble(const std::string& run_dir, const Config& cfg);

}  // namespace hardshock
