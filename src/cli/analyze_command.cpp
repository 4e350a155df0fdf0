#include "cli/analyze_command.hpp"

#include <charconv>
#include <cmath>
#include <ostream>
#include <stdexcept>

#include "analysis/shock_analysis.hpp"
#include "cli/usage.hpp"

namespace hardshock {

const char* const kAnalyzeHelp =
    R"(usage: hardshock analyze DIR [--xi X1,X2,...] [--interval DT]

Post-processes a shock run (DIR/fields.h5, from `hardshock run --set scenario=shock`) in the
piston frame (x = distance from the piston face, lambda1; t = time since the piston started, tau1)
and writes DIR/analysis.h5 and DIR/analysis.json (atomically); prints the JSON summary.

  --xi X1,X2,...   particle path origins xi = x(t = 0), lab distance from the initial piston
                   position (lambda1), each in (0, field length]; default 10, 20, ..., 140 up to
                   the distance the shock reaches
  --interval DT    start interval of the C+ (piston face) and C- (shock front) characteristics
                   (tau1), in (0, run duration); default 0.25

analysis.h5:
  characteristics/c_plus/<k>/{t, x}     dx/dt = u - u_p + c, from x = 0 until the shock front
  characteristics/c_minus/<k>/{t, x}    dx/dt = u - u_p - c, from the front until the piston face
  particle_paths/<k>/{t, x, temperature, pressure, pressure_stderr, density, local_time}, attr xi
  relaxation/{xi, tau_r, amplitude, offset, rms_residual, r_squared, peak_time, valid, mean_tau_r,
              mean_tau_r_stderr}   T/T1 = A exp(-t'/tau_R) + b, t' in local mean free times
  pullback/{present, time, depth, min_distance, max_time, ..., *_stderr, per_realization/*}
  repressurization/{xi, present, time, amplitude, min_time, min_pressure}
  instability/{time, excess_variance, ..., late_excess_variance, late_excess_variance_stderr,
               unstable}   unstable = late excess variance > 4 stderr (rule in the attributes)
Every dataset has a `units` attribute. Bad input: one line on stderr, exit code 2.
)";

namespace {

double parse_number(const std::string& raw, const std::string& option) {
  double x = 0.0;
  const auto [end, ec] = std::from_chars(raw.data(), raw.data() + raw.size(), x);
  if (raw.empty() || ec != std::errc() || end != raw.data() + raw.size() || !std::isfinite(x))
    throw UsageError(option + " = " + raw + " is not a number");
  return x;
}

}  // namespace

int analyze_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  analysis::AnalysisOptions opt;
  std::string dir;
  try {
    bool have_xi = false, have_interval = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
      std::string a = args[i];
      if (a == "-h" || a == "--help") {
        out << kAnalyzeHelp;
        return 0;
      }
      if (a.rfind("--", 0) == 0) {
        std::string value;
        bool inline_value = false;
        if (const auto eq = a.find('='); eq != std::string::npos) {
          value = a.substr(eq + 1);
          a = a.substr(0, eq);
          inline_value = true;
        }
        if (a != "--xi" && a != "--interval")
          throw UsageError("unknown option " + a + " (allowed: --xi, --interval, --help)");
        if (!inline_value) {
          if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
          value = args[++i];
        }
        if (a == "--xi") {
          if (have_xi) throw UsageError("--xi given twice");
          have_xi = true;
          if (value.empty())
            throw UsageError("--xi needs a comma-separated list of values in (0, field length]");
          std::size_t pos = 0;
          while (pos <= value.size()) {
            const std::size_t comma = std::min(value.find(',', pos), value.size());
            const std::string item = value.substr(pos, comma - pos);
            const double x = parse_number(item, "--xi");
            if (!(x > 0))
              throw UsageError("--xi value " + item +
                               " is out of range (0, field length] (lambda1)");
            opt.xi.push_back(x);
            pos = comma + 1;
          }
        } else {
          if (have_interval) throw UsageError("--interval given twice");
          have_interval = true;
          opt.interval = parse_number(value, "--interval");
          if (!(opt.interval > 0))
            throw UsageError("--interval = " + value + " is out of range (0, run duration) (tau1)");
        }
        continue;
      }
      if (!dir.empty())
        throw UsageError("analyze takes one run directory (got " + dir + " and " + a + ")");
      dir = a;
    }
    if (dir.empty())
      throw UsageError(
          "analyze needs a run directory: hardshock analyze DIR [--xi ...] [--interval DT]");
  } catch (const UsageError& e) {
    err << "hardshock analyze: " << e.what() << "\n";
    return 2;
  }
  try {
    const auto summary = analysis::analyze_run(dir, opt);
    out << summary.dump(2) << "\n";
    return 0;
  } catch (const analysis::InputError& e) {
    err << "hardshock analyze: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "hardshock analyze: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace hardshock
