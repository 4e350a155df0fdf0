// hardshock: event-driven molecular dynamics of dissipative hard disks and piston-driven shocks.
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cli/analyze_command.hpp"
#include "cli/batch_command.hpp"
#include "cli/config_command.hpp"
#include "cli/export_command.hpp"
#include "cli/hydro_command.hpp"
#include "cli/merge_command.hpp"
#include "cli/reduce_command.hpp"
#include "cli/report_command.hpp"
#include "cli/run_command.hpp"
#include "cli/sweep_command.hpp"
#include "cli/theory_command.hpp"
#include "io/config.hpp"
#include "io/provenance.hpp"
#include "parallel/mpi.hpp"

namespace {
const char* const kHelp = R"(usage: hardshock COMMAND [options]

Event-driven molecular dynamics of 2D hard disks with activated inelastic collisions, and the
piston-driven shock experiment of Sirmas & Radulescu.

commands:
  run [CONFIG.toml] [--set KEY=VALUE]... [--out DIR] [--check] [--jobs J] [--resume DIR]
                       run a scenario (equilibrium, shock, cooling), or continue a checkpointed
                       one; see `hardshock run --help`
  sweep CONFIG --vary KEY=V1,V2,... [--set ...] [--out DIR] [--jobs J]
                       one shock ensemble per value, resumable; table of end states, D and
                       theory (DIR/sweep.csv, DIR/sweep.h5)
  batch PLAN [--jobs J] [--thermal-cache DIR]
                       many runs from a plan file, one per line; shock runs that differ only
                       in where they end and what they observe share their trajectories; see
                       `hardshock batch --help`
  analyze DIR [--xi X1,X2,...] [--interval DT]
                       characteristics, particle paths, relaxation times, pull-back and the
                       instability verdict of a shock run (DIR/analysis.h5, DIR/analysis.json)
  report [ROOT] [--out FILE]
                       check the paper's claims against the outputs of paper/run_paper.sh under
                       ROOT (default runs/paper); Markdown report to FILE (default paper/REPORT.md)
  reduce RUNS OUT      the compact results the report reads, cut from the runs under RUNS
  merge DIR... --out DIR
                       combine partial ensembles (run --realizations-range A:B) into one
  hydro [CONFIG.toml] [--set ...] [--out DIR]
                       the continuum (Euler / Navier-Stokes) model of the piston problem, in
                       the MD's output layout; see `hardshock hydro --help`
  compare DIR_A DIR_B  differences of two shock runs (MD and hydro) on a common x-t grid
  config [--scenario NAME]
                       print the complete config (the scenario's defaults), every key with
                       meaning, unit, range
  theory TOPIC [...]   closed-form theory as JSON (units, eos, shock, activation, haff);
                       see `hardshock theory --help`
  export-xyz SNAPSHOTS.h5 OUT.xyz
                       H5MD particle snapshots to extended XYZ with disk radii (OVITO, ASE)
  export-gsd SNAPSHOTS.h5 OUT.gsd
                       the same to GSD (HOOMD-blue, OVITO, freud; needs python3-gsd)
  --version            print the version, git commit, build type and compiler

Units everywhere: lengths lambda1 (initial mean free path), speeds u_rms1 (initial rms speed),
times tau1 = lambda1/u_rms1, temperatures T = u_rms^2/2 (so T1 = 1/2).
Bad input: one line on stderr naming the key, the value and the allowed range; exit code 2.
)";
}  // namespace

namespace {
int dispatch(const std::vector<std::string>& args);
}

int main(int argc, char** argv) {
  hardshock::parallel::init(&argc, &argv);
  const int rc = dispatch(std::vector<std::string>(argv + 1, argv + argc));
  hardshock::parallel::finalize();
  return rc;
}

namespace {
int dispatch(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
    std::cout << kHelp;
    return args.empty() ? 2 : 0;
  }
  const std::string cmd = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  try {
    if (cmd == "--version") {
      std::cout << hardshock::io::version_line() << "\n";
      return 0;
    }
    // One entry per command: a command that exists is run, nothing falls through.
    using Command = int (*)(const std::vector<std::string>&, std::ostream&, std::ostream&);
    static const std::pair<const char*, Command> kCommands[] = {
        {"run", hardshock::run_command},
        {"analyze", hardshock::analyze_command},
        {"report", hardshock::report_command},
        {"reduce", hardshock::reduce_command},
        {"merge", hardshock::merge_command},
        {"sweep", hardshock::sweep_command},
        {"batch", hardshock::batch_command},
        {"theory", hardshock::theory_command},
        {"hydro", hardshock::hydro_command},
        {"compare", hardshock::compare_command},
        {"config", hardshock::config_command},
        {"export-xyz", hardshock::export_xyz_command},
        {"export-gsd", hardshock::export_gsd_command},
    };
    for (const auto& [name, command] : kCommands)
      if (cmd == name) return command(rest, std::cout, std::cerr);
    std::cerr << "hardshock: command '" << cmd << "' is unknown (see hardshock --help)\n";
    return 2;
  } catch (const hardshock::ConfigError& e) {
    std::cerr << "hardshock: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hardshock: error: " << e.what() << "\n";
    return 1;
  }
}
}  // namespace
