// The homogeneous-cooling reference (theory/cooling_reference.hpp): Haff's law, the activated
// ODE in its two limits, and no reference for a model the theory does not cover.
#include "theory/cooling_reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "theory/haff.hpp"

using hardshock::theory::cooling_reference_temperature;
using hardshock::theory::CoolingTheory;

TEST(CoolingReference, IsHaffOrTheActivatedOde) {
  const std::vector<double> t{0, 1, 5, 10};
  std::string name;
  auto ref = cooling_reference_temperature(CoolingTheory::kConstantRestitution, 0.9, 0, t, &name);
  EXPECT_EQ(name, "haff");
  for (std::size_t k = 0; k < t.size(); ++k)
    EXPECT_DOUBLE_EQ(ref[k], hardshock::theory::haff_temperature_ratio(0.9, t[k]));
  // Activated with a threshold far below u_rms: every collision is inelastic, so the ODE gives
  // Haff's law without the a2 correction, 1/(1 + (1 - eps^2) t / 4)^2.
  ref = cooling_reference_temperature(CoolingTheory::kActivated, 0.9, 1e-6, t, &name);
  EXPECT_EQ(name, "activated_homogeneous");
  for (std::size_t k = 0; k < t.size(); ++k)
    EXPECT_NEAR(ref[k], 1 / std::pow(1 + 0.19 * t[k] / 4, 2), 1e-9);
  // A threshold far above u_rms: no cooling at all.
  ref = cooling_reference_temperature(CoolingTheory::kActivated, 0.9, 50.0, t);
  EXPECT_NEAR(ref.back(), 1.0, 1e-12);
}

TEST(CoolingReference, ElasticIsConstantAndUnknownHasNone) {
  const std::vector<double> t{0, 2, 7};
  std::string name;
  auto ref = cooling_reference_temperature(CoolingTheory::kElastic, 1.0, 0, t, &name);
  EXPECT_EQ(name, "haff");
  for (double r : ref) EXPECT_EQ(r, 1.0);
  ref = cooling_reference_temperature(CoolingTheory::kUnknown, 0.9, 0, t, &name);
  EXPECT_EQ(name, "none");
  ASSERT_EQ(ref.size(), t.size());
  for (double r : ref) EXPECT_TRUE(std::isnan(r));
}
