#include "cli/hydro_command.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "cli/options.hpp"
#include "hydro/compare.hpp"
#include "hydro/piston.hpp"
#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "io/provenance.hpp"
#include "theory/shock.hpp"

namespace hardshock {

const char* const kHydroHelp =
    R"(usage: hardshock hydro [CONFIG.toml] [--set KEY=VALUE]... [--out DIR]

Solves the piston problem of a shock config with the continuum model (docs/HYDRO.md): the same
keys as `hardshock run` (piston.speed, collision.threshold u*, collision.restitution eps,
collision.model, system.packing_fraction eta1, the box from system.n and system.aspect_ratio,
run.piston_displacement x_p, sampling.interval and sampling.strip_width), plus [hydro]:
  hydro.model             euler | navier-stokes
  hydro.cells_per_lambda  finite-volume cells per lambda1
  hydro.cfl               Courant number, (0, 1]
  hydro.limiter           van-leer | minmod | mc | none

options:
  --set KEY=VALUE   override a config key (repeatable)
  --out DIR         output directory (default runs/hydro)
  -h, --help        this text

Writes DIR/config.toml, DIR/summary.json (shock_speed, density_ratio_piston,
piston_kinetic_energy_over_activation, ... as a one-realization MD run, plus the theory end
states) and DIR/fields.h5 in the MD's layout (piston_frame/, lab_frame/, shock/), so
`hardshock analyze DIR` reads it. Units: lengths lambda1, speeds u_rms1, times tau1, T/T1.
Exit codes: 0 success, 1 the solver failed, 2 bad input (one line on stderr, nothing written).
)";

int hydro_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  ConfigArgs config;
  std::string out_dir = "runs/hydro";
  Config cfg;
  hydro::PistonSetup setup;
  bool help = false;
  const int bad = exit_on_bad_usage(err, [&] {
    for (ArgWalk a(args); a.next();) {
      if (a.help()) {
        help = true;
        return 0;
      } else if (a.option("--out")) {
        out_dir = a.value();
      } else if (!config.take(a)) {
        throw a.unknown("hydro");
      }
    }
    cfg = config.load();
    cfg.validate();
    setup = hydro::PistonSetup::from(cfg);
    return 0;
  });
  if (bad != 0) return bad;
  if (help) {
    out << kHydroHelp;
    return 0;
  }
  try {
    const hydro::PistonResult r = hydro::solve_piston(setup);
    io::OutputDir dir(out_dir);
    const std::string toml = cfg.to_toml(false);
    hydro::write_fields(setup, r, toml, dir);
    nlohmann::json j;
    j["scenario"] = "shock";
    j["solver"] = "hardshock hydro";
    j["model"] = cfg.string("hydro.model");
    j["units"] = "lengths lambda1, speeds u_rms1, times tau1, T/T1, rho/rho1";
    j["realizations"] = 1;
    j["piston_speed"] = setup.piston_speed;
    j["duration"] = setup.duration;
    j["lx"] = setup.lx;
    j["cells"] = r.cells;
    j["steps"] = r.steps;
    j["max_rkl2_stages"] = r.max_stages;
    j["wall_seconds"] = r.wall_seconds;
    j.update(hydro::summarize(setup, r));
    const double eta1 = setup.gas.eta1;
    j["theory_elastic_shock_speed"] = theory::elastic_shock(setup.piston_speed, eta1).shock_speed;
    if (setup.gas.ustar > 0)
      j["theory_isothermal_shock_speed"] =
          theory::isothermal_shock(setup.piston_speed, setup.gas.ustar, eta1).shock_speed;
    j["provenance"] = io::provenance_json(toml);
    io::write_text_atomic(dir.file("config.toml"), toml);
    io::write_text_atomic(dir.file("summary.json"), j.dump(2) + "\n");
    dir.keep();
    out << j.dump(2) << "\n";
    return 0;
  } catch (const std::exception& e) {
    err << "hardshock hydro: error: " << e.what() << "\n";
    return 1;
  }
}

const char* const kCompareHelp =
    R"(usage: hardshock compare DIR_A DIR_B [--times T1,T2,...] [--brief] [--out FILE]

Differences of two shock runs of one config, typically an MD run (DIR_A, `hardshock run`) and
the continuum model (DIR_B, `hardshock hydro`), on run A's piston-frame x-t grid (run B
interpolated bilinearly): the lab-frame shock trajectories, the temperature at the piston over
E_A = u*^2/2, the summary scalars side by side (shock_speed, density_ratio_piston, ...), the L1
distance of density, velocity_x, temperature and pressure, and profiles of them at the chosen
times. The common duration ends before either shock front comes within 2 lambda1 of the far
wall (the MD reflects it; the continuum model has no far wall). `measures`: the lab shock
speed over the three thirds of that duration, and over its last third the temperature at the
piston over E_A, the relaxation-zone width and the shock thickness, each with run A's standard
error, and the pull-back, re-pressurization and tau_R of each run's analysis.json (`hardshock
analyze`; null if absent). Writes FILE (default DIR_B/compare.json, atomically) and prints the
scalars.

  --times T1,T2,...  profile times (tau1 since the piston started), within both runs;
                     default 1/4, 1/2 and the end of the common duration
  --brief            leave the series and profiles out of FILE (scalars only)
  --out FILE         output JSON file
Exit codes: 0 success, 2 bad input (one line on stderr, nothing written).
)";

int compare_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::vector<std::string> dirs;
  std::vector<double> times;
  std::string out_file;
  bool series = true;
  try {
    for (ArgWalk a(args); a.next();) {
      if (a.help()) {
        out << kCompareHelp;
        return 0;
      } else if (a.flag("--brief")) {
        series = false;
      } else if (a.option("--out")) {
        out_file = a.value();
      } else if (a.option("--times")) {
        const std::string& v = a.value();
        std::size_t pos = 0;
        while (pos <= v.size()) {
          const std::size_t comma = std::min(v.find(',', pos), v.size());
          const std::string item = v.substr(pos, comma - pos);
          double x = 0;
          const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), x);
          if (item.empty() || ec != std::errc() || end != item.data() + item.size() ||
              !std::isfinite(x))
            throw UsageError("--times value '" + item + "' is not a number (tau1)");
          times.push_back(x);
          pos = comma + 1;
        }
      } else if (a.is_option()) {
        throw a.unknown("compare");
      } else {
        dirs.push_back(a.arg());
      }
    }
    if (dirs.size() != 2)
      throw UsageError("compare needs two run directories: hardshock compare DIR_A DIR_B");
    if (out_file.empty()) out_file = (std::filesystem::path(dirs[1]) / "compare.json").string();
    const nlohmann::ordered_json j = hydro::compare_runs(dirs[0], dirs[1], times, series);
    io::write_text_atomic(out_file, j.dump(1) + "\n");
    nlohmann::ordered_json brief;
    brief["summary"] = j["summary"];
    brief["l1"] = j["l1"];
    if (series) {
      brief["front_max_abs_difference"] = j["shock"]["front_max_abs_difference"];
      brief["piston_temperature_over_activation_rms_difference"] =
          j["piston_temperature_over_activation"]["rms_difference"];
    }
    brief["common_duration"] = j["common_duration"];
    brief["cut_at_far_wall"] = j["cut_at_far_wall"];
    brief["written"] = out_file;
    out << brief.dump(2) << "\n";
    return 0;
  } catch (const UsageError& e) {
    err << "hardshock compare: " << e.what() << "\n";
    return 2;
  } catch (const hydro::CompareError& e) {
    err << "hardshock compare: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hardshock
