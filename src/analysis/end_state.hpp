#pragma once
// The MD end state of a finished shock run, registered next to the piston as in the paper (the
// table `hardshock sweep` writes: the Hugoniot, Rayleigh-line and D(u_p) figures).
#include <nlohmann/json.hpp>
#include <string>

namespace hardshock::analysis {

/// The MD end state of one shock run directory, registered as in the paper: next to the piston
/// (strips kRegisterFirstStrip..kRegisterEndStrip - 1, analysis/reduce.hpp) at the first time
/// after its temperature peak where T there falls to 8% of E_A = u*^2/2. Where that never happens
/// the end state is the final one, and `registration` says why.
struct EndStateMeasurement {
  std::string registration;  ///< "isotherm_8pct", "elastic_plateau" (T never reached 8% E_A),
                             ///< or "not_relaxed" (still above 8% E_A at the end)
  double time = 0;           ///< registration time (tau1 since the piston started)
  double density_ratio = 0, density_ratio_stderr = 0;    ///< rho2/rho1
  double pressure_ratio = 0, pressure_ratio_stderr = 0;  ///< p2/p1 (Helfand)
  double temperature_over_activation = 0;                ///< T2 / E_A
};

/// Reads DIR/fields.h5, DIR/summary.json and DIR/config.toml of a finished shock run. The
/// elastic plateau's pressure ratio is the Helfand EOS's (theory::helfand_pressure_ratio) at the
/// summary's post-shock density and temperature ratios.
EndStateMeasurement measure_end_state(const std::string& run_dir);

/// DIR/summary.json of a finished run.
nlohmann::json read_summary(const std::string& run_dir);
/// A number of a summary; NaN where it is missing or null (JSON has no NaN: dump writes null).
double summary_number(const nlohmann::json& summary, const char* key);

}  // namespace hardshock::analysis
