// Theory library and `hardshock theory` tests. Expected values are derived here independently of
// the library (closed forms, limits, quadrature, conservation laws) or taken from the literature
// with the source next to the number. Units as in PHYSICS.md: lambda1, u_rms1, tau1, T1 = 1/2.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli/theory_command.hpp"
#include "theory/activation.hpp"
#include "theory/eos.hpp"
#include "theory/haff.hpp"
#include "theory/shock.hpp"
#include "theory/stability.hpp"
#include "theory/units.hpp"

namespace th = hardshock::theory;
using std::numbers::pi;

namespace {

// Composite Simpson rule on [a, b] with n (even) intervals.
double simpson(const std::function<double(double)>& f, double a, double b, int n = 20000) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += f(a + i * h) * (i % 2 ? 4.0 : 2.0);
  return s * h / 3.0;
}

double helfand(double eta) {
  return 1.0 / ((1.0 - eta) * (1.0 - eta));
}

}  // namespace

// ---------------------------------------------------------------- units

TEST(TheoryUnits, PaperDefaultsReproduceTheBox) {
  // PHYSICS.md: N = 30000, eta1 = 0.012, 172.9 x 17.2, d = 0.039 (radius 0.019 in the paper).
  const auto u = th::units_from_aspect(30000, 0.012, 172.9 / 17.2);
  EXPECT_NEAR(u.diameter, 0.039, 5e-4);
  EXPECT_NEAR(u.radius, 0.0195, 5e-4);
  EXPECT_NEAR(u.lx / 172.9, 1.0, 5e-3);
  EXPECT_NEAR(u.ly / 17.2, 1.0, 5e-3);
  EXPECT_DOUBLE_EQ(u.lambda1, 1.0);
  EXPECT_DOUBLE_EQ(u.tau1, 1.0);
  // The defining relations, written out: eta = N pi d^2/(4A), lambda = 1/(sqrt(2 pi) d n b2).
  const double area = u.lx * u.ly;
  EXPECT_NEAR(30000 * pi * u.diameter * u.diameter / (4 * area), 0.012, 1e-14);
  const double b2 = (1 - 7 * 0.012 / 16) / std::pow(1 - 0.012, 2);
  EXPECT_NEAR(1.0 / (std::sqrt(2 * pi) * u.diameter * (30000 / area) * b2), 1.0, 1e-13);
  EXPECT_NEAR(u.n1, 30000 / area, 1e-12);
}

TEST(TheoryUnits, BoxInDiametersAndInLambdaRoundTrip) {
  const auto ref = th::units_from_aspect(30000, 0.012, 172.9 / 17.2);
  const auto from_d =
      th::units_from_box_diameters(30000, ref.lx / ref.diameter, ref.ly / ref.diameter);
  EXPECT_NEAR(from_d.eta1, 0.012, 1e-14);
  EXPECT_NEAR(from_d.diameter, ref.diameter, 1e-14);
  EXPECT_NEAR(from_d.lx, ref.lx, 1e-10);
  const auto from_l = th::units_from_box_lambda(30000, ref.lx, ref.ly);
  EXPECT_NEAR(from_l.eta1, 0.012, 1e-13);
  EXPECT_NEAR(from_l.diameter, ref.diameter, 1e-13);
  // The paper's literal box is 0.6% short of eta1 = 0.012 in lambda1 units: eta b2^2 = A/(8N).
  const auto paper = th::units_from_box_lambda(30000, 172.9, 17.2);
  EXPECT_NEAR(paper.eta1, 0.012, 1e-4);
  EXPECT_NEAR(th::mean_free_path(paper.diameter, paper.n1, paper.eta1), 1.0, 1e-12);
}

// ---------------------------------------------------------------- equation of state

TEST(TheoryEos, ClosedForms) {
  EXPECT_DOUBLE_EQ(th::enskog_b2(0.0), 1.0);
  EXPECT_DOUBLE_EQ(th::enskog_b2(0.5), (1 - 7.0 / 32) / 0.25);  // 3.125
  EXPECT_DOUBLE_EQ(th::helfand_z(0.5), 4.0);
  EXPECT_DOUBLE_EQ(th::henderson_z(0.5), (1 + 1.0 / 32) / 0.25);
  // Henderson Z is the virial route of Henderson's contact value: Z - 1 = 2 eta b2 (PHYSICS.md).
  for (double eta : {0.01, 0.2, 0.45, 0.65}) {
    EXPECT_NEAR(th::henderson_z(eta), 1 + 2 * eta * th::enskog_b2(eta), 1e-12);
  }
}

