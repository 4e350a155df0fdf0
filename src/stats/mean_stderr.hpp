#pragma once
// The one home of the ensemble mean and the standard error of the mean: below every other
// folder (it includes nothing of the project), so observe/, scenario/, analysis/ and hydro/ all
// use it without an include pointing upward. Two forms, each written once:
//  - from the values (two passes: the mean, then the squared deviations from it), for
//    per-realization scalars and series;
//  - from running sums (n, sum f, sum f^2), for accumulators that merge by addition (exact
//    fixed-point sums, strip fields).
// Both give the unbiased sample variance s^2 = sum (f - mean)^2 / (n - 1) and SE = s / sqrt(n).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>

namespace hardshock::stats {

/// What a non-finite value (NaN, inf) does to a mean: propagate (the mean is not finite), or
/// skip (the mean of the finite values; n counts them).
enum class NonFinite { kPropagate, kSkip };

struct MeanStderr {
  double mean;    ///< NaN without values
  double se;      ///< standard error of the mean; NaN below two values
  std::size_t n;  ///< values used
};

/// Mean and standard error of the values, in two passes over them in order.
inline MeanStderr mean_stderr(std::span<const double> v,
                              NonFinite non_finite = NonFinite::kPropagate) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const bool skip = non_finite == NonFinite::kSkip;
  double sum = 0, n = 0;
  for (double x : v)
    if (!skip || std::isfinite(x)) {
      sum += x;
      n += 1;
    }
  MeanStderr out{.mean = n > 0 ? sum / n : kNaN, .se = kNaN, .n = static_cast<std::size_t>(n)};
  if (n < 2) return out;
  double ss = 0;
  for (double x : v)
    if (!skip || std::isfinite(x)) ss += (x - out.mean) * (x - out.mean);
  out.se = std::sqrt(ss / (n - 1) / n);
  return out;
}

/// The unbiased sample variance from running sums: max(0, (sum2 - n m^2) / (n - 1)), m = sum / n
/// (clamped: round-off can make it slightly negative). NaN below two values.
inline double variance_from_sums(double n, double sum, double sum2) {
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  const double m = sum / n;
  return std::max(0.0, (sum2 - n * m * m) / (n - 1));
}

/// The standard error of the mean from running sums, sqrt(variance_from_sums / n).
inline double stderr_from_sums(double n, double sum, double sum2) {
  return std::sqrt(variance_from_sums(n, sum, sum2) / n);
}

}  // namespace hardshock::stats
