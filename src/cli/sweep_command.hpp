#pragma once
// `hardshock sweep`: one shock ensemble per value of a config key, resumable, and the table the
// paper's Hugoniot, Rayleigh-line and D(u_p) figures are drawn from.
#include <iosfwd>
#include <string>
#include <vector>

namespace hardshock {

/// The MD end state of one shock run directory, registered as in the paper: next to the piston
/// at the first time after its temperature peak where T there falls to 8% of E_A = u*^2/2.
/// Where that never happens the end state is the final one, and `registration` says why.
struct EndStateMeasurement {
  std::string registration;  ///< "isotherm_8pct", "elastic_plateau" (T never reached 8% E_A),
                             ///< or "not_relaxed" (still above 8% E_A at the end)
  double time = 0;           ///< registration time (tau1 since the piston started)
  double density_ratio = 0, density_ratio_stderr = 0;    ///< rho2/rho1
  double pressure_ratio = 0, pressure_ratio_stderr = 0;  ///< p2/p1 (Helfand)
  double temperature_over_activation = 0;                ///< T2 / E_A
};

/// Reads DIR/fields.h5 and DIR/summary.json of a finished shock run.
EndStateMeasurement measure_end_state(const std::string& run_dir);

int sweep_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace hardshock