TEST(TheoryEos, DenseMatchesExactVirialSeriesAtLowDensity) {
  // Exact hard-disk virial coefficients in powers of eta, Z = 1 + sum_n B_n eta^(n-1):
  // B2 = 2; B3 = 4 (4/3 - sqrt3/pi) (Tonks); B4 = 8 (2 - 9 sqrt3/(2 pi) + 10/pi^2) (Rowlinson);
  // B5 = 16 * 0.33355604 (Kratky 1982; Clisby & McCoy, J. Stat. Phys. 122, 15 (2006)).
  const double b3 = 4 * (4.0 / 3 - std::sqrt(3.0) / pi);
  const double b4 = 8 * (2 - 9 * std::sqrt(3.0) / (2 * pi) + 10 / (pi * pi));
  const double b5 = 16 * 0.33355604;
  const double eta = 0.02;  // next term ~ 6.4 eta^5 = 2e-8
  const double series =
      1 + 2 * eta + b3 * eta * eta + b4 * std::pow(eta, 3) + b5 * std::pow(eta, 4);
  EXPECT_NEAR(th::kolafa_rottner_z(eta), series, 1e-7);
  EXPECT_DOUBLE_EQ(th::kolafa_rottner_z(0.0), 1.0);
  EXPECT_DOUBLE_EQ(th::dense_contact_value(0.0), 1.0);
}

TEST(TheoryEos, DenseMatchesSimulationNearFreezing) {
  // Anderson, Jankowski, Grubb, Engel & Glotzer, J. Comput. Phys. 254, 27 (2013),
  // doi:10.1016/j.jcp.2013.07.023 (the statepoint HOOMD-blue validates its hard-disk HPMC on):
  // n d^2 = 0.8887212022251435 (eta = 0.6980), beta P d^2 = 9.17079 -> Z = 10.3191.
  const double nd2 = 0.8887212022251435;
  const double eta = pi / 4 * nd2;
  const double z_sim = 9.17079 / nd2;
  EXPECT_NEAR(th::kolafa_rottner_z(eta) / z_sim, 1.0, 5e-4);  // KR2006 gives 10.3204
  // Near freezing the simple forms miss the flattening of the EOS: Henderson is 13% high,
  // Helfand 6% high; only the dense EOS is usable there.
  EXPECT_GT(th::henderson_z(eta) / z_sim, 1.10);
  EXPECT_GT(th::helfand_z(eta) / z_sim, 1.05);
}

TEST(TheoryEos, DenseReferenceValues) {
  // Kolafa & Rottner, Mol. Phys. 104, 3435 (2006), rho_max = 0.90 fit, evaluated by hand at
  // eta = 0.65: x = 13/7, Z = 8.40804 (Henderson 8.59439 is 2.2% high, Helfand 8.16327 2.9% low).
  EXPECT_NEAR(th::kolafa_rottner_z(0.65), 8.40804, 1e-4);
  EXPECT_NEAR(th::henderson_z(0.65), 8.594388, 1e-6);
  EXPECT_NEAR(th::dense_contact_value(0.65), (8.40804 - 1) / 1.3, 1e-4);
  // At eta = 0.1 all three agree to the third virial coefficient.
  EXPECT_NEAR(th::kolafa_rottner_z(0.1), th::henderson_z(0.1), 1e-4);
  // Above the fluid branch the fit is not an EOS: NaN rather than a number.
  EXPECT_TRUE(std::isnan(th::kolafa_rottner_z(0.75)));
  EXPECT_TRUE(std::isnan(th::kolafa_rottner_z(-0.1)));
}

TEST(TheoryEos, SoundSpeed) {
  // Dilute gas, gamma = 2: c^2 = gamma p / rho = 2 T, so c = u_rms = 1 at T1 = 1/2.
  EXPECT_DOUBLE_EQ(th::sound_speed(0.0, 0.5), 1.0);
  EXPECT_NEAR(th::sound_speed(0.0, 2.0), 2.0, 1e-15);
  // Isentropic derivative of p = n T Z(eta) with e = T: de = (p/n^2) dn gives dT/T = Z deta/eta,
  // so c^2 = dp/dn|_s = T (Z + eta Z' + Z^2). Z' by central difference.
  for (double eta : {0.012, 0.3, 0.6}) {
    const double h = 1e-6, t = 0.7;
    const double dz = (helfand(eta + h) - helfand(eta - h)) / (2 * h);
    const double z = helfand(eta);
    EXPECT_NEAR(th::sound_speed(eta, t), std::sqrt(t * (z + eta * dz + z * z)), 1e-7);
  }
}

