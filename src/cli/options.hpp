#pragma once
// The option parsing the CLI commands share: walking a command's arguments (an option's value as
// "--name VALUE" or "--name=VALUE"), the --jobs value, and the bad-usage exit (a ConfigError or a
// UsageError is one line "hardshock: <what>" on stderr and exit code 2, nothing written).
#include <cstddef>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "cli/usage.hpp"
#include "io/config.hpp"

namespace hardshock {

/// A command's arguments, one at a time:
///   for (ArgWalk a(args); a.next();)
///     if (a.help()) ...; else if (a.option("--out")) out = a.value(); else if ...
class ArgWalk {
 public:
  explicit ArgWalk(const std::vector<std::string>& args) : args_(args) {}
  /// Moves to the next argument; false after the last one.
  bool next() { return ++at_ < args_.size(); }
  const std::string& arg() const { return args_[at_]; }
  bool help() const { return arg() == "-h" || arg() == "--help"; }
  /// Whether the argument is option `name` (a flag, without a value).
  bool flag(std::string_view name) const { return arg() == name; }
  /// Whether the argument is option `name` with a value, "NAME VALUE" (the value is the next
  /// argument, consumed; none: UsageError "option NAME needs a value") or "NAME=VALUE"; value()
  /// is it then.
  bool option(std::string_view name);
  const std::string& value() const { return value_; }
  /// Whether the argument looks like an option (starts with '-') rather than a positional one.
  bool is_option() const { return !arg().empty() && arg()[0] == '-'; }
  /// UsageError "option ARG is unknown (see hardshock COMMAND --help)".
  UsageError unknown(std::string_view command) const;

 private:
  const std::vector<std::string>& args_;
  std::size_t at_ = static_cast<std::size_t>(-1);
  std::string value_;
};

/// A command's config: its one positional argument CONFIG.toml (none: the defaults) and the
/// --set KEY=VALUE overrides, in order.
struct ConfigArgs {
  std::string path;
  std::vector<std::string> sets;
  /// Takes the argument if it is --set or a positional one (a second CONFIG: UsageError).
  bool take(ArgWalk& a);
  /// CONFIG with the overrides applied (not validated).
  Config load() const;
};

/// The value of --jobs: an integer in [1, 1024] (else a UsageError).
unsigned parse_jobs(const std::string& v);
/// The value of --thermal-cache: a directory, or a path where none exists yet (created at the
/// first save); an existing file is a UsageError.
const std::string& check_thermal_cache_dir(const std::string& v);

/// Whether `dir` holds a finished run (summary.json, config.toml) of the resolved config `cfg`
/// (same_resolved_config): what run --skip-if-done, a sweep's points and a batch keep.
bool holds_finished_run(const std::string& dir, const Config& cfg);

/// Runs a command's `body` (returning its exit code); a ConfigError or UsageError it throws is
/// the one-line message "hardshock: <what>" on `err` and exit code 2.
template <class Body>
int exit_on_bad_usage(std::ostream& err, Body&& body) {
  try {
    return body();
  } catch (const ConfigError& e) {
    err << "hardshock: " << e.what() << "\n";
    return 2;
  } catch (const UsageError& e) {
    err << "hardshock: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace hardshock
