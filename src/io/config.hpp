#pragma once
// Run configuration: one schema (io/config.cpp, `schema()`) lists every key with its type,
// default, allowed range, unit and meaning. TOML files and `--set KEY=VALUE` overrides are
// checked against it; any violation is a ConfigError whose message is one line naming the
// key, the value and what is allowed. The CLI turns it into exit code 2.
#include <cstdint>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace hardshock {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class KeyType { Integer, Real, String, Bool, RealList };

struct KeySpec {
  std::string name;  ///< dotted, e.g. "system.packing_fraction"
  KeyType type;
  std::string default_value;  ///< TOML literal
  double min = -1e308, max = 1e308;
  bool min_open = false, max_open = false;  ///< exclusive bounds
  std::vector<std::string> choices;         ///< for strings: the allowed values
  std::string unit;                         ///< e.g. "tau1", "lambda1", "u_rms1", "-"
  std::string help;
};

const std::vector<KeySpec>& config_schema();

using ConfigValue = std::variant<std::int64_t, double, std::string, bool, std::vector<double>>;

class Config {
 public:
  /// All defaults.
  Config();
  /// Defaults overlaid with a TOML file (empty path: defaults only).
  static Config load(const std::string& path);
  /// Applies "KEY=VALUE" (VALUE parsed as the key's type; strings may be bare).
  void set(const std::string& assignment);
  /// Cross-key checks (packing, piston into the far wall, ...). Throws ConfigError.
  void validate() const;

  std::int64_t integer(const std::string& key) const;
  double real(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::vector<double>& reals(const std::string& key) const;
  void set_value(const std::string& key, ConfigValue v);

  /// The resolved config as TOML; with comments, each key's meaning, unit and range.
  std::string to_toml(bool with_comments) const;
  /// The resolved config key by key: dotted name -> the TOML literal of its value.
  std::map<std::string, std::string> flat() const;

 private:
  /// Keys not given explicitly take the scenario's defaults (scenario_defaults()).
  void apply_scenario_defaults();

  std::map<std::string, ConfigValue> values_;
  std::set<std::string> given_;  ///< keys set by a file or --set (they win over scenario defaults)
};

/// A scenario's own default for a key (a TOML literal), overriding the schema's default when the
/// user does not give the key: periodic boundaries and a square box for equilibrium and cooling,
/// constant restitution for cooling. The shock scenario uses the schema's defaults.
struct ScenarioDefault {
  std::string scenario, key, value;
};
const std::vector<ScenarioDefault>& scenario_defaults();

/// Describes a key's allowed range, e.g. "(0, 0.75]" or "one of elastic, restitution".
std::string allowed_range(const KeySpec& spec);

/// `file` (a run's config.toml) holds the same run as `cfg`: equal as written, or equal once read
/// with this build's schema (a key added since the run was made is absent from its file and takes
/// its default, which is what the run used; a key removed since makes it unreadable: not the
/// same). What --skip-if-done and a sweep's finished points are judged by.
bool same_resolved_config(const std::filesystem::path& file, const Config& cfg);
const KeySpec* find_key(const std::string& name);

}  // namespace hardshock