TEST(TheoryEos, HelfandPressureAndCompressibility) {
  // p = n T Z(eta) with Z = 1/(1 - eta)^2 (PHYSICS.md, unit mass so rho = n).
  for (double eta : {0.0, 0.012, 0.3, 0.6}) {
    EXPECT_NEAR(th::helfand_pressure(2.5, 0.7, eta), 2.5 * 0.7 * helfand(eta), 1e-13) << eta;
  }
  EXPECT_DOUBLE_EQ(th::helfand_pressure(1.0, 0.5, 0.0), 0.5);  // ideal gas: p = n T
  // S0 = kT (dn/dp)_T = 1 / d(eta Z)/d eta: 1 for the ideal gas, 1/12 at eta = 1/2
  // ((1/2)^3 / (3/2)); everywhere the inverse of the isothermal derivative, by central difference.
  EXPECT_DOUBLE_EQ(th::helfand_s0(0.0), 1.0);
  EXPECT_NEAR(th::helfand_s0(0.5), 1.0 / 12.0, 1e-15);
  for (double eta : {0.012, 0.25, 0.6}) {
    const double h = 1e-6;
    const double d = ((eta + h) * helfand(eta + h) - (eta - h) * helfand(eta - h)) / (2 * h);
    EXPECT_NEAR(th::helfand_s0(eta), 1.0 / d, 1e-8) << eta;
  }
  // The pressure ratio across a jump (rho2/rho1, T2/T1 at eta1) is the ratio of the two Helfand
  // pressures, eta2 = eta1 rho2/rho1: the elastic plateau's p2/p1 of `hardshock sweep`.
  for (double eta1 : {0.012, 0.1}) {
    for (const auto [dr, tr] : {std::pair{1.0, 1.0}, {3.5, 40.0}, {4.2, 0.25}}) {
      const double ref = th::helfand_pressure(dr, tr, eta1 * dr) / th::helfand_pressure(1, 1, eta1);
      EXPECT_NEAR(th::helfand_pressure_ratio(dr, tr, eta1), ref, 1e-13 * ref)
          << "eta1 " << eta1 << ", rho2/rho1 " << dr << ", T2/T1 " << tr;
    }
  }
}

// ---------------------------------------------------------------- shock jump conditions

TEST(TheoryShock, IdealGasLimitIsThePolytropicHugoniot) {
  // eta1 = 0 is a gamma = 2 ideal gas: D = (gamma+1) u_p/4 + sqrt(((gamma+1) u_p/4)^2 + c1^2),
  // c1 = sqrt(2 T1) = 1 (from the mass and momentum jumps with the ideal-gas Hugoniot).
  for (double up : {0.01, 0.3, 1.0, 5.0, 50.0}) {
    const auto s = th::elastic_shock(up, 0.0);
    EXPECT_NEAR(s.shock_speed, 0.75 * up + std::sqrt(0.5625 * up * up + 1.0), 1e-12 * (1 + up));
  }
}

TEST(TheoryShock, StrongShockLimit) {
  // eta1 -> 0, u_p >> c1: rho2/rho1 -> (gamma+1)/(gamma-1) = 3, D/u_p -> (gamma+1)/2 = 3/2,
  // and e2 - e1 -> u_p^2/2 with e = T gives T2/T1 -> u_p^2 (T1 = 1/2).
  const auto s = th::elastic_shock(1e4, 0.0);
  EXPECT_NEAR(s.density_ratio, 3.0, 1e-7);
  EXPECT_NEAR(s.shock_speed / 1e4, 1.5, 1e-7);
  EXPECT_NEAR(s.temperature_ratio / 1e8, 1.0, 1e-7);
  // With eta1 = 0.012 the limit is the Hugoniot's pole: V (1 - eta1/V)^2 = (1 - V)/2.
  const double eta1 = 0.012;
  const double b = 2 * eta1 + 0.5;
  const double v_min = (b + std::sqrt(b * b - 6 * eta1 * eta1)) / 3;  // larger root
  EXPECT_NEAR(v_min * std::pow(1 - eta1 / v_min, 2), (1 - v_min) / 2, 1e-15);
  EXPECT_NEAR(th::elastic_max_compression_volume(eta1), v_min, 1e-15);
  EXPECT_NEAR(th::elastic_shock(1e5, eta1).volume_ratio, v_min, 1e-9);
  EXPECT_NEAR(th::elastic_shock(1e12, eta1).volume_ratio, v_min, 1e-15);  // at the pole
}

