#include "cli/run_command.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "cli/options.hpp"
#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "io/provenance.hpp"
#include "io/text_file.hpp"
#include "parallel/mpi.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/scenarios.hpp"
#include "scenario/setup.hpp"
#include "scenario/thermal_cache.hpp"

namespace hardshock {

const int kExitCollapse = 3;  // documented in kRunHelp and the README

const char* const kRunHelp = R"(usage: hardshock run [CONFIG.toml] [options]

Runs the scenario of the config (TOML; `hardshock config` prints every key with its meaning,
unit and range) and writes DIR/config.toml (the resolved config, seed included) and
DIR/summary.json.

options:
  --set KEY=VALUE   override a config key by its dotted name (repeatable), e.g.
                    --set system.n=1000 --set collision.model=elastic
  --out DIR         output directory (default runs/<scenario>)
  --check           audit for overlapping disks at every sample; a run with problems fails
  --jobs J          run realizations on J threads (default 1; output is the same for any J)
  --realizations-range A:B   run only realizations A..B-1 (for job arrays; merge later)
  --skip-if-done    do nothing if DIR already holds a finished run of the same resolved config
  --overwrite       replace the finished run DIR holds (without it, a run into a directory
                    that holds a finished run is refused: exit 2)
  --progress=MODE   auto (default: a line rewritten in place when stderr is a terminal, else
                    a plain line every 30 s), lines, lines:SECONDS (a plain line that often),
                    or off
  --thermal-cache DIR  keep each realization's thermalized state in DIR and reuse it in runs
                    that differ only after the thermalization (piston speed, duration,
                    sampling, ...): the outputs are byte-identical with or without it
                    (shock runs with regrids; entries are keyed by this binary and the config)
  --resume DIR      continue the stopped or killed run in DIR from its checkpoint (with the
                    config and options it was started with; --jobs may change, and
                    --set run.checkpoint_interval=S the checkpoint cadence)
  -h, --help        this text

Checkpoints: with run.checkpoint_interval = S > 0 the run keeps DIR/checkpoint/ (finished
realizations, and every S wall seconds those in progress), removed when the run completes;
SIGINT or SIGTERM then stop the run cleanly after saving (exit 128 + signal: 130, 143).

Units: lengths lambda1 (initial mean free path), speeds u_rms1, times tau1 = lambda1/u_rms1.
Scenario defaults: equilibrium and cooling bring periodic boundaries and a square box, cooling
constant restitution; keys given in CONFIG or with --set win (`hardshock config --scenario NAME`).
Exit codes: 0 success, 1 the run failed (e.g. the overlap audit), 2 bad input, 3 inelastic
collapse (the gas collapsed at one instant: nothing is written; use collision.model = "tc" or a
larger restitution), 130 / 143 stopped by SIGINT / SIGTERM with a checkpoint (continue with
--resume DIR).
)";

nlohmann::json complete_run_dir(const Config& cfg, std::int64_t first, std::int64_t end,
                                io::OutputDir& dir, nlohmann::json summary) {
  summary["seed"] = cfg.integer("run.seed");
  summary["realizations_range"] = {first, end};
  summary["provenance"] = io::provenance_json(cfg.to_toml(false));
  io::write_text_atomic(dir.file("config.toml"), cfg.to_toml(false));
  io::write_text_atomic(dir.file("summary.json"), summary.dump(2) + "\n");
  dir.keep();
  return summary;
}

ProgressMode parse_progress(const std::string& v) {
  ProgressBoard::instance().set_lines_gap(30.0);
  if (v.rfind("lines:", 0) == 0) {
    try {
      std::size_t pos = 0;
      const double s = std::stod(v.substr(6), &pos);
      if (pos == v.size() - 6 && s >= 0 && s <= 1e6) {
        ProgressBoard::instance().set_lines_gap(s);
        return ProgressMode::Lines;
      }
    } catch (const std::exception&) {
    }
  }
  if (v == "auto") return isatty(STDERR_FILENO) != 0 ? ProgressMode::Terminal : ProgressMode::Lines;
  if (v == "lines") return ProgressMode::Lines;
  if (v == "off") return ProgressMode::Off;
  throw UsageError("option --progress = " + v +
                   " is not allowed: allowed auto, lines, lines:SECONDS (0 to 1e6), off");
}

namespace {

/// A finished run (summary.json) in `dir` is never replaced silently.
void refuse_finished(const std::string& dir, bool overwrite, const char* command) {
  if (overwrite || !std::filesystem::exists(std::filesystem::path(dir) / "summary.json")) return;
  throw UsageError(std::string("option --out = ") + dir + " holds a finished run (" + dir +
                   "/summary.json): allowed --overwrite to replace it" +
                   (std::string(command) == "run" ? ", or --skip-if-done to keep it" : "") +
                   ", or another --out");
}

int execute(const Config& cfg, RunOptions opt, const std::string& out_dir,
            double checkpoint_interval, std::ostream& out, std::ostream& err);
int resume_command(const std::string& resume, const ConfigArgs& given_config,
                   const std::string& out_dir, const std::string& range, bool skip_if_done,
                   RunOptions opt, std::ostream& out, std::ostream& err);
}  // namespace

