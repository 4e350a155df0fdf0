#include "cli/batch_command.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "cli/options.hpp"
#include "cli/run_command.hpp"
#include "engine/simulation.hpp"
#include "io/config.hpp"
#include "io/text_file.hpp"
#include "parallel/mpi.hpp"
#include "scenario/checkpoint.hpp"
#include "scenario/scenarios.hpp"
#include "scenario/shock.hpp"
#include "scenario/thermal_cache.hpp"

namespace hardshock {

const char* const kBatchHelp =
    R"(usage: hardshock batch PLAN [--jobs J] [--thermal-cache DIR] [--progress=MODE] [--overwrite]

Makes every run of the plan file PLAN, one run per line:
  CONFIG.toml [--set KEY=VALUE]... --out DIR
(arguments as `hardshock run` takes them, split as a shell splits words: white space between
them, '...' or "..." around one with spaces; '#' starts a comment).
Each run writes DIR as `hardshock run CONFIG --set ... --out DIR` would, byte for byte but for
the wall-clock keys of summary.json, and a finished run of the same resolved config is kept
(as --skip-if-done).

Shared trajectories: shock runs that differ only in where they end and in what they sample
and observe (run.duration, run.piston_displacement, run.stop_front_fraction,
run.realizations, sampling.*, observe.*) make the same trajectory in each realization, so the
batch makes it once for all of them, as long as the longest one, with every run's observers on
it. The paper's grid runs and its sweeps' points at the same piston speed share this way.
The realizations of all the runs share one pool of J threads.

options:
  --jobs J          threads (default 1; the outputs are the same for any J)
  --thermal-cache DIR  as for `hardshock run`: runs of one gas thermalize each realization once
  --progress=MODE   as for `hardshock run` (default auto)
  --overwrite       replace finished runs of another config (without it: exit 2)
  -h, --help        this text

A batch keeps no checkpoints (run.checkpoint_interval must be 0): a killed batch, run again,
keeps the runs it had finished and makes the others from the start. No --check, no MPI ranks.
Exit codes: 0 success, 1 a run failed, 2 bad input (nothing written), 3 a run collapsed (its
directory is not written; the other runs are).
)";

namespace {
namespace fs = std::filesystem;

struct PlanEntry {
  std::size_t line;
  Config cfg;
  fs::path out;
};

/// The prefix of a message about line `line` of plan `path`.
std::string plan_line(const std::string& path, std::size_t line) {
  return "plan " + path + " line " + std::to_string(line) + ": ";
}

/// A plan line's words, as a POSIX shell splits them without expansions: white space separates
/// words, '...' and "..." quote (no escapes inside; quoted parts join the word around them),
/// '#' at the start of a word starts a comment.
std::vector<std::string> split_words(const std::string& line, const std::string& where) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == ' ' || c == '\t' || c == '\r') {
      if (in_word) words.push_back(std::move(word));
      word.clear();
      in_word = false;
    } else if (c == '#' && !in_word) {
      break;
    } else if (c == '\'' || c == '"') {
      const std::size_t close = line.find(c, i + 1);
      if (close == std::string::npos)
        throw UsageError(where + "a quote " + std::string(1, c) +
                         " is not closed: allowed quoted words '...' or \"...\"");
      word += line.substr(i + 1, close - i - 1);
      in_word = true;
      i = close;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(std::move(word));
  return words;
}

