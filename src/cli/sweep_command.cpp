#include "cli/sweep_command.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "analysis/end_state.hpp"
#include "cli/options.hpp"
#include "cli/run_command.hpp"
#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "io/hdf5.hpp"
#include "io/provenance.hpp"
#include "parallel/mpi.hpp"
#include "scenario/shock.hpp"
#include "scenario/thermal_cache.hpp"
#include "theory/shock.hpp"

namespace hardshock {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  return out;
}

std::string fmt(double v) {
  if (!std::isfinite(v)) return "nan";
  std::ostringstream o;
  o << std::setprecision(10) << v;
  return o.str();
}
}  // namespace

int sweep_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  ConfigArgs config;
  std::string vary, out_dir;
  unsigned jobs = 1;
  bool overwrite = false;
  std::string thermal_dir;
  std::optional<ThermalCache> thermal;
  return exit_on_bad_usage(err, [&]() -> int {
    for (ArgWalk a(args); a.next();) {
      if (a.help()) {
        out << "usage: hardshock sweep CONFIG.toml --vary KEY=V1,V2,... [--set KEY=VALUE]... "
               "[--out DIR] [--jobs J] [--thermal-cache DIR]\n\n"
               "Runs one shock ensemble per value of KEY into DIR/KEY=V/ (finished points, whose\n"
               "summary.json exists for the same resolved config, are not rerun) and writes\n"
               "DIR/sweep.csv and DIR/sweep.h5: per point the MD end state registered next to the\n"
               "piston where its temperature falls to 8% of E_A = u*^2/2 (column registration "
               "says\n"
               "when that state is not reached), the shock speed D, and the elastic and "
               "isothermal\n"
               "theory beside them. Units: speeds u_rms1, ratios over the initial state.\n"
               "One --vary per sweep. A point directory holding a finished run of another\n"
               "config is not replaced unless --overwrite is given (exit 2).\n"
               "--thermal-cache DIR: the points thermalize each realization once between them\n"
               "(and with other runs given the same DIR); outputs are byte-identical without it.\n";
        return 0;
      } else if (a.option("--vary")) {
        if (!vary.empty())
          throw UsageError("option --vary = '" + a.value() + "' is a second --vary (the first: '" +
                           vary + "'): allowed one varied key per sweep");
        vary = a.value();
      } else if (a.flag("--overwrite")) {
        overwrite = true;
      } else if (a.option("--out")) {
        out_dir = a.value();
      } else if (a.option("--jobs")) {
        jobs = parse_jobs(a.value());
      } else if (a.option("--thermal-cache")) {
        thermal_dir = a.value();
      } else if (!config.take(a)) {
        throw a.unknown("sweep");
      }
    }
    if (!thermal_dir.empty()) thermal.emplace(check_thermal_cache_dir(thermal_dir));
    const auto eq = vary.find('=');
    if (vary.empty() || eq == std::string::npos || eq == 0 || eq + 1 == vary.size())
      throw UsageError("option --vary = '" + vary + "' is not KEY=V1,V2,...");
    const std::string key = vary.substr(0, eq);
    const auto values = split(vary.substr(eq + 1), ',');
    // Resolve and validate every point before running any.
    std::vector<Config> points;
    for (const auto& v : values) {
      Config c = config.load();
      c.set(key + "=" + v);
      c.set("scenario=shock");
      c.validate();
      points.push_back(c);
    }
    if (out_dir.empty()) out_dir = "runs/sweep";
    // A finished point of another config is hours of work: replaced only with --overwrite.
    if (!overwrite)
      for (std::size_t q = 0; q < points.size(); ++q) {
        const fs::path dir = fs::path(out_dir) / (key + "=" + values[q]);
        if (fs::exists(dir / "summary.json") && fs::exists(dir / "config.toml") &&
            !same_resolved_config(dir / "config.toml", points[q]))
          throw UsageError("option --out = " + out_dir +
                           " holds a finished run of another config at " + dir.string() +
                           ": allowed --overwrite to replace it, or another --out");
      }
    fs::create_directories(out_dir);
    // Provenance: the build, and the sweep's base config (CONFIG and --set, before --vary).
    std::string base_toml;
    { base_toml = config.load().to_toml(false); }
    const io::Provenance& prov = io::build_provenance();
    std::ostringstream csv;
    csv << "# hardshock " << prov.version << " commit " << prov.commit << " dirty " << prov.dirty
        << " build_type " << prov.build_type << " compiler " << prov.compiler << " config_hash "
        << io::config_hash(base_toml)
        << " | units: speeds u_rms1, ratios to the initial state, times tau1\n";
    csv << key
        << ",piston_speed,threshold,restitution,up_over_ustar,registration,registration_time,"
           "shock_speed,shock_speed_stderr,density_ratio,density_ratio_stderr,pressure_ratio,"
           "pressure_ratio_stderr,"
           "volume_ratio,piston_kinetic_energy_over_activation,elastic_shock_speed,elastic_density_"
           "ratio,"
           "elastic_pressure_ratio,isothermal_shock_speed,isothermal_density_ratio,isothermal_"
           "pressure_ratio\n";
    std::map<std::string, std::vector<double>> columns;
    for (std::size_t q = 0; q < points.size(); ++q) {
      const Config& c = points[q];
      const fs::path dir = fs::path(out_dir) / (key + "=" + values[q]);
      // Rank 0 decides (all MPI ranks must agree whether to run the point).
      const bool done = parallel::broadcast(holds_finished_run(dir.string(), c)) != 0;
      if (!done) {
        if (parallel::rank() == 0) {
          err << "hardshock sweep: running " << key << " = " << values[q] << "\n";
          fs::remove_all(dir);
        }
        parallel::barrier();
        io::OutputDir od(dir);
        RunOptions opt;
        opt.jobs = jobs;
        if (thermal) opt.thermal_cache = &*thermal;
        nlohmann::json s = run_shock(c, opt, od);
        if (parallel::rank() != 0) {
          od.keep();
          continue;
        }
        complete_run_dir(c, 0, c.integer("run.realizations"), od, std::move(s));
      } else {
        if (parallel::rank() != 0) continue;
        err << "hardshock sweep: " << key << " = " << values[q] << " already done\n";
      }
      const nlohmann::json s = analysis::read_summary(dir.string());
      const analysis::EndStateMeasurement m = analysis::measure_end_state(dir.string());
      const double up = c.real("piston.speed"), us = c.real("collision.threshold");
      const double eta1 = c.real("system.packing_fraction");
      const auto el = theory::elastic_shock(up, eta1);
      theory::ShockState iso{};
      try {
        iso = theory::isothermal_shock(up, us, eta1);
      } catch (const std::exception&) {
        iso.shock_speed = iso.density_ratio = iso.pressure_ratio = NAN;
      }
      const double row[] = {std::stod(values[q]),
                            up,
                            us,
                            c.real("collision.restitution"),
                            us > 0 ? up / us : NAN,
                            0.0,
                            m.time,
                            analysis::summary_number(s, "shock_speed"),
                            analysis::summary_number(s, "shock_speed_stderr"),
                            m.density_ratio,
                            m.density_ratio_stderr,
                            m.pressure_ratio,
                            m.pressure_ratio_stderr,
                            1.0 / m.density_ratio,
                            analysis::summary_number(s, "piston_kinetic_energy_over_activation"),
                            el.shock_speed,
                            el.density_ratio,
                            el.pressure_ratio,
                            iso.shock_speed,
                            iso.density_ratio,
                            iso.pressure_ratio};
      const char* names[] = {"value",
                             "piston_speed",
                             "threshold",
                             "restitution",
                             "up_over_ustar",
                             "registration",
                             "registration_time",
                             "shock_speed",
                             "shock_speed_stderr",
                             "density_ratio",
                             "density_ratio_stderr",
                             "pressure_ratio",
                             "pressure_ratio_stderr",
                             "volume_ratio",
                             "piston_kinetic_energy_over_activation",
                             "elastic_shock_speed",
                             "elastic_density_ratio",
                             "elastic_pressure_ratio",
                             "isothermal_shock_speed",
                             "isothermal_density_ratio",
                             "isothermal_pressure_ratio"};
      for (std::size_t i = 0; i < std::size(row); ++i) {
        if (i) csv << ",";
        if (i == 0)
          csv << values[q];
        else if (i == 5)
          csv << m.registration;
        else
          csv << fmt(row[i]);
        if (i != 5) columns[names[i]].push_back(row[i]);
      }
      csv << "\n";
    }
    if (parallel::rank() != 0) return 0;
    io::write_text_atomic(fs::path(out_dir) / "sweep.csv", csv.str());
    {
      io::AtomicFile af(fs::path(out_dir) / "sweep.h5");
      {
        auto f = io::h5::File::create(af.temp_path());
        f.set_attr("varied_key", key);
        io::set_provenance_attrs(f, base_toml);
        // Units: speeds u_rms1 (piston, threshold, D), times tau1, ratios dimensionless.
        const KeySpec* varied = find_key(key);
        auto unit_of = [&](const std::string& name) -> std::string {
          if (name == "value") return varied && varied->unit != "-" ? varied->unit : "1";
          if (name.find("time") != std::string::npos) return "tau1";
          if (name.find("speed") != std::string::npos || name == "threshold") return "u_rms1";
          return "1";
        };
        for (const auto& [name, col] : columns)
          f.create_dataset<double>(name, {col.size()}, col).set_attr("units", unit_of(name));
        f.close();
      }
      af.commit();
    }
    out << csv.str();
    return 0;
  });
}

}  // namespace hardshock
