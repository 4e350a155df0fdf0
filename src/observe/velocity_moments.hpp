#pragma once
// Moments of the peculiar velocities u = v - <v> of a set of disks (2D): the temperature
// T = <|u|^2>/2 (u_rms1^2; T1 = 1/2), the kurtosis K = <|u|^4>/<|u|^2>^2 (2 for a 2D
// Maxwell-Boltzmann gas, 1 for the lattice start's equal speeds), and the sampling standard
// error of K (delta method on the sample moments of E = |u|^2: for a Maxwellian 2/sqrt(N)).
// The one home of these moments: thermalization checks, the cooling and equilibrium samplers.
#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/simulation.hpp"

namespace hardshock {

struct VelocityMoments {
  double temperature = 0;      ///< <|u|^2>/2 (u_rms1^2)
  double kurtosis = 0;         ///< <|u|^4>/<|u|^2>^2
  double kurtosis_stderr = 0;  ///< sampling standard error of kurtosis (one configuration)
};

/// The sums the moments are made of: the mean velocity (ux, uy) and s_k = sum |u|^(2k) of the
/// peculiar velocities, k = 1..4, over n disks.
struct PeculiarSums {
  double n = 0, ux = 0, uy = 0;
  double s2 = 0, s4 = 0, s6 = 0, s8 = 0;
};

inline PeculiarSums peculiar_sums(const std::vector<Disk>& d) {
  PeculiarSums m;
  if (d.empty()) return m;
  for (const auto& a : d) {
    m.ux += a.vx;
    m.uy += a.vy;
  }
  m.n = static_cast<double>(d.size());
  m.ux /= m.n;
  m.uy /= m.n;
  for (const auto& a : d) {
    const double u2 = (a.vx - m.ux) * (a.vx - m.ux) + (a.vy - m.uy) * (a.vy - m.uy);
    m.s2 += u2;
    m.s4 += u2 * u2;
    m.s6 += u2 * u2 * u2;
    m.s8 += u2 * u2 * u2 * u2;
  }
  return m;
}

inline VelocityMoments velocity_moments(const std::vector<Disk>& d) {
  VelocityMoments m;
  if (d.empty()) return m;
  const PeculiarSums p = peculiar_sums(d);
  const double n = p.n, s2 = p.s2, s4 = p.s4;
  m.temperature = 0.5 * s2 / n;
  if (!(s2 > 0)) return m;
  m.kurtosis = s4 * n / (s2 * s2);
  // K = m2 / m1^2 with m_k = <E^k>, E = |u|^2; Var(K) ~ g' C g / N, g = (-2 m2/m1^3, 1/m1^2).
  const double m1 = s2 / n, m2 = s4 / n, m3 = p.s6 / n, m4 = p.s8 / n;
  const double v11 = m2 - m1 * m1, v22 = m4 - m2 * m2, v12 = m3 - m1 * m2;
  const double g1 = -2.0 * m2 / (m1 * m1 * m1), g2 = 1.0 / (m1 * m1);
  const double var = (g1 * g1 * v11 + 2.0 * g1 * g2 * v12 + g2 * g2 * v22) / n;
  m.kurtosis_stderr = std::sqrt(std::max(0.0, var));
  return m;
}

}  // namespace hardshock
