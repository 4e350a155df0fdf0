#include "cli/merge_command.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "io/provenance.hpp"
#include "io/text_file.hpp"
#include "scenario/scenarios.hpp"

namespace hardshock {
namespace {
namespace fs = std::filesystem;

}  // namespace

int merge_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::vector<std::string> dirs;
  std::string out_dir;
  bool overwrite = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--overwrite") {
      overwrite = true;
      continue;
    }
    if (args[i] == "-h" || args[i] == "--help") {
      out << "usage: hardshock merge DIR... --out DIR [--overwrite]\n\n"
             "Combines partial ensembles of the same config (runs made with --realizations-range,\n"
             "e.g. the tasks of a job array) into the files one run of all their realizations\n"
             "writes, for every scenario: shock fields.h5 and snapshots.h5, equilibrium and\n"
             "cooling observables.h5 and cooling.h5 are identical to the one-run files. An --out\n"
             "holding a finished run is refused (exit 2) unless --overwrite is given.\n";
      return 0;
    }
    if (args[i] == "--out") {
      if (i + 1 >= args.size()) {
        err << "hardshock: option --out needs a value\n";
        return 2;
      }
      out_dir = args[++i];
    } else if (!args[i].empty() && args[i][0] == '-') {
      err << "hardshock: option " << args[i] << " is unknown (see hardshock merge --help)\n";
      return 2;
    } else {
      dirs.push_back(args[i]);
    }
  }
  if (dirs.empty() || out_dir.empty()) {
    err << "hardshock: merge needs at least one run DIR and --out DIR\n";
    return 2;
  }
  if (!overwrite && fs::exists(fs::path(out_dir) / "summary.json")) {
    err << "hardshock: option --out = " << out_dir << " holds a finished run (" << out_dir
        << "/summary.json): allowed --overwrite to replace it, or another --out\n";
    return 2;
  }
  std::string config_text;
  try {
    for (const auto& d : dirs) {
      const std::string c = io::read_text(fs::path(d) / "config.toml");
      if (config_text.empty())
        config_text = c;
      else if (c != config_text) {
        err << "hardshock: merge: " << d << "/config.toml differs from " << dirs.front()
            << "/config.toml: only parts of one ensemble merge\n";
        return 2;
      }
    }
  } catch (const std::exception& e) {
    err << "hardshock: merge: " << e.what() << "\n";
    return 2;
  }
  try {
    const Config cfg = Config::load((fs::path(dirs.front()) / "config.toml").string());
    const ScenarioEntry& scenario = scenario_entry(cfg.string("scenario"));
    const std::vector<fs::path> parts(dirs.begin(), dirs.end());
    io::OutputDir dir(out_dir);
    nlohmann::json summary = scenario.merge(cfg, parts, dir);
    summary["seed"] = cfg.integer("run.seed");
    summary["merged_from"] = dirs;
    summary["provenance"] = io::provenance_json(config_text);
    io::write_text_atomic(dir.file("config.toml"), config_text);
    io::write_text_atomic(dir.file("summary.json"), summary.dump(2) + "\n");
    dir.keep();
    out << summary.dump(2) << "\n";
    return 0;
  } catch (const ConfigError& e) {
    err << "hardshock: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "hardshock: merge: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hardshock