std::vector<PlanEntry> read_plan(const std::string& path) {
  const std::optional<std::string> text = io::try_read_text(path);
  if (!text) throw UsageError("plan " + path + " cannot be read: allowed a readable plan file");
  std::vector<PlanEntry> plan;
  std::istringstream in(*text);
  std::string raw;
  for (std::size_t line = 1; std::getline(in, raw); ++line) {
    const std::string where = plan_line(path, line);
    const std::vector<std::string> args = split_words(raw, where);
    if (args.empty()) continue;
    ConfigArgs config;
    std::string out;
    try {
      for (ArgWalk a(args); a.next();) {
        if (a.option("--out"))
          out = a.value();
        else if (!config.take(a))
          throw UsageError("option " + a.arg() +
                           " is unknown: allowed CONFIG.toml, --set KEY=VALUE, --out DIR");
      }
      if (out.empty()) throw UsageError("no --out DIR: allowed one per run");
      Config cfg = config.load();
      cfg.validate();
      if (cfg.real("run.checkpoint_interval") != 0)
        throw ConfigError(
            "config key 'run.checkpoint_interval' = " + cfg.flat().at("run.checkpoint_interval") +
            " is not allowed in a batch: allowed 0 (a batch keeps no checkpoints)");
      scenario_entry(cfg.string("scenario")).check(cfg);  // what the run would reject later
      plan.push_back(PlanEntry{.line = line, .cfg = std::move(cfg), .out = out});
    } catch (const UsageError& e) {
      throw UsageError(where + e.what());
    } catch (const ConfigError& e) {
      throw ConfigError(where + e.what());
    }
  }
  if (plan.empty()) throw UsageError("plan " + path + " holds no runs: allowed one run per line");
  return plan;
}

/// One key per directory however it is spelled (relative, "x/", "./x").
fs::path dir_key(const fs::path& p) {
  fs::path c = fs::weakly_canonical(fs::absolute(p)).lexically_normal();
  if (!c.has_filename() && c.has_parent_path() && c != c.root_path()) c = c.parent_path();
  return c;
}

/// The output directories a batch made: those still empty when it ends (runs it did not finish,
/// on an error) are removed.
class MadeDirs {
 public:
  void make(const fs::path& dir) {
    fs::path missing = dir;
    while (!missing.empty() && !fs::exists(missing)) {
      made_.push_back(missing);
      missing = missing.parent_path();
    }
    fs::create_directories(dir);
  }
  ~MadeDirs() {
    for (const fs::path& d : made_) {  // deepest first
      std::error_code ec;
      if (fs::is_directory(d, ec) && fs::is_empty(d, ec)) fs::remove(d, ec);
    }
  }

 private:
  std::vector<fs::path> made_;
};

}  // namespace

