#pragma once
// The homogeneous-cooling reference of a granular gas (Maxwellian velocities, PHYSICS.md
// "Haff's law"): T(t)/T1 from Haff's law (theory/haff.hpp) or from the activated-cooling ODE
// (theory/activation.hpp), against which the cooling scenario measures the clustering onset.
// Times in tau1 at the gas's own density, T1 = 1/2 (u_rms1 = 1).
#include <string>
#include <vector>

namespace hardshock::theory {

/// What the homogeneous kinetic theory (Maxwellian velocities) says about a model's cooling
/// (each collision model names its own: physics/collision_models.hpp).
enum class CoolingTheory {
  kElastic,              ///< no dissipation: T = const
  kConstantRestitution,  ///< every collision at restitution(): Haff's law (with its a2)
  kActivated,            ///< restitution() when |g_n| >= threshold(): the activated-cooling ODE
  kUnknown,              ///< no theory here: no cooling reference, no continuum model
};

/// The homogeneous-cooling reference T/T1 at times t (tau1, increasing from 0): Haff's law with
/// a2 for kElastic and kConstantRestitution (eps the restitution, 1 for elastic); for kActivated
/// the homogeneous ODE dT/dt = -(1 - eps^2) (omega/2) F(y) T, omega = sqrt(T/T1),
/// y = u*^2 / (4 T), T1 = 1/2 (Maxwellian, no a2), integrated by RK4 in steps of at most
/// 0.01 tau1 (ustar = u*, u_rms1); NaN for kUnknown. `name` (if given) is set to "haff",
/// "activated_homogeneous" or "none".
std::vector<double> cooling_reference_temperature(CoolingTheory theory, double eps, double ustar,
                                                  const std::vector<double>& t,
                                                  std::string* name = nullptr);

}  // namespace hardshock::theory
