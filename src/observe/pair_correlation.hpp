#pragma once
// Observable "pair_correlation": the radial distribution function g(r) of a homogeneous gas,
// from contact r = d to observe.pair_correlation.r_max (in diameters), sampled every
// observe.pair_correlation.interval (0: sampling.interval) over the measurement phase.
//
// Per sample, the unordered pairs at min-image distance r in each bin [r1, r2) are counted with
// cell lists of side >= r_max (O(N)); g = counts / (samples N (N - 1)/2 pi (r2^2 - r1^2) / A):
// the count over that of N - 1 ideal-gas partners per disk at density (N - 1)/A in the exact ring
// area, so an ideal gas gives g = 1 in every bin and the mean number of neighbours in a ring is
// (N - 1)/A g pi (r2^2 - r1^2). Minimum image along periodic axes; along a wall axis the ideal
// count ignores the wall, so g is low there by the fraction of rings cut by the wall (only the
// periodic boxes of equilibrium and cooling are exact).
//
// The contact value g(d+) (summary key pair_correlation_contact, per realization, with its
// ensemble mean and _stderr) is the least-squares quadratic through the first kContactBins bin
// centres, evaluated at r = d. In an elastic equilibrium gas it equals the collision frequency
// over Boltzmann's (summary key collision_frequency_ratio): an exact identity.
//
// State: integer pair counts per bin and the sample count (exact addition), plus, per closed
// realization, exact sums of its g and g^2 per bin (the ensemble standard error).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "io/config.hpp"
#include "observe/exact_sum.hpp"
#include "observe/sampled_observable.hpp"

namespace hardshock {

struct PairCorrelationParams {
  std::size_t n = 0;                          ///< disks per sample
  double lx = 0, ly = 0;                      ///< box (lambda1)
  bool periodic_x = true, periodic_y = true;  ///< minimum image along each axis
  double sigma = 0;                           ///< contact distance = diameter d (lambda1)
  double bin_width = 0;                       ///< lambda1
  std::size_t bins = 0;                       ///< r from sigma to sigma + bins * bin_width
  double t_first = 0;                         ///< first sample (tau1, engine time)
  double interval = 0;                        ///< between samples (tau1)
};

/// g(sigma+): the least-squares quadratic in r through the first `bins` points (r_b, g_b),
/// evaluated at r = sigma (bins >= 3).
double contact_extrapolation(const std::vector<double>& r, const std::vector<double>& g,
                             double sigma, std::size_t bins);

class PairCorrelation final : public ObservableOf<PairCorrelation, SampledObservable> {
 public:
  static constexpr const char* kName = "pair_correlation";
  static constexpr std::size_t kContactBins = 5;  ///< bins of the contact-value fit

  explicit PairCorrelation(const PairCorrelationParams& p);
  /// From observe.pair_correlation.*; a ConfigError for r_max beyond half a periodic side or
  /// fewer than kContactBins bins.
  static std::unique_ptr<Observable> make(const Config& cfg, const ObservableSetup& setup);

  // ---- Observable
  void scalars(ObservableScalars& out) const override;
  void merge_same(const PairCorrelation& o);
  void write(io::h5::Group& group) const override;
  void read(const io::h5::Group& group) override;
  void summarize(nlohmann::json& summary) const override;

  /// Counts the pairs of one configuration (every disk at the same time; p.n disks).
  void sample(const std::vector<Disk>& disks) override;
  /// Closes a realization: its g enters the sums behind g_stderr.
  void end_realization() override;

  const PairCorrelationParams& params() const { return p_; }
  std::vector<double> r() const;  ///< bin centres (lambda1)
  /// Ideal-gas pairs per sample in bin b: N (N - 1)/2 pi (r2^2 - r1^2) / A.
  double ideal_pairs(std::size_t b) const;
  std::vector<double> g() const;         ///< pooled over every sample (NaN before the first)
  std::vector<double> g_stderr() const;  ///< spread of the realizations' g (NaN for < 2)
  double contact() const;                ///< g(sigma+) of the pooled g
  const std::vector<std::int64_t>& counts() const { return counts_; }
  std::int64_t samples() const { return samples_; }
  std::int64_t realizations() const { return realizations_; }

  template <class Ar>
  void serialize(Ar& ar) {  // the whole state (io/archive.hpp)
    ar(schedule_, counts_, samples_, realizations_, sum_g_, sum_g2_);
  }
  void check_loaded() const;  ///< the bins of the configuration

 private:
  void check_same(const PairCorrelation& o) const;
  PairCorrelationParams p_;
  // Cell lists (scratch, rebuilt every sample): mx_ x my_ cells of side >= r_max / k along an
  // axis searched k cells either way (k = 2, or 1, or 0 for a periodic side too short for
  // 2 k + 1 distinct cells), disks sorted by cell.
  struct Axis {
    std::size_t cells = 1;
    int reach = 0;    ///< k
    double side = 0;  ///< cell side (lambda1)
    double length = 0;
    bool periodic = false;
  };
  Axis ax_, ay_;
  std::vector<std::pair<int, int>> shell_;  ///< half-shell offsets, each cell pair once
  std::vector<std::size_t> start_;          ///< disks of cell c: [start_[c], start_[c + 1])
  std::vector<double> xs_, ys_;             ///< positions in cell order
  std::vector<double> bx_, by_, r2_;        ///< one cell and its half shell
  std::vector<std::int64_t> tally_;         ///< this sample's counts, and a spare bin for misses
  struct BinLookup {                        ///< branch-free bin from r^2 (see the constructor)
    double r2_first = 0, inv_step = 0;
    std::vector<std::uint32_t> first_bin;
    std::vector<double> next_edge;
  } lookup_;
  // State.
  std::vector<std::int64_t> counts_;  ///< unordered pairs per bin, over all samples
  std::int64_t samples_ = 0;
  std::int64_t realizations_ = 0;         ///< closed realizations in sum_g_, sum_g2_
  std::vector<ExactSum> sum_g_, sum_g2_;  ///< per bin, over closed realizations
};

}  // namespace hardshock