TEST(TheoryShock, WeakShockTravelsAtTheSoundSpeed) {
  for (double eta1 : {0.0, 0.012, 0.3}) {
    const double c1 = th::sound_speed(eta1, 0.5);
    EXPECT_NEAR(th::elastic_shock(1e-6, eta1).shock_speed / c1, 1.0, 1e-5) << eta1;
  }
}

// Rankine-Hugoniot residuals computed from the returned state with an independent Helfand EOS.
struct Residuals {
  double mass, momentum, energy;
};
Residuals jump_residuals(const th::ShockState& s, double eta1) {
  const double rho1 = 1, t1 = 0.5, d = s.shock_speed, up = s.piston_speed;
  const double rho2 = rho1 * s.density_ratio, t2 = t1 * s.temperature_ratio;
  const double p1 = rho1 * t1 * helfand(eta1), p2 = rho2 * t2 * helfand(eta1 * s.density_ratio);
  const double w = d - up;  // post-shock speed relative to the shock
  const double scale = d * d;
  return {(rho1 * d - rho2 * w) / d, (p1 + rho1 * d * d - p2 - rho2 * w * w) / scale,
          ((t1 + p1 / rho1 + 0.5 * d * d) - (t2 + p2 / rho2 + 0.5 * w * w)) / scale};
}

TEST(TheoryShock, ElasticStateSatisfiesAllThreeJumpConditions) {
  for (double eta1 : {0.0, 0.012, 0.2}) {
    for (double up : {0.05, 0.5, 2.0, 5.0, 20.0, 100.0}) {
      const auto s = th::elastic_shock(up, eta1);
      const Residuals r = jump_residuals(s, eta1);
      EXPECT_NEAR(r.mass, 0.0, 1e-12);
      EXPECT_NEAR(r.momentum, 0.0, 1e-10) << eta1 << " " << up;
      EXPECT_NEAR(r.energy, 0.0, 1e-10) << eta1 << " " << up;
      EXPECT_NEAR(s.pressure_ratio / th::elastic_hugoniot(s.volume_ratio, eta1), 1.0, 1e-9);
      EXPECT_NEAR(s.pressure_ratio / th::rayleigh_pressure(s.volume_ratio, up, eta1), 1.0, 1e-12);
      EXPECT_NEAR(s.eta2, eta1 * s.density_ratio, 1e-15);
    }
  }
}

TEST(TheoryShock, IsothermalStateConservesMassAndMomentumOnTheIsotherm) {
  const double ustar = 10, eta1 = 0.012;
  for (double up_over_ustar : {0.3, 0.5, 1.0, 2.0}) {
    const double up = up_over_ustar * ustar;
    const auto s = th::isothermal_shock(up, ustar, eta1);
    EXPECT_NEAR(s.temperature_ratio, 0.08 * ustar * ustar, 1e-12);  // u_rms2^2 = 0.08 u*^2
    const Residuals r = jump_residuals(s, eta1);
    EXPECT_NEAR(r.mass, 0.0, 1e-12);
    EXPECT_NEAR(r.momentum, 0.0, 1e-10) << up;
    // Energy is not conserved: the activated collisions took some of it.
    EXPECT_GT(r.energy, 1e-3) << up;
    EXPECT_NEAR(s.pressure_ratio / th::isotherm_pressure(s.volume_ratio, eta1, 8.0), 1.0, 1e-9);
  }
  // Paper, Fig. SimsVelocityvsUp: D/u_p approaches 1 for strong driving (V -> eta1, D <=
  // u_p/0.988).
  const auto strong = th::isothermal_shock(20.0, ustar, eta1);
  EXPECT_GT(strong.shock_speed / 20.0, 1.0);
  EXPECT_LT(strong.shock_speed / 20.0, 1.05);
  // Much denser than the elastic state at the same piston speed.
  EXPECT_GT(strong.density_ratio, 5 * th::elastic_shock(20.0, eta1).density_ratio);
}