int run_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  namespace fs = std::filesystem;
  ConfigArgs config;
  std::string out_dir, range, resume, thermal_dir;
  RunOptions opt;
  std::optional<ThermalCache> thermal;
  bool skip_if_done = false, overwrite = false;
  std::string progress = "auto";
  return exit_on_bad_usage(err, [&]() -> int {
    for (ArgWalk a(args); a.next();) {
      if (a.help()) {
        out << kRunHelp;
        return 0;
      } else if (a.option("--out")) {
        out_dir = a.value();
      } else if (a.flag("--skip-if-done")) {
        skip_if_done = true;
      } else if (a.flag("--overwrite")) {
        overwrite = true;
      } else if (a.option("--progress")) {
        progress = a.value();
      } else if (a.flag("--check")) {
        opt.check = true;
      } else if (a.option("--jobs")) {
        opt.jobs = parse_jobs(a.value());
      } else if (a.option("--realizations-range")) {
        range = a.value();
      } else if (a.option("--resume")) {
        resume = a.value();
      } else if (a.option("--thermal-cache")) {
        thermal_dir = a.value();
      } else if (!config.take(a)) {
        throw a.unknown("run");
      }
    }
    opt.progress = parallel::rank() == 0 ? parse_progress(progress) : ProgressMode::Off;
    if (!thermal_dir.empty())
      opt.thermal_cache = &thermal.emplace(check_thermal_cache_dir(thermal_dir));
    if (!resume.empty()) {
      if (overwrite)
        throw UsageError(
            "option --overwrite is not allowed with --resume: the run keeps the options it was "
            "started with");
      return resume_command(resume, config, out_dir, range, skip_if_done, opt, out, err);
    }
    Config cfg = config.load();
    cfg.validate();
    const std::int64_t nreal = cfg.integer("run.realizations");
    opt.first_realization = 0;
    opt.end_realization = nreal;
    if (!range.empty()) {
      const auto colon = range.find(':');
      long long a = -1, b = -1;
      try {
        if (colon == std::string::npos) throw 0;
        std::size_t p1 = 0, p2 = 0;
        a = std::stoll(range.substr(0, colon), &p1);
        b = std::stoll(range.substr(colon + 1), &p2);
        if (p1 != colon || p2 != range.size() - colon - 1) throw 0;
      } catch (...) {
        throw UsageError("option --realizations-range = " + range + " is not A:B");
      }
      if (a < 0 || b <= a || b > nreal)
        throw UsageError("option --realizations-range = " + range +
                         " is out of range: allowed 0 <= A < B <= " + std::to_string(nreal) +
                         " (run.realizations)");
      opt.first_realization = a;
      opt.end_realization = b;
    }
    const std::string& scenario = cfg.string("scenario");
    if (out_dir.empty()) out_dir = "runs/" + scenario;

    if (skip_if_done && holds_finished_run(out_dir, cfg)) {
      err << "hardshock: " << out_dir << " already holds this run; skipped\n";
      return 0;
    }
    refuse_finished(out_dir, overwrite, "run");
    // A fresh run never mixes with the checkpoint of another one.
    const fs::path ckdir = Checkpoint::dir_of(out_dir);
    if (fs::exists(ckdir))
      throw UsageError("option --out = " + out_dir +
                       " holds the checkpoint of an unfinished run (" + ckdir.string() +
                       "): allowed --resume " + out_dir + ", or delete " + ckdir.string() +
                       " to start over");
    const double interval = cfg.real("run.checkpoint_interval");
    if (interval > 0) {
      parallel::barrier();  // every rank has looked for a checkpoint before rank 0 makes one
      if (parallel::rank() == 0) {
        fs::create_directories(ckdir);
        io::write_text_atomic(ckdir / "config.toml", cfg.to_toml(false));
        const nlohmann::json run = {{"first_realization", opt.first_realization},
                                    {"end_realization", opt.end_realization},
                                    {"check", opt.check}};
        io::write_text_atomic(ckdir / "run.json", run.dump(2) + "\n");
      }
      parallel::barrier();
    }
    return execute(cfg, opt, out_dir, interval, out, err);
  });
}

