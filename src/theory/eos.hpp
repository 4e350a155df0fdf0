#pragma once
// Hard-disk equations of state (PHYSICS.md "Equation of state and transport").
// Z = p / (n T) is the compressibility factor; eta the packing fraction. Temperatures in
// u_rms1^2 (T = u_rms^2 / 2, T1 = 1/2), speeds in u_rms1, unit disk mass (rho = n).

namespace hardshock::theory {

/// Enskog factor = Henderson's pair correlation at contact, b2 = (1 - 7 eta/16) / (1 - eta)^2.
/// Used for lambda1 (paper) and as the collision-frequency enhancement over Boltzmann.
double enskog_b2(double eta);

/// Helfand (scaled-particle) EOS, the paper's: Z = 1 / (1 - eta)^2.
double helfand_z(double eta);

/// Pressure of the Helfand gas, p = n T Z(eta) (unit mass, so rho = n): number density and
/// temperature in any units, p in their product (rho1 T1 with rho / rho1 and T / T1).
double helfand_pressure(double number_density, double temperature, double eta);

/// Pressure ratio p2/p1 of two Helfand states of one gas, state 1 at packing fraction eta1 and
/// state 2 at rho2/rho1 = density_ratio, T2/T1 = temperature_ratio:
/// p2/p1 = (rho2/rho1)(T2/T1) Z(eta2)/Z(eta1) = (rho2/rho1)(T2/T1) ((1 - eta1)/(1 - eta2))^2,
/// eta2 = eta1 rho2/rho1 (the end state `hardshock sweep` registers on the elastic plateau).
double helfand_pressure_ratio(double density_ratio, double temperature_ratio, double eta1);

/// Long-wavelength structure factor of the Helfand gas, S0 = T (dn/dp)_T = 1 / d(eta Z)/d eta =
/// (1 - eta)^3 / (1 + eta): count fluctuations in cells much larger than d are S0 times Poisson.
double helfand_s0(double eta);

/// Henderson EOS: Z = (1 + eta^2/8) / (1 - eta)^2 = 1 + 2 eta b2(eta) (virial route).
double henderson_z(double eta);

/// Upper end of the fluid branch for the dense EOS: liquid-hexatic coexistence starts at
/// eta = 0.700 (Bernard & Krauth 2011); the Kolafa-Rottner fit data end at eta ~ 0.707.
inline constexpr double kDenseEosEtaMax = 0.70;

/// Accurate dense hard-disk fluid EOS of Kolafa & Rottner, Mol. Phys. 104, 3435 (2006)
/// (cond-mat/0608356): Z = sum_i C_i x^i, x = eta/(1 - eta), fit with rho_max = 0.90. Built
/// from the exact virial coefficients (it reproduces B2..B7 to 1e-4) and MD data up to the
/// hexatic transition. Valid for 0 <= eta <= kDenseEosEtaMax; NaN outside.
double kolafa_rottner_z(double eta);

/// Contact value implied by an EOS through the collisional virial Z - 1 = 2 eta g(eta).
double contact_value_from_z(double z, double eta);

/// Contact value of the dense EOS, (Z_KR - 1) / (2 eta); NaN outside its range.
double dense_contact_value(double eta);

/// Adiabatic sound speed of the Helfand gas (u_rms1), temperature T in u_rms1^2:
/// c^2 = T Z [1 + Z + 2 eta/(1 - eta)], Z = 1/(1 - eta)^2. This is T (Z + eta Z' + Z^2) for
/// p = n T Z(eta) with e = T per unit mass (c_v = 1 in 2D). Dilute: c^2 = 2 T (gamma = 2).
double sound_speed(double eta, double temperature);

}  // namespace hardshock::theory
