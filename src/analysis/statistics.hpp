#pragma once
// Means and standard errors the analysis and the report share. NaN entries are skipped
// everywhere. Samples of one realization in time are serially correlated, so their plain
// sd/sqrt(n) understates the error; batch_means_stderr is the estimate for them, the spread
// over independent realizations (stderr_of the per-realization values) the one for ensembles.
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "stats/mean_stderr.hpp"

namespace hardshock::analysis {

/// Mean of the finite values; NaN if there is none (stats/mean_stderr.hpp).
inline double mean_of(std::span<const double> v) {
  return stats::mean_stderr(v, stats::NonFinite::kSkip).mean;
}

/// sd / sqrt(n) of the finite values (independent samples); NaN if fewer than 2.
inline double stderr_of(std::span<const double> v) {
  return stats::mean_stderr(v, stats::NonFinite::kSkip).se;
}

/// Below this many realizations the error of a time average is the batch-means estimate over
/// its (ensemble-mean) samples, not the spread of a handful of per-realization values.
inline constexpr std::size_t kMinRealizationsForSpread = 5;

/// Blocks the batch-means estimate uses: few enough that a block spans several correlation
/// times of the late-window series, enough for a spread.
inline constexpr std::size_t kBatches = 5;

/// Batch-means standard error of the mean of a serially correlated series: the finite values in
/// order are cut into `batches` contiguous blocks of equal size (the first n mod batches values
/// dropped), SE = sd of the block means / sqrt(batches). NaN if a block would hold fewer than 2
/// values or batches < 2.
inline double batch_means_stderr(std::span<const double> v, std::size_t batches = kBatches) {
  std::vector<double> x;
  for (double a : v)
    if (std::isfinite(a)) x.push_back(a);
  if (batches < 2 || x.size() < 2 * batches) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t size = x.size() / batches, skip = x.size() - size * batches;
  std::vector<double> means(batches, 0.0);
  for (std::size_t b = 0; b < batches; ++b) {
    for (std::size_t i = 0; i < size; ++i) means[b] += x[skip + b * size + i];
    means[b] /= static_cast<double>(size);
  }
  return stderr_of(means);
}

/// z with P(Z > z) = p for a standard normal Z (0 < p < 1), by bisection on erfc to 1e-12.
inline double normal_upper_quantile(double p) {
  double lo = -40, hi = 40;
  for (int i = 0; i < 200 && hi - lo > 1e-12; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Look-elsewhere: the one-sided threshold q (in standard errors) that the minimum of m
/// independent, unbiased normal estimates falls below by chance with probability alpha (the
/// same as one estimate falling below 2 SE when alpha = P(Z > 2)): each of the m has to stay
/// above with probability (1 - alpha)^(1/m). q(1) = 2 for that alpha; q grows like sqrt(2 ln m).
inline double minimum_threshold(std::size_t m, double alpha = 0.5 * std::erfc(std::sqrt(2.0))) {
  if (m == 0) return std::numeric_limits<double>::quiet_NaN();
  return normal_upper_quantile(1.0 - std::pow(1.0 - alpha, 1.0 / static_cast<double>(m)));
}

}  // namespace hardshock::analysis
