#include "theory/cooling_reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "theory/activation.hpp"
#include "theory/haff.hpp"

namespace hardshock::theory {

std::vector<double> cooling_reference_temperature(CoolingTheory theory, double eps, double ustar,
                                                  const std::vector<double>& t, std::string* name) {
  std::vector<double> out(t.size());
  switch (theory) {
    case CoolingTheory::kElastic:
    case CoolingTheory::kConstantRestitution:
      if (name) *name = "haff";
      for (std::size_t k = 0; k < t.size(); ++k) out[k] = haff_temperature_ratio(eps, t[k]);
      return out;
    case CoolingTheory::kUnknown:
      // No homogeneous theory for this model: no reference, and no clustering onset from it.
      if (name) *name = "none";
      out.assign(t.size(), std::numeric_limits<double>::quiet_NaN());
      return out;
    case CoolingTheory::kActivated:
      break;
  }
  if (name) *name = "activated_homogeneous";
  // theta = T/T1, T1 = 1/2: omega = sqrt(theta) (1/tau1), u_rms^2 = 2 T = theta, y = u*^2 / (2
  // theta).
  auto rate = [&](double theta) {
    if (theta <= 0) return 0.0;
    const double y = activation_parameter(ustar, std::sqrt(theta));
    return -cooling_rate(eps, std::sqrt(theta), y) * theta;
  };
  double theta = 1.0, now = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double span = t[k] - now;
    const auto steps = static_cast<std::size_t>(std::ceil(std::max(0.0, span) / 0.01));
    const double h = steps ? span / static_cast<double>(steps) : 0.0;
    for (std::size_t s = 0; s < steps; ++s) {
      const double k1 = rate(theta), k2 = rate(theta + 0.5 * h * k1),
                   k3 = rate(theta + 0.5 * h * k2), k4 = rate(theta + h * k3);
      theta += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0;
    }
    now = t[k];
    out[k] = theta;
  }
  return out;
}

}  // namespace hardshock::theory