TEST(TheoryShock, CurvesForPlotting) {
  EXPECT_DOUBLE_EQ(th::elastic_hugoniot(1.0, 0.012), 1.0);    // passes through the initial state
  EXPECT_TRUE(std::isinf(th::elastic_hugoniot(0.3, 0.012)));  // beyond maximum compression
  EXPECT_DOUBLE_EQ(th::isotherm_pressure(1.0, 0.012, 8.0), 8.0);
  EXPECT_NEAR(th::rayleigh_pressure(0.5, 2.0, 0.0), 1 + 4 / (0.5 * 0.5), 1e-14);
  EXPECT_THROW(th::elastic_shock(0.0, 0.012), std::invalid_argument);
  EXPECT_THROW(th::elastic_shock(1.0, 0.95), std::invalid_argument);
}

// ---------------------------------------------------------------- activation

TEST(TheoryActivation, FractionsAreTheMaxwellianFluxIntegrals) {
  // Collision-rate density of the normal impact speed at u_rms: g exp(-g^2/(2 u_rms^2)).
  const double urms = 1.3, ustar = 2.1;
  const auto w = [&](double g) { return g * std::exp(-g * g / (2 * urms * urms)); };
  const double top = 40 * urms;
  const double all = simpson(w, 0, top), hot = simpson(w, ustar, top);
  const auto e = [&](double g) { return g * g * w(g); };
  const double e_all = simpson(e, 0, top), e_hot = simpson(e, ustar, top);
  const double y = th::activation_parameter(ustar, urms);
  EXPECT_NEAR(th::activated_collision_fraction(y), hot / all, 1e-9);
  EXPECT_NEAR(th::activated_energy_fraction(y), e_hot / e_all, 1e-9);
}

TEST(TheoryActivation, PaperValuesFollowFromUrmsEqualsUp) {
  // PHYSICS.md "Slips": the paper's 0.005% (u_p/u* = 0.2) and 2.5% (0.3) assume u_rms = u_p.
  // y = 1/(2 R^2): 12.5 and 50/9; F = e^-y (1 + y) = 5.03e-5 and 2.535e-2. Both round to the
  // quoted percentages, so the paper's numbers are energy fractions F, not collision fractions.
  const auto a = th::activation_paper(0.2);
  EXPECT_NEAR(a.y, 12.5, 1e-12);
  EXPECT_NEAR(a.energy_fraction, std::exp(-12.5) * 13.5, 1e-18);
  EXPECT_NEAR(100 * a.energy_fraction, 0.005, 0.0005);
  const auto b = th::activation_paper(0.3);
  EXPECT_NEAR(b.energy_fraction, std::exp(-50.0 / 9) * (59.0 / 9), 1e-15);
  EXPECT_NEAR(100 * b.energy_fraction, 2.5, 0.05);
  EXPECT_NEAR(b.collision_fraction, std::exp(-50.0 / 9), 1e-15);  // 0.39% of collisions
}

TEST(TheoryActivation, ExactVariantUsesTheElasticPostShockTemperature) {
  // u_rms2^2 = 2 T2 = T2/T1 (u_rms1 units) from the elastic jump at u_p = 0.2 u*.
  const double ustar = 10, eta1 = 0.012;
  const auto s = th::elastic_shock(2.0, eta1);
  const double y = ustar * ustar / (2 * s.temperature_ratio);
  const auto x = th::activation_exact(0.2, ustar, eta1);
  EXPECT_NEAR(x.y, y, 1e-12);
  EXPECT_NEAR(x.energy_fraction, std::exp(-y) * (1 + y), 1e-15);
  // Energy jump: e2 - e1 = (p1 + p2)(1 - V)/2 = u_p^2/2 + p1 u_p/D, so u_rms2^2 = 2 T2 =
  // u_p^2 + 1 + 2 p1 u_p/D > u_p^2: hotter than the paper assumes, and ~0.13% is activated
  // instead of 0.005% at u_p/u* = 0.2.
  const double p1 = 0.5 * helfand(eta1);
  EXPECT_NEAR(s.temperature_ratio, 4.0 + 1.0 + 2 * p1 * 2.0 / s.shock_speed, 1e-12);
  EXPECT_NEAR(100 * x.energy_fraction, 0.13, 0.01);
  EXPECT_GT(x.energy_fraction, 5 * th::activation_paper(0.2).energy_fraction);
  EXPECT_GT(th::activation_exact(0.3, ustar, eta1).energy_fraction,
            th::activation_paper(0.3).energy_fraction);
}

