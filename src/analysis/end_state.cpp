#include "analysis/end_state.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "analysis/reduce.hpp"
#include "io/config.hpp"
#include "io/hdf5.hpp"
#include "io/text_file.hpp"
#include "theory/eos.hpp"
#include "theory/shock.hpp"

namespace hardshock::analysis {
namespace fs = std::filesystem;

nlohmann::json read_summary(const std::string& run_dir) {
  return io::read_json(fs::path(run_dir) / "summary.json");
}

double summary_number(const nlohmann::json& summary, const char* key) {
  const auto it = summary.find(key);
  return it != summary.end() && it->is_number() ? it->get<double>() : NAN;
}

EndStateMeasurement measure_end_state(const std::string& run_dir) {
  const nlohmann::json summary = read_summary(run_dir);
  auto f = io::h5::File::open_read(fs::path(run_dir) / "fields.h5");
  const Config cfg = Config::load((fs::path(run_dir) / "config.toml").string());
  const double ustar = cfg.real("collision.threshold");
  const double ea = 0.5 * ustar * ustar;
  const auto t = f.open_dataset("piston_frame/time").read<double>().data;
  const auto rho = f.open_dataset("piston_frame/density").read<double>();
  const auto rho_se = f.open_dataset("piston_frame/density_stderr").read<double>();
  const auto p = f.open_dataset("piston_frame/pressure").read<double>();
  const auto p_se = f.open_dataset("piston_frame/pressure_stderr").read<double>();
  const auto T = f.open_dataset("piston_frame/temperature").read<double>();
  const std::size_t K = t.size(), S = rho.shape[1];
  // The mean over the registration strips at sample k (finite entries only). For a standard
  // error too: errors of neighbouring strips are correlated, so no 1/sqrt(n) gain.
  auto near_piston = [&](const io::h5::Array<double>& a, std::size_t k) {
    double s = 0, n = 0;
    for (std::size_t i = kRegisterFirstStrip; i < std::min(kRegisterEndStrip, S); ++i)
      if (std::isfinite(a.data[k * S + i])) {
        s += a.data[k * S + i];
        n += 1;
      }
    return n > 0 ? s / n : NAN;
  };
  // Piston temperature over E_A (T = (T/T1) * T1, T1 = 1/2).
  std::vector<double> tp(K);
  for (std::size_t k = 0; k < K; ++k) tp[k] = 0.5 * near_piston(T, k) / ea;
  EndStateMeasurement m;
  std::size_t k_reg = 0;
  for (std::size_t k = 0; k < K; ++k)
    if (std::isfinite(tp[k])) k_reg = k;  // the last sample taken (a halted run ends early)
  bool exceeded = false, found = false;
  for (std::size_t k = 1; k < K; ++k) {
    if (!std::isfinite(tp[k])) continue;
    if (tp[k] > theory::kRelaxedEnergyFraction)
      exceeded = true;
    else if (exceeded) {
      k_reg = k;
      found = true;
      break;
    }
  }
  if (found) {
    m.registration = "isotherm_8pct";
  } else if (!exceeded) {
    m.registration = "elastic_plateau";
  } else {
    m.registration = "not_relaxed";
  }
  m.time = t[k_reg];
  m.temperature_over_activation = tp[k_reg];
  if (m.registration == "elastic_plateau") {
    // The elastic end state: the plateau between piston and front at the end (summary).
    m.density_ratio = summary_number(summary, "post_shock_density_ratio");
    m.density_ratio_stderr = summary_number(summary, "post_shock_density_ratio_stderr");
    const double T2 = summary_number(summary, "post_shock_temperature_ratio");
    m.pressure_ratio =
        theory::helfand_pressure_ratio(m.density_ratio, T2, cfg.real("system.packing_fraction"));
    m.pressure_ratio_stderr =
        m.pressure_ratio *
        std::hypot(m.density_ratio_stderr / m.density_ratio,
                   summary_number(summary, "post_shock_temperature_ratio_stderr") / T2);
  } else {
    m.density_ratio = near_piston(rho, k_reg);
    m.density_ratio_stderr = near_piston(rho_se, k_reg);
    m.pressure_ratio = near_piston(p, k_reg);
    m.pressure_ratio_stderr = near_piston(p_se, k_reg);
  }
  return m;
}

}  // namespace hardshock::analysis