int batch_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string plan_path, thermal_dir, progress = "auto";
  RunOptions opt;
  bool overwrite = false;
  std::optional<ThermalCache> thermal;
  return exit_on_bad_usage(err, [&]() -> int {
    for (ArgWalk a(args); a.next();) {
      if (a.help()) {
        out << kBatchHelp;
        return 0;
      } else if (a.option("--jobs")) {
        opt.jobs = parse_jobs(a.value());
      } else if (a.option("--thermal-cache")) {
        thermal_dir = a.value();
      } else if (a.option("--progress")) {
        progress = a.value();
      } else if (a.flag("--overwrite")) {
        overwrite = true;
      } else if (!a.is_option() && plan_path.empty()) {
        plan_path = a.arg();
      } else {
        throw a.unknown("batch");
      }
    }
    if (plan_path.empty()) throw UsageError("no PLAN given: allowed hardshock batch PLAN");
    if (parallel::size() != 1)
      throw UsageError("hardshock batch runs in one process: allowed 1 MPI rank (use run)");
    opt.progress = parse_progress(progress);
    if (!thermal_dir.empty())
      opt.thermal_cache = &thermal.emplace(check_thermal_cache_dir(thermal_dir));
    const std::vector<PlanEntry> plan = read_plan(plan_path);

    // Every check before any run: duplicates, finished runs, checkpoints.
    std::map<fs::path, std::size_t> outs;
    std::vector<const PlanEntry*> todo;
    for (const PlanEntry& e : plan) {
      const std::string where = plan_line(plan_path, e.line);
      const auto [it, fresh] = outs.emplace(dir_key(e.out), e.line);
      if (!fresh)
        throw UsageError(where + "option --out = " + e.out.string() + " is the --out of line " +
                         std::to_string(it->second) + ": allowed one run per directory");
      if (holds_finished_run(e.out.string(), e.cfg)) continue;  // done
      if (fs::exists(e.out / "summary.json") && !overwrite)
        throw UsageError(where + "option --out = " + e.out.string() +
                         " holds a finished run of another config: allowed --overwrite to "
                         "replace it, or another --out");
      if (fs::exists(Checkpoint::dir_of(e.out.string())))
        throw UsageError(where + "option --out = " + e.out.string() +
                         " holds the checkpoint of an unfinished run: allowed hardshock run "
                         "--resume " +
                         e.out.string() + ", or delete its checkpoint/ to start over");
      todo.push_back(&e);
    }
    for (const PlanEntry& e : plan)
      if (std::find(todo.begin(), todo.end(), &e) == todo.end())
        err << "hardshock batch: " << e.out.string() << " already holds this run; kept\n";

    // Shock runs grouped by trajectory class (in plan order); the others alone.
    std::vector<std::vector<SharedShockRun>> groups;
    std::map<std::string, std::size_t> group_of;
    std::vector<const PlanEntry*> alone;
    for (const PlanEntry* e : todo) {
      if (e->cfg.string("scenario") != "shock") {
        alone.push_back(e);
        continue;
      }
      const auto [it, fresh] = group_of.emplace(shock_trajectory_class(e->cfg), groups.size());
      if (fresh) groups.emplace_back();
      groups[it->second].push_back(SharedShockRun{.cfg = e->cfg, .out = e->out});
    }
    std::int64_t tasks = 0;
    for (const auto& g : groups) {
      std::int64_t n = 0;
      for (const SharedShockRun& r : g) n = std::max(n, r.cfg.integer("run.realizations"));
      tasks += n;
      err << "hardshock batch: " << (g.size() > 1 ? "one trajectory per realization for " : "");
      for (std::size_t m = 0; m < g.size(); ++m) err << (m ? ", " : "") << g[m].out.string();
      err << "\n";
    }
    const bool terminal = opt.progress == ProgressMode::Terminal;
    int rc = 0;
    auto finish = [&](const Config& cfg, io::OutputDir& dir, nlohmann::json summary) {
      if (terminal) std::cerr << "\n";
      complete_run_dir(cfg, 0, cfg.integer("run.realizations"), dir, std::move(summary));
      out << dir.path().string() << "\n";
    };
    // A run alone (another scenario, or a run of a group that collapsed): as `hardshock run`.
    auto run_alone = [&](const Config& cfg, const fs::path& dir_path) {
      ProgressBoard::instance().start(cfg.integer("run.realizations"));
      io::OutputDir dir(dir_path);  // (--overwrite: its files are replaced, as by run)
      try {
        finish(cfg, dir, scenario_entry(cfg.string("scenario")).run(cfg, opt, dir));
      } catch (const Simulation::CollapseError& e) {
        if (terminal) std::cerr << "\n";
        err << "hardshock: " << dir_path.string() << ": " << e.what() << "\n";
        rc = 3;
      }
    };
    // Every output directory exists before the first run (one that cannot be made fails now,
    // not after hours); those left empty by an error are removed.
    MadeDirs made;
    for (const PlanEntry* e : todo) made.make(e->out);
    if (!groups.empty()) {
      ProgressBoard::instance().start(tasks);
      const std::vector<std::size_t> collapsed = run_shock_groups(
          groups, opt, [&](const SharedShockRun& r, io::OutputDir& dir, nlohmann::json s) {
            finish(r.cfg, dir, std::move(s));
          });
      for (std::size_t q : collapsed)
        for (const SharedShockRun& r : groups[q]) run_alone(r.cfg, r.out);
    }
    for (const PlanEntry* e : alone) run_alone(e->cfg, e->out);
    return rc;
  });
}

}  // namespace hardshock
