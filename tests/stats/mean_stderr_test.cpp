// The one home of the mean and its standard error (stats/mean_stderr.hpp): both forms against
// the textbook values, the non-finite rule, and the unbiased variance on synthetic normal data.
#include "stats/mean_stderr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace hardshock::stats {
namespace {

TEST(MeanStderr, BothFormsGiveTheTextbookValues) {
  // 1..5: mean 3, s^2 = sum (x - 3)^2 / 4 = 10 / 4, SE = sqrt(2.5 / 5).
  const std::vector<double> v = {1, 2, 3, 4, 5};
  const MeanStderr m = mean_stderr(v);
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  EXPECT_DOUBLE_EQ(m.se, std::sqrt(2.5 / 5));
  EXPECT_EQ(m.n, 5u);
  double sum = 0, sum2 = 0;
  for (double x : v) {
    sum += x;
    sum2 += x * x;
  }
  EXPECT_DOUBLE_EQ(variance_from_sums(5, sum, sum2), 2.5);
  EXPECT_DOUBLE_EQ(stderr_from_sums(5, sum, sum2), std::sqrt(2.5 / 5));
  // Below two values there is no spread.
  EXPECT_TRUE(std::isnan(mean_stderr(std::vector<double>{7.0}).se));
  EXPECT_DOUBLE_EQ(mean_stderr(std::vector<double>{7.0}).mean, 7.0);
  EXPECT_TRUE(std::isnan(mean_stderr(std::vector<double>{}).mean));
  EXPECT_TRUE(std::isnan(stderr_from_sums(1, 7, 49)));
  // Round-off cannot make the variance negative.
  EXPECT_EQ(variance_from_sums(3, 3 * 0.1, 3 * 0.1 * 0.1 * (1 - 1e-16)), 0.0);
}

TEST(MeanStderr, NonFiniteValuesPropagateOrAreSkipped) {
  const std::vector<double> v = {1, NAN, 3};
  EXPECT_TRUE(std::isnan(mean_stderr(v).mean));
  const MeanStderr s = mean_stderr(v, NonFinite::kSkip);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.se, 1.0);  // s^2 = 2, SE = sqrt(2 / 2)
  EXPECT_EQ(s.n, 2u);
}

TEST(MeanStderr, VarianceIsUnbiasedAndTheStderrIsTheSpreadOfMeans) {
  // 20000 samples of n = 4 normal values, sigma = 2: the mean of s^2 is sigma^2 = 4 (an n in
  // place of n - 1 gives 3), and SE^2 = s^2 / n averages to the variance of the sample means.
  std::mt19937_64 rng(12345);
  std::normal_distribution<double> normal(1.0, 2.0);
  constexpr int kSets = 20000, kN = 4;
  std::vector<double> s2, se2, means;
  for (int q = 0; q < kSets; ++q) {
    std::vector<double> v(kN);
    double sum = 0, sum2 = 0;
    for (double& x : v) {
      x = normal(rng);
      sum += x;
      sum2 += x * x;
    }
    const MeanStderr m = mean_stderr(v);
    EXPECT_NEAR(m.se, stderr_from_sums(kN, sum, sum2), 1e-12);
    s2.push_back(m.se * m.se * kN);
    se2.push_back(m.se * m.se);
    means.push_back(m.mean);
  }
  const MeanStderr var = mean_stderr(s2);
  EXPECT_NEAR(var.mean, 4.0, 4 * var.se) << "mean s^2 " << var.mean << " +- " << var.se;
  const MeanStderr spread = mean_stderr(means);
  const double var_of_means = spread.se * spread.se * kSets;  // s^2 of the sample means
  const MeanStderr mse = mean_stderr(se2);
  // Var of the means is sigma^2 / n = 1; its own relative error ~ sqrt(2 / kSets) = 1%.
  EXPECT_NEAR(mse.mean, var_of_means, 4 * (mse.se + var_of_means * std::sqrt(2.0 / kSets)))
      << "mean SE^2 " << mse.mean << ", variance of the means " << var_of_means;
}

}  // namespace
}  // namespace hardshock::stats