namespace {

int execute(const Config& cfg, RunOptions opt, const std::string& out_dir,
            double checkpoint_interval, std::ostream& out, std::ostream& err) {
  namespace fs = std::filesystem;
  const std::string& scenario = cfg.string("scenario");
  const fs::path ckdir = Checkpoint::dir_of(out_dir);
  std::optional<Checkpoint> ck;
  if (checkpoint_interval > 0) {
    ck.emplace(ckdir, checkpoint_interval, scenario,
               Checkpoint::run_identity(io::try_read_text(ckdir / "config.toml").value_or("")));
    opt.checkpoint = &*ck;
    install_stop_handlers();
  }
  const ScenarioEntry& entry = scenario_entry(scenario);
  const bool terminal = opt.progress == ProgressMode::Terminal;
  ProgressBoard::instance().start(opt.end_realization - opt.first_realization);
  io::OutputDir dir(out_dir);
  nlohmann::json summary;
  try {
    summary = entry.run(cfg, opt, dir);
  } catch (const Simulation::CollapseError& e) {
    if (terminal) std::cerr << "\n";
    // Nothing of this run is kept (the output directory is removed unless it existed before).
    if (parallel::rank() == 0) err << "hardshock: " << e.what() << "\n";
    return kExitCollapse;
  } catch (const StopRequested& e) {
    if (terminal) std::cerr << "\n";
    if (parallel::rank() == 0)
      err << "hardshock: stopped by signal " << e.signal << "; the checkpoint is in "
          << ckdir.string() << ": continue with hardshock run --resume " << out_dir << "\n";
    return 128 + e.signal;
  }
  if (terminal) std::cerr << "\n";
  if (parallel::rank() != 0) {  // rank 0 writes the outputs
    dir.keep();
    return 0;
  }
  const nlohmann::json s =
      complete_run_dir(cfg, opt.first_realization, opt.end_realization, dir, std::move(summary));
  if (ck) fs::remove_all(ckdir);  // the run is complete: nothing left to resume
  const double problems = s.value("overlap_problems", 0.0);
  if (problems > 0) {
    err << "hardshock: the overlap audit found " << problems << " problems (see " << out_dir
        << "/summary.json)\n";
    return 1;
  }
  out << s.dump(2) << "\n";
  return 0;
}

int resume_command(const std::string& resume, const ConfigArgs& given_config,
                   const std::string& out_dir, const std::string& range, bool skip_if_done,
                   RunOptions opt, std::ostream& out, std::ostream& err) {
  namespace fs = std::filesystem;
  const std::string& config_path = given_config.path;
  const std::vector<std::string>& sets = given_config.sets;
  // The CONFIG file and --set must parse whatever else is wrong (their errors come first).
  Config given = given_config.load();
  const char* const kKeeps =
      " is not allowed with --resume: the run keeps the options it was started with";
  if (!range.empty()) throw UsageError(std::string("option --realizations-range") + kKeeps);
  if (skip_if_done) throw UsageError(std::string("option --skip-if-done") + kKeeps);
  if (opt.check) throw UsageError(std::string("option --check") + kKeeps);
  if (!fs::is_directory(resume))
    throw UsageError("option --resume = " + resume +
                     " is not a directory: allowed the output directory of a checkpointed run");
  if (!out_dir.empty() && fs::weakly_canonical(out_dir) != fs::weakly_canonical(resume))
    throw UsageError("option --out = " + out_dir + " is not allowed with --resume = " + resume +
                     ": the outputs go to the resumed directory");
  const fs::path ckdir = Checkpoint::dir_of(resume);
  if (!fs::exists(ckdir / "config.toml") || !fs::exists(ckdir / "run.json")) {
    if (fs::exists(fs::path(resume) / "summary.json"))
      throw UsageError("option --resume = " + resume +
                       ": that run has finished (summary.json, no checkpoint): nothing to resume");
    throw UsageError(
        "option --resume = " + resume + " holds no checkpoint (" +
        (ckdir / "config.toml").string() +
        "): allowed the directory of an unfinished run started with run.checkpoint_interval > 0");
  }
  const Config cfg = Config::load((ckdir / "config.toml").string());
  cfg.validate();
  nlohmann::json run;
  try {
    run = nlohmann::json::parse(io::try_read_text(ckdir / "run.json").value_or(""));
    opt.first_realization = run.at("first_realization").get<std::int64_t>();
    opt.end_realization = run.at("end_realization").get<std::int64_t>();
    opt.check = run.at("check").get<bool>();
  } catch (const nlohmann::json::exception&) {
    throw UsageError("option --resume = " + resume + ": " + (ckdir / "run.json").string() +
                     " is damaged");
  }
  double interval = cfg.real("run.checkpoint_interval");
  if (!config_path.empty() || !sets.empty()) {
    // Only the checkpoint cadence may change: anything else would not continue the same run.
    Config want = config_path.empty() ? cfg : std::move(given);
    if (config_path.empty())
      for (const auto& s : sets) want.set(s);  // (no validate: all but the cadence must equal cfg)
    const auto have = cfg.flat();
    for (const auto& [key, value] : want.flat()) {
      if (key == "run.checkpoint_interval" || have.at(key) == value) continue;
      throw ConfigError("config key '" + key + "' = " + value + " differs from the resumed run's " +
                        have.at(key) +
                        ": allowed with --resume only a change of run.checkpoint_interval");
    }
    interval = want.real("run.checkpoint_interval");
    if (!(interval > 0))
      throw ConfigError(
          "config key 'run.checkpoint_interval' = " + want.flat().at("run.checkpoint_interval") +
          " is out of range with --resume: allowed (0, 1e+09]");
  }
  return execute(cfg, opt, resume, interval, out, err);
}

}  // namespace

}  // namespace hardshock
