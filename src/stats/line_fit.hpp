#pragma once
// The one home of the least-squares straight line y = a + b t through samples (the shock speed
// of a front trajectory in every scenario and in `hardshock hydro`, the stall and speed windows
// of the analysis): below every other folder, like mean_stderr.hpp.
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>

namespace hardshock::stats {

struct LineFit {
  double slope;     ///< b (NaN below three points)
  double slope_se;  ///< standard error of b from the residuals (NaN below three points)
  std::size_t n;    ///< points used
};

/// Least-squares line through the points k in [first, end) with finite y[k] (t and y hold at
/// least `end` values): the slope b = (n sum ty - sum t sum y) / (n sum t^2 - (sum t)^2) and its
/// standard error sqrt(RSS / (n - 2) n / (n sum t^2 - (sum t)^2)).
inline LineFit fit_line(std::span<const double> t, std::span<const double> y, std::size_t first,
                        std::size_t end) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t k = first; k < end; ++k) {
    if (!std::isfinite(y[k])) continue;
    n += 1;
    st += t[k];
    sy += y[k];
    stt += t[k] * t[k];
    sty += t[k] * y[k];
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  LineFit fit{.slope = kNaN, .slope_se = kNaN, .n = static_cast<std::size_t>(n)};
  if (n < 3) return fit;
  const double den = n * stt - st * st;
  fit.slope = (n * sty - st * sy) / den;
  const double icpt = (sy - fit.slope * st) / n;
  double rss = 0;
  for (std::size_t k = first; k < end; ++k)
    if (std::isfinite(y[k])) rss += std::pow(y[k] - icpt - fit.slope * t[k], 2);
  fit.slope_se = std::sqrt(rss / (n - 2) * n / den);
  return fit;
}

}  // namespace hardshock::stats