TEST(TheoryActivation, CoolingRate) {
  EXPECT_DOUBLE_EQ(th::cooling_rate(1.0, 3.0, 0.0), 0.0);
  // No threshold (y = 0): zeta = (1 - eps^2) omega / 2, the Haff rate without a2 (2x k/omega).
  EXPECT_NEAR(th::cooling_rate(0.9, 1.0, 0.0), 0.19 / 2, 1e-15);
  EXPECT_NEAR(th::cooling_rate(0.9, 2.0, 4.0), 0.19 * std::exp(-4.0) * 5, 1e-15);
}

// ---------------------------------------------------------------- Haff's law

TEST(TheoryHaff, SonineCoefficient) {
  EXPECT_DOUBLE_EQ(th::haff_a2(1.0), 0.0);
  EXPECT_NEAR(th::haff_a2(1 / std::sqrt(2.0)), 0.0, 1e-15);
  // eps = 0.9 by hand: 16 (0.1)(1 - 1.62) / (57 - 22.5 + 2.43) = -0.992 / 36.93.
  EXPECT_NEAR(th::haff_a2(0.9), -0.992 / 36.93, 1e-12);
  EXPECT_LT(th::haff_a2(0.8), 0.0);
  EXPECT_LT(th::haff_a2(0.95), 0.0);
  EXPECT_NEAR(th::haff_a2(0.5), 4.0 / 48.25, 1e-12);  // positive below 1/sqrt(2)
}

TEST(TheoryHaff, TemperatureDecay) {
  EXPECT_DOUBLE_EQ(th::haff_temperature_ratio(0.9, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(th::haff_temperature_ratio(1.0, 100.0), 1.0);
  const double k = 0.19 * (1 + 3 * (-0.992 / 36.93) / 16) / 4;
  EXPECT_NEAR(th::haff_temperature_ratio(0.9, 10.0), 1 / std::pow(1 + 10 * k, 2), 1e-14);
  // The law solves dT/dt = -2 k T^(3/2) (collision frequency ~ sqrt(T)).
  const double h = 1e-5, t = 7.0;
  const double dtdt =
      (th::haff_temperature_ratio(0.8, t + h) - th::haff_temperature_ratio(0.8, t - h)) / (2 * h);
  EXPECT_NEAR(dtdt, -2 * th::haff_rate(0.8) * std::pow(th::haff_temperature_ratio(0.8, t), 1.5),
              1e-9);
}

TEST(TheoryHaff, LocalMeanFreeTimes) {
  // t'(t) = int_0^t sqrt(T/T1) dt (tau1/tau = sqrt(T/T1) at constant density).
  for (double eps : {0.8, 0.95}) {
    const double t = 30;
    const double num = simpson(
        [&](double s) { return std::sqrt(th::haff_temperature_ratio(eps, s)); }, 0, t, 2000);
    const double tl = th::haff_local_time(eps, t);
    EXPECT_NEAR(tl, num, 1e-10);
    EXPECT_NEAR(th::haff_time_from_local(eps, tl), t, 1e-10);
    EXPECT_NEAR(th::haff_temperature_ratio_local(eps, tl), th::haff_temperature_ratio(eps, t),
                1e-13);
  }
  EXPECT_DOUBLE_EQ(th::haff_local_time(1.0, 5.0), 5.0);
  EXPECT_NEAR(th::haff_local_time(1 - 1e-12, 5.0), 5.0, 1e-9);
}

// ---------------------------------------------------------------- hardshock theory

namespace {
struct CommandResult {
  int code;
  std::string out, err;
};
CommandResult run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = hardshock::theory_command(args, out, err);
  return {code, out.str(), err.str()};
}
// Bad input: exit 2, nothing on stdout, exactly this one line on stderr.
void bad(const std::vector<std::string>& args, const std::string& expect) {
  const CommandResult r = run(args);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(r.err, "hardshock theory: " + expect + "\n");
}
nlohmann::json ok_json(const std::vector<std::string>& args) {
  const CommandResult r = run(args);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty());
  return nlohmann::json::parse(r.out);
}
}  // namespace

