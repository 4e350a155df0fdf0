#pragma once
// `hardshock run`: parse options, resolve and validate the config, run the scenario, write
// DIR/config.toml and DIR/summary.json (atomically; nothing is left behind on failure).
#include <cstdint>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "observe/progress.hpp"

namespace hardshock {

int run_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
extern const char* const kRunHelp;

/// Completes the output directory of a finished run (the scenario has written its files to
/// `dir`): config.toml (the resolved config), then summary.json (`summary` with the seed, the
/// realization range [first, end) and the provenance), and keeps `dir`. `hardshock run`,
/// `sweep` and `batch` all finish a run with it; returns the summary written.
nlohmann::json complete_run_dir(const Config& cfg, std::int64_t first, std::int64_t end,
                                io::OutputDir& dir, nlohmann::json summary);
/// The value of --progress (auto, lines, lines:SECONDS, off), else a UsageError.
ProgressMode parse_progress(const std::string& v);

}  // namespace hardshock
