#pragma once
// Coarse-graining into strips parallel to the piston. At every sample time the disks are binned
// by x into strips of width w, in the piston frame (x' = x - x_piston, from the piston face)
// and in the lab frame; activated collisions and dissipated energy are tallied per strip over
// each sampling interval (a CollisionObserver).
//
// Raw per-strip sums are kept per realization (StripRecord); `StripFields` turns them into the
// physical fields (scaled by the initial state) and accumulates ensemble sums that merge by
// addition, in realization order, so the ensemble is bit-identical whatever the thread count.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/simulation.hpp"
#include "io/hdf5.hpp"
#include "observe/exact_moments.hpp"
#include "observe/exact_sum.hpp"

namespace hardshock {

/// The initial state the fields are scaled by.
struct ReferenceState {
  double number_density;    ///< n1 (lambda1^-2)
  double packing_fraction;  ///< eta1
  double temperature;       ///< T1 = 1/2 (u_rms1^2)
  double ly;                ///< box height (lambda1)
};

/// Raw sums of one realization: [sample][strip].
struct StripRecord {
  std::size_t samples = 0, strips = 0;
  std::size_t taken = 0;                ///< samples actually taken (a halted run stops early)
  std::vector<double> time;             ///< sample times since the piston started (tau1)
  std::vector<double> piston_position;  ///< (lambda1)
  std::vector<double> count, sum_vx, sum_vy, sum_v2;                  // piston frame
  std::vector<double> lab_count, lab_sum_vx, lab_sum_vy, lab_sum_v2;  // lab frame
  std::vector<double> activated, dissipated;  ///< per interval ending at the sample, piston frame
  /// The ten per-strip sum arrays ([sample][strip] each), for code that treats them alike.
  std::array<std::vector<double>*, 10> per_strip_sums() {
    return {&count,      &sum_vx,     &sum_vy,     &sum_v2,    &lab_count,
            &lab_sum_vx, &lab_sum_vy, &lab_sum_v2, &activated, &dissipated};
  }
  /// Keeps the per-strip sums of the first `n` samples only (a halted run's untaken samples
  /// are never read: every reader stops at `taken`), and frees the rest.
  void truncate(std::size_t n);
  template <class Ar>
  void serialize(Ar& ar) {  // checkpoints (io/archive.hpp)
    ar(samples, strips, taken, time, piston_position, count, sum_vx, sum_vy, sum_v2);
    ar(lab_count, lab_sum_vx, lab_sum_vy, lab_sum_v2, activated, dissipated);
  }
};

class StripSampler : public SystemEvent, public CollisionObserver {
 public:
  /// Samples at t0 + k dt (absolute engine times), k = 0..samples-1; strip width w (lambda1);
  /// the lab frame covers [0, lx], the piston frame [0, lx] from the piston face.
  StripSampler(double t0, double dt, std::size_t samples, double width, double lx);
  double next_time() const override;
  void execute(Simulation& sim) override;
  void on_pair(const PairImpact& impact) override;
  const StripRecord& record() const { return rec_; }
  StripRecord take() { return std::move(rec_); }
  /// Checkpoints: the progress and sums (the geometry comes from the constructor).
  template <class Ar>
  void serialize(Ar& ar) {
    ar(next_, piston_x_, piston_u_, piston_t_, rec_);
  }

 private:
  double t0_, dt_, width_, lx_;
  std::size_t next_ = 0;
  double piston_x_ = 0, piston_u_ = 0, piston_t_ = 0;  // for binning collisions between samples
  StripRecord rec_;
};

/// The physical fields of the paper, per [sample][strip], for one realization or an ensemble.
/// Names as written to fields.h5.
extern const std::vector<std::string> kStripFieldNames;
/// The `units` attribute of each strip field in fields.h5, in kStripFieldNames order.
extern const std::vector<std::string> kStripFieldUnits;

/// The two dimension scales of a strip-field group of fields.h5 (the MD's and `hardshock
/// hydro`'s): GROUP/time (the sample times `time`, tau1) and GROUP/x (the strip centres
/// (q + 1/2) width, q < strips, lambda1, with `x_description`); the [time][x] fields attach to
/// them.
struct StripAxes {
  io::h5::Dataset time, x;
};
StripAxes write_strip_axes(io::h5::Group& file, const std::string& group,
                           const std::vector<double>& time, double width, std::size_t strips,
                           const char* x_description);

/// Ensemble accumulator of fields: sums of f and f^2 and the number of realizations in which
/// f was defined (T needs at least two disks in a strip), per field, sample and strip.
/// Storage grows with the samples the realizations took, not the samples planned (a weak shock
/// halted by run.stop_front_fraction takes about half); rows never reached read as empty.
class StripFields {
 public:
  StripFields() = default;
  StripFields(std::size_t samples, std::size_t strips);
  /// Adds one realization (frame: true = piston frame, false = lab frame).
  void add(const StripRecord& r, const ReferenceState& ref, double strip_width, bool piston_frame);
  /// Merges another accumulator (same shape): the ensembles of independent jobs.
  void merge(const StripFields& other);
  std::size_t samples() const { return samples_; }
  std::size_t strips() const { return strips_; }
  std::size_t realizations() const { return realizations_; }
  /// Ensemble mean and standard error of the mean (NaN where undefined).
  std::vector<double> mean(std::size_t field) const;
  std::vector<double> stderr_of(std::size_t field) const;

  /// Raw accumulators, for saving a partial ensemble and merging it later: per field, the
  /// exact sums of f and f^2 as (high, low) words, and the counts.
  using Raw = ExactMoments::Raw;  // one layout of raw sums (observe/exact_moments.hpp)
  Raw raw(std::size_t field) const;
  void set_raw(std::size_t field, const Raw& r);
  void set_realizations(std::size_t r) { realizations_ = r; }

 private:
  void grow(std::size_t rows);  // allocate rows [rows_, rows) (at most samples_)
  std::size_t samples_ = 0, strips_ = 0, realizations_ = 0;
  std::size_t rows_ = 0;  // samples with storage; rows_ * strips_ entries per field
  std::vector<std::vector<ExactSum>> sum_, sum2_;
  std::vector<std::vector<std::int64_t>> n_;
};

/// Peculiar temperature of n >= 2 disks (u_rms1^2, unit mass) from their velocity sums:
/// T = sum |v - u|^2 / (2 (n - 1)), the unbiased estimator (one of the n velocities' degrees
/// of freedom per component goes into the mean u).
double peculiar_temperature(double n, double sum_vx, double sum_vy, double sum_v2);

/// Per-realization values of the fields at one sample (for shock tracking): same order as
/// kStripFieldNames; NaN where undefined.
void strip_values(const StripRecord& r, std::size_t sample, const ReferenceState& ref, double w,
                  bool piston_frame, std::size_t field, std::vector<double>& out);

}  // namespace hardshock