TEST(TheoryCommand, TopicsPrintTheirKeys) {
  const auto u = ok_json({"units"});
  for (const char* k : {"diameter", "radius", "lambda1", "tau1", "n1", "lx", "ly"}) {
    EXPECT_TRUE(u.contains(k)) << k;
  }
  EXPECT_NEAR(u["diameter"].get<double>(), 0.039, 5e-4);
  const auto u2 = ok_json({"units", "--n", "1000", "--eta", "0.1", "--aspect", "1"});
  EXPECT_NEAR(u2["lx"].get<double>(), u2["ly"].get<double>(), 1e-12);

  const auto e = ok_json({"eos", "--eta", "0.5", "--temperature", "0.5"});
  for (const char* k : {"helfand_z", "henderson_z", "dense_z", "b2", "sound_speed"}) {
    EXPECT_TRUE(e.contains(k)) << k;
  }
  EXPECT_DOUBLE_EQ(e["helfand_z"].get<double>(), 4.0);
  EXPECT_TRUE(ok_json({"eos", "--eta", "0.8"})["dense_z"].is_null());  // beyond the fluid branch

  const auto s = ok_json({"shock", "--model", "elastic", "--up", "2", "--eta1", "0.012"});
  const auto si = ok_json({"shock", "--model", "isothermal", "--up", "20", "--ustar", "10"});
  for (const auto* j : {&s, &si}) {
    for (const char* k : {"shock_speed", "density_ratio", "temperature_ratio", "pressure_ratio"}) {
      EXPECT_TRUE(j->contains(k)) << k;
    }
  }
  EXPECT_NEAR(s["shock_speed"].get<double>(), th::elastic_shock(2.0, 0.012).shock_speed, 1e-12);
  EXPECT_NEAR(si["temperature_ratio"].get<double>(), 8.0, 1e-12);

  const auto a = ok_json({"activation", "--up-over-ustar", "0.3"});
  EXPECT_NEAR(a["energy_fraction"].get<double>(), 0.02535, 1e-4);
  EXPECT_TRUE(a.contains("collision_fraction"));
  const auto ax = ok_json({"activation", "--up-over-ustar", "0.2", "--exact", "--ustar", "10"});
  EXPECT_GT(ax["energy_fraction"].get<double>(), 1e-4);

  const auto h = ok_json({"haff", "--eps", "0.9", "--t", "10"});
  EXPECT_NEAR(h["a2"].get<double>(), -0.992 / 36.93, 1e-12);
  EXPECT_TRUE(h.contains("temperature_ratio"));
  EXPECT_EQ(ok_json({"haff", "--eps=1", "--t=3"})["temperature_ratio"].get<double>(), 1.0);
}

TEST(TheoryCommand, PrettyTwoSpaceJson) {
  const CommandResult r = run({"haff", "--eps", "0.9", "--t", "1"});
  EXPECT_EQ(r.out.rfind("{\n  \"", 0), 0u) << r.out;
}

TEST(TheoryCommand, BadInputIsOneLineAndExitCode2) {
  bad({"eos", "--eta", "1.5"}, "--eta = 1.5 is out of range (0, 0.9)");
  bad({"eos", "--eta", "abc"}, "--eta = abc is not a number");
  bad({"eos", "--eta", "0.1x"}, "--eta = 0.1x is not a number");
  bad({"eos", "--eta"}, "--eta needs a value");
  bad({"eos", "--bogus", "1"}, "unknown option --bogus for topic eos");
  bad({"eos", "--eta", "0.1", "--eta", "0.2"}, "--eta given twice");
  bad({"frobnicate"}, "unknown topic 'frobnicate' (try --help)");
  bad({}, "missing topic (units, eos, shock, activation, haff, stability)");
  bad({"haff", "--eps", "0", "--t", "1"}, "--eps = 0 is out of range (0, 1]");
  bad({"haff", "--eps", "1.01", "--t", "1"}, "--eps = 1.01 is out of range (0, 1]");
  bad({"haff", "--eps", "0.9"}, "--t is required");
  bad({"shock", "--up", "-1"}, "--up = -1 is out of range (0, 1e+06]");
  bad({"activation", "--up-over-ustar", "-1"}, "--up-over-ustar = -1 is out of range (0, inf)");
  bad({"shock", "--up", "1", "--model", "plastic"},
      "--model = plastic is not one of elastic, isothermal");
  bad({"shock", "--up", "1", "--eta1", "0.9"}, "--eta1 = 0.9 is out of range (0, 0.9)");
  bad({"units", "--n", "2.5"}, "--n = 2.5 is not an integer");
  bad({"activation", "--up-over-ustar", "0.2", "--ustar", "10"}, "--ustar needs --exact");
  bad({"eos", "--eta", "nan"}, "--eta = nan is not a number");
}

TEST(TheoryCommand, Help) {
  for (const auto& args :
       {std::vector<std::string>{"--help"}, std::vector<std::string>{"shock", "--help"}}) {
    const CommandResult r = run(args);
    EXPECT_EQ(r.code, 0);
    for (const char* topic : {"units", "eos", "shock", "activation", "haff", "--up-over-ustar"}) {
      EXPECT_NE(r.out.find(topic), std::string::npos) << topic;
    }
  }
}

