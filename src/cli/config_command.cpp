#include "cli/config_command.hpp"

#include <ostream>

#include "cli/options.hpp"
#include "io/config.hpp"

namespace hardshock {

namespace {
const char* const kConfigHelp = R"(usage: hardshock config [--scenario NAME]

Prints the complete config as TOML: every key with its meaning, unit and allowed range, at its
default. With --scenario NAME (equilibrium, shock, cooling) the scenario's own defaults apply
(periodic boundaries and a square box for equilibrium and cooling, constant restitution for
cooling); save it and edit it: `hardshock config --scenario cooling > cooling.toml`.
Keys given in a file or with --set always win over a scenario's defaults.
)";
}  // namespace

int config_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return exit_on_bad_usage(err, [&] {
    Config cfg;
    for (ArgWalk a(args); a.next();) {
      if (a.help()) {
        out << kConfigHelp;
        return 0;
      }
      if (!a.option("--scenario"))
        throw UsageError("argument '" + a.arg() + "' is unknown (see hardshock config --help)");
      cfg.set("scenario=" + a.value());
    }
    out << "# hardshock config (scenario " << cfg.string("scenario")
        << "). Units: lengths lambda1, speeds u_rms1, times tau1.\n"
        << cfg.to_toml(true);
    return 0;
  });
}

}  // namespace hardshock
