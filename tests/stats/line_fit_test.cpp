// The least-squares line (stats/line_fit.hpp): exact on a line, NaN points skipped, the slope's
// standard error against the textbook formula, too few points.
#include "stats/line_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using hardshock::stats::fit_line;

TEST(LineFit, IsExactOnALineAndSkipsNonFinitePoints) {
  std::vector<double> t, y;
  for (int k = 0; k < 10; ++k) {
    t.push_back(0.5 * k);
    y.push_back(k == 4 ? NAN : 3.0 - 2.0 * t.back());
  }
  const auto f = fit_line(t, y, 0, t.size());
  EXPECT_EQ(f.n, 9u);
  EXPECT_NEAR(f.slope, -2.0, 1e-12);
  EXPECT_NEAR(f.slope_se, 0.0, 1e-7);
  // Only the window [first, end) counts.
  y[0] = 100.0;
  EXPECT_NEAR(fit_line(t, y, 1, t.size()).slope, -2.0, 1e-12);
}

TEST(LineFit, SlopeErrorIsTheRegressionStandardError) {
  // Residuals +-1 alternating about y = t: RSS = n, se^2 = RSS/(n-2) / sum (t - tbar)^2.
  std::vector<double> t, y;
  for (int k = 0; k < 8; ++k) {
    t.push_back(k);
    y.push_back(k + (k % 2 ? 1.0 : -1.0));
  }
  const auto f = fit_line(t, y, 0, t.size());
  double tbar = 0;
  for (double x : t) tbar += x / 8;
  double stt = 0;
  for (double x : t) stt += (x - tbar) * (x - tbar);
  double rss = 0;
  const double icpt = (28.0 - f.slope * 28.0) / 8;  // (sum y - b sum t) / n; sum y = sum t = 28
  for (int k = 0; k < 8; ++k) rss += std::pow(y[k] - icpt - f.slope * t[k], 2);
  EXPECT_NEAR(f.slope_se, std::sqrt(rss / 6 / stt), 1e-12);
  EXPECT_GT(f.slope_se, 0.0);
}

TEST(LineFit, NeedsThreePoints) {
  const std::vector<double> t{0, 1, 2}, y{1, NAN, 3};
  const auto f = fit_line(t, y, 0, t.size());
  EXPECT_EQ(f.n, 2u);
  EXPECT_TRUE(std::isnan(f.slope));
  EXPECT_TRUE(std::isnan(f.slope_se));
}
