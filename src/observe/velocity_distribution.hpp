#pragma once
// Observable "velocity_distribution": histograms of one Cartesian component c_x = u_x / v_T and
// of the speed c = |u| / v_T of the peculiar velocity u = v - <v> (box mean subtracted), scaled
// by the instantaneous thermal speed v_T = sqrt(2 T), T = <|u|^2>/2 of the same sample (so the
// homogeneous cooling state of any temperature collapses onto one curve), sampled every
// observe.velocity_distribution.interval (0: sampling.interval), with the Maxwell-Boltzmann
// references exp(-c_x^2)/sqrt(pi) and 2 c exp(-c^2) (theory/maxwell.hpp) beside them.
//
// Summary: velocity_distribution_a2 = <c^4>/<c^4>_MB - 1 (2D: <c^4>_MB = 2), the Sonine
// coefficient, per realization (ensemble mean and _stderr). It is 0 for a Maxwellian (-1/N for
// N disks at fixed energy and zero momentum) and theory::haff_a2(eps) in the homogeneous cooling
// state. Since <c^2> = 1 in every sample, a2 = K/2 - 1 with the sample kurtosis K.
//
// State: integer counts per bin (beyond c_max: overflow counts), the velocity and sample
// counts, the exact sum of c^4, and per closed realization exact sums of its densities and
// their squares per bin (the ensemble standard error).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "io/config.hpp"
#include "observe/exact_sum.hpp"
#include "observe/sampled_observable.hpp"

namespace hardshock {

struct VelocityDistributionParams {
  std::size_t n = 0;     ///< disks per sample
  double c_max = 0;      ///< histograms over c_x in [-c_max, c_max), c in [0, c_max) (v_T)
  double bin_width = 0;  ///< v_T
  double t_first = 0;    ///< first sample (tau1, engine time)
  double interval = 0;   ///< between samples (tau1)
};

class VelocityDistribution final : public ObservableOf<VelocityDistribution, SampledObservable> {
 public:
  static constexpr const char* kName = "velocity_distribution";
  explicit VelocityDistribution(const VelocityDistributionParams& p);
  static std::unique_ptr<Observable> make(const Config& cfg, const ObservableSetup& setup);

  // ---- Observable
  void scalars(ObservableScalars& out) const override;
  void merge_same(const VelocityDistribution& o);
  void write(io::h5::Group& group) const override;
  void read(const io::h5::Group& group) override;
  void summarize(nlohmann::json& summary) const override;

  /// Bins the velocities of one configuration (p.n disks, at least 2 with T > 0).
  void sample(const std::vector<Disk>& disks) override;
  /// Closes a realization: its densities enter the sums behind the _stderr.
  void end_realization() override;

  const VelocityDistributionParams& params() const { return p_; }
  std::size_t component_bins() const { return counts_x_.size(); }
  std::size_t speed_bins() const { return counts_c_.size(); }
  std::vector<double> component_centres() const;         ///< c_x (v_T)
  std::vector<double> speed_centres() const;             ///< c (v_T)
  std::vector<double> component_density() const;         ///< f(c_x), normalised over all c_x
  std::vector<double> speed_density() const;             ///< f(c), normalised over all c
  std::vector<double> component_density_stderr() const;  ///< realizations' spread (NaN for < 2)
  std::vector<double> speed_density_stderr() const;
  /// <c^4> over every velocity sampled, and the Sonine coefficient from it.
  double c4_mean() const;
  double a2() const;
  std::int64_t samples() const { return samples_; }
  std::int64_t velocities() const { return velocities_; }
  std::int64_t realizations() const { return realizations_; }

  template <class Ar>
  void serialize(Ar& ar) {  // the whole state (io/archive.hpp)
    ar(schedule_, counts_x_, counts_c_, over_x_, over_c_, velocities_, samples_, sum_c4_,
       realizations_, sum_fx_, sum_fx2_, sum_fc_, sum_fc2_);
  }
  void check_loaded() const;  ///< the bins of the configuration

 private:
  std::vector<double> density(const std::vector<std::int64_t>& counts) const;
  void check_same(const VelocityDistribution& o) const;
  VelocityDistributionParams p_;
  std::vector<std::int64_t> counts_x_, counts_c_;  ///< per bin, over all samples
  std::int64_t over_x_ = 0, over_c_ = 0;           ///< |c_x| >= c_max, c >= c_max
  std::int64_t velocities_ = 0, samples_ = 0;
  ExactSum sum_c4_;                ///< sum of c^4 over every velocity
  std::int64_t realizations_ = 0;  ///< closed realizations in the sums below
  std::vector<ExactSum> sum_fx_, sum_fx2_, sum_fc_, sum_fc2_;
};

}  // namespace hardshock
