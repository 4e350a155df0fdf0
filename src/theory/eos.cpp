#include "theory/eos.hpp"

#include <cmath>
#include <limits>

namespace hardshock::theory {
namespace {

// Kolafa & Rottner (2006), rho_max = 0.90 fit: (power of x, coefficient). Low orders are fixed
// by the known virial coefficients, the isolated high powers (22, 57) carry the steepening and
// the flattening towards the hexatic transition seen in the MD data.
struct Term {
  int power;
  double c;
};
constexpr Term kKolafaRottner[] = {
    {0, 1.0},
    {1, 2.0},
    {2, 1.12801775},
    {3, 0.00181895291},
    {4, -0.0526134737},
    {5, 0.0504960168},
    {6, -0.0325537792},
    {7, 0.0134578632},
    {8, 0.00140888182},
    {9, -0.00834273601},
    {10, 0.00694127367},
    {11, -0.00262254723},
    {12, 0.000355746352},
    {22, -5.24672938e-9},
    {57, 5.88054639e-23},
};

}  // namespace

double enskog_b2(double eta) {
  return (1.0 - 7.0 * eta / 16.0) / ((1.0 - eta) * (1.0 - eta));
}

double helfand_z(double eta) {
  return 1.0 / ((1.0 - eta) * (1.0 - eta));
}

double helfand_pressure(double number_density, double temperature, double eta) {
  return number_density * temperature * helfand_z(eta);
}

double helfand_pressure_ratio(double density_ratio, double temperature_ratio, double eta1) {
  const double eta2 = eta1 * density_ratio;
  return density_ratio * temperature_ratio * std::pow((1 - eta1) / (1 - eta2), 2);
}

double helfand_s0(double eta) {
  return std::pow(1.0 - eta, 3) / (1.0 + eta);
}

double henderson_z(double eta) {
  return (1.0 + eta * eta / 8.0) / ((1.0 - eta) * (1.0 - eta));
}

double kolafa_rottner_z(double eta) {
  if (!(eta >= 0.0 && eta <= kDenseEosEtaMax)) return std::numeric_limits<double>::quiet_NaN();
  const double x = eta / (1.0 - eta);
  double z = 0.0;
  for (const Term& t : kKolafaRottner) z += t.c * std::pow(x, t.power);
  return z;
}

double contact_value_from_z(double z, double eta) {
  return (z - 1.0) / (2.0 * eta);
}

double dense_contact_value(double eta) {
  if (eta == 0.0) return 1.0;  // ideal-gas limit of (Z - 1) / (2 eta)
  return contact_value_from_z(kolafa_rottner_z(eta), eta);
}

double sound_speed(double eta, double temperature) {
  const double z = helfand_z(eta);
  return std::sqrt(temperature * z * (1.0 + z + 2.0 * eta / (1.0 - eta)));
}

}  // namespace hardshock::theory
