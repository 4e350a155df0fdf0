// The end state `hardshock sweep` registers (analysis/end_state.hpp), on synthetic run
// directories with known fields: the isotherm registration (the first sample after the peak
// where the temperature next to the piston falls to 8% of E_A), the elastic plateau (the Helfand
// pressure of the summary's plateau), and the run that never relaxes.
#include "analysis/end_state.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "io/hdf5.hpp"
#include "theory/eos.hpp"

namespace fs = std::filesystem;
using hardshock::analysis::EndStateMeasurement;
using hardshock::analysis::measure_end_state;

namespace {

// u* = 10: E_A = 50, 8% of it T = 4, T/T1 = 8 (T1 = 1/2).
constexpr double kThreshold = 10.0, kEta1 = 0.1;
constexpr std::size_t kSamples = 5, kStrips = 5;

// A run directory whose piston-frame fields are `temperature(k)` (T/T1) and density 1 + k in
// every strip but strip 2, which has no gas (NaN: the mean skips it); pressure 10 (k + 1),
// errors 0.1 (density) and 0.2 (pressure).
fs::path make_run(const std::string& name, const std::vector<double>& temperature) {
  const fs::path dir = fs::temp_directory_path() / ("hardshock_end_state_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "config.toml")
      << "scenario = \"shock\"\n[collision]\nmodel = "
         "\"activated\"\nthreshold = "
      << kThreshold << "\n[system]\npacking_fraction = " << kEta1 << "\n";
  std::ofstream(dir / "summary.json") << R"({"post_shock_density_ratio": 1.5,
    "post_shock_density_ratio_stderr": 0.03, "post_shock_temperature_ratio": 2.0,
    "post_shock_temperature_ratio_stderr": 0.04})";
  std::vector<double> t(kSamples), rho(kSamples * kStrips), rho_se(rho.size()), p(rho.size()),
      p_se(rho.size()), T(rho.size());
  for (std::size_t k = 0; k < kSamples; ++k) {
    t[k] = 0.5 * static_cast<double>(k);
    for (std::size_t i = 0; i < kStrips; ++i) {
      const bool empty = i == 2;
      const std::size_t at = k * kStrips + i;
      rho[at] = empty ? NAN : 1.0 + static_cast<double>(k);
      rho_se[at] = empty ? NAN : 0.1;
      p[at] = empty ? NAN : 10.0 * (1.0 + static_cast<double>(k));
      p_se[at] = empty ? NAN : 0.2;
      T[at] = empty ? NAN : temperature[k];
    }
  }
  auto f = hardshock::io::h5::File::create(dir / "fields.h5");
  f.create_dataset<double>("piston_frame/time", {kSamples}, t);
  for (const auto& [key, v] : {std::pair{"density", &rho},
                               {"density_stderr", &rho_se},
                               {"pressure", &p},
                               {"pressure_stderr", &p_se},
                               {"temperature", &T}})
    f.create_dataset<double>(std::string("piston_frame/") + key, {kSamples, kStrips}, *v);
  f.close();
  return dir;
}

}  // namespace

TEST(EndState, RegistersWhereThePistonTemperatureFallsTo8PercentOfActivation) {
  // Heated above 8% E_A (T/T1 = 20), then down to T/T1 = 6 < 8 at sample 3.
  const fs::path dir = make_run("isotherm", {1, 20, 12, 6, 4});
  const EndStateMeasurement m = measure_end_state(dir.string());
  EXPECT_EQ(m.registration, "isotherm_8pct");
  EXPECT_EQ(m.time, 1.5);
  EXPECT_DOUBLE_EQ(m.temperature_over_activation, 0.5 * 6 / 50);
  // Strips 1 and 3 (strip 2 empty): means, and the errors as they are (no 1/sqrt(n)).
  EXPECT_DOUBLE_EQ(m.density_ratio, 4.0);
  EXPECT_DOUBLE_EQ(m.density_ratio_stderr, 0.1);
  EXPECT_DOUBLE_EQ(m.pressure_ratio, 40.0);
  EXPECT_DOUBLE_EQ(m.pressure_ratio_stderr, 0.2);
  fs::remove_all(dir);
}

TEST(EndState, AWeakShockIsTheElasticPlateauAtTheHelfandPressure) {
  const fs::path dir = make_run("plateau", {1, 2, 2, 2, 2});
  const EndStateMeasurement m = measure_end_state(dir.string());
  EXPECT_EQ(m.registration, "elastic_plateau");
  EXPECT_EQ(m.time, 2.0);  // the last sample
  EXPECT_EQ(m.density_ratio, 1.5);
  EXPECT_EQ(m.density_ratio_stderr, 0.03);
  // p2/p1 = (rho2/rho1)(T2/T1) Z(eta2)/Z(eta1), Z = 1/(1 - eta)^2, eta2 = 1.5 eta1.
  const double z_ratio =
      hardshock::theory::helfand_z(1.5 * kEta1) / hardshock::theory::helfand_z(kEta1);
  EXPECT_NEAR(m.pressure_ratio, 1.5 * 2.0 * z_ratio, 1e-12);
  EXPECT_EQ(m.pressure_ratio, hardshock::theory::helfand_pressure_ratio(1.5, 2.0, kEta1));
  EXPECT_NEAR(m.pressure_ratio_stderr, m.pressure_ratio * std::hypot(0.03 / 1.5, 0.04 / 2.0),
              1e-12);
  fs::remove_all(dir);
}

TEST(EndState, AGasStillHotAtTheEndIsNotRelaxed) {
  const fs::path dir = make_run("hot", {1, 20, 20, 20, 20});
  const EndStateMeasurement m = measure_end_state(dir.string());
  EXPECT_EQ(m.registration, "not_relaxed");
  EXPECT_EQ(m.time, 2.0);
  EXPECT_DOUBLE_EQ(m.density_ratio, 5.0);
  EXPECT_DOUBLE_EQ(m.pressure_ratio, 50.0);
  fs::remove_all(dir);
}