// ---------------------------------------------------------------- hardshock theory stability

namespace {
std::filesystem::path temp_file(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("hardshock_stability_test_" +
                    std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(TheoryStabilityCommand, TheoryCurveRows) {
  const CommandResult r = run(
      {"stability", "--model", "isothermal", "--up-min", "2", "--up-max", "30", "--points", "8"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["model"], "isothermal");
  ASSERT_EQ(j["points"].size(), 8u);
  const auto& last = j["points"][7];
  EXPECT_DOUBLE_EQ(last["piston_speed"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(last["up_over_ustar"].get<double>(), 3.0);
  const th::HugoniotStability s = th::isothermal_stability(30.0, 10.0, 0.012);
  EXPECT_DOUBLE_EQ(last["h"].get<double>(), s.dk.h);
  EXPECT_DOUBLE_EQ(last["upper"].get<double>(), 1 + 2 * s.dk.mach2);
  EXPECT_DOUBLE_EQ(last["emission_lower"].get<double>(), s.dk.emission_lower);
  EXPECT_EQ(last["verdict"], "stable");
  const auto e = nlohmann::json::parse(run({"stability"}).out);
  EXPECT_EQ(e["model"], "elastic");
  EXPECT_EQ(e["points"].size(), 30u);
}

TEST(TheoryStabilityCommand, FromSweepFile) {
  std::ostringstream csv;
  csv << "# made by this test\npiston.speed,piston_speed,threshold,registration,shock_speed,"
         "shock_speed_stderr\n";
  for (const double up : {10.0, 15.0, 20.0}) {
    csv << up << "," << up << ",10,isotherm_8pct,"
        << th::isothermal_shock(up, 10, 0.012).shock_speed << ",0.01\n";
  }
  const auto path = temp_file("sweep.csv", csv.str());
  const CommandResult r = run({"stability", "--from-sweep", path.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["points"].size(), 3u);
  const auto& mid = j["points"][1];
  EXPECT_DOUBLE_EQ(mid["up_over_ustar"].get<double>(), 1.5);
  EXPECT_EQ(mid["registration"], "isotherm_8pct");
  EXPECT_EQ(mid["derivative"], "three-point");
  EXPECT_GT(mid["h_stderr"].get<double>(), 0.0);
  EXPECT_EQ(mid["verdict"], "stable");
}

TEST(TheoryStabilityCommand, BadInputIsOneLineAndExitCode2) {
  bad({"stability", "--model", "plastic"}, "--model = plastic is not one of elastic, isothermal");
  bad({"stability", "--points", "0"}, "--points = 0 is out of range [1, 10000]");
  bad({"stability", "--points", "2.5"}, "--points = 2.5 is not an integer");
  bad({"stability", "--up-min", "5", "--up-max", "4"}, "--up-max = 4 is out of range [5, 1e+06]");
  bad({"stability", "--ustar", "10"}, "--ustar applies only to --model isothermal");
  bad({"stability", "--from-sweep", "/nonexistent/sweep.csv"},
      "--from-sweep = /nonexistent/sweep.csv cannot be read");
  bad({"stability", "--from-sweep", "x.csv", "--model", "elastic"},
      "--model does not apply with --from-sweep");
  const auto nocol = temp_file("nocol.csv", "piston_speed,D\n1,2\n2,3\n");
  bad({"stability", "--from-sweep", nocol.string()},
      "--from-sweep = " + nocol.string() +
          " has no piston_speed and shock_speed columns (needs both)");
  const auto slow = temp_file("slow.csv", "piston_speed,shock_speed\n1,2\n2,1.5\n");
  bad({"stability", "--from-sweep", slow.string()},
      "--from-sweep = " + slow.string() +
          ": row 2 needs shock_speed > piston_speed > 0 (got 2, 1.5)");
  const auto word = temp_file("word.csv", "piston_speed,shock_speed\n1,fast\n");
  bad({"stability", "--from-sweep", word.string()},
      "--from-sweep = " + word.string() + ": row 1 column shock_speed = 'fast' is not a number");
  const auto single = temp_file("single.csv", "piston_speed,shock_speed\n1,2\n");
  bad({"stability", "--from-sweep", single.string()},
      "--from-sweep = " + single.string() + " has 1 points (needs >= 2)");
}
