#pragma once
// `hardshock reduce RUNS OUT`: the compact results `hardshock report` judges the paper from,
// cut from the run directories of paper/run_paper.sh, so that the report can be regenerated
// byte for byte from a few MB committed with the code, without rerunning anything.
//
// Every directory under RUNS holding a summary.json, analysis.json, sweep.csv or fields.h5
// (sorted, recursively; checkpoint/ and figures/ skipped) becomes the same relative directory
// under OUT with copies of summary.json, config.toml, analysis.json, sweep.csv and compare.json
// (`hardshock compare --brief` of a hydro run against its MD run; those present) and, if it has
// a fields.h5, a reduced.h5: the datasets of kReducedDatasets (kPointDatasets for
// a sweep point) present in it, [time][strip] arrays cut to the first kReducedStrips strips,
// each with its units attribute, and the root attributes config and realizations. The report
// reads reduced.h5 where fields.h5 is absent. Files are written atomically; the output is a pure
// function of the inputs.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace hardshock::analysis {

/// Strips a reduced set keeps: the piston strip 0 and the strips 1..3 where `hardshock sweep`
/// registers the end state (analysis/end_state.cpp).
inline constexpr std::size_t kReducedStrips = 4;
/// The registration strips [first, end) (analysis/end_state.cpp, measure_end_state).
inline constexpr std::size_t kRegisterFirstStrip = 1, kRegisterEndStrip = 4;

/// The fields.h5 datasets the report reads (those absent in a run are skipped).
inline constexpr const char* kReducedDatasets[] = {
    "piston_frame/time",
    "piston_frame/x",
    "piston_frame/temperature",
    "piston_frame/temperature_stderr",
    "shock/front_position",
    "shock/front_position_stderr",
    "shock/front_position_per_realization",
    "shock/peak_temperature",
    "shock/peak_temperature_stderr",
    "shock/peak_temperature_per_realization",
    "shock/piston_temperature",
    "shock/piston_temperature_stderr",
    "shock/piston_temperature_per_realization",
    "transverse/dominant_wavelength",
    "transverse/dominant_wavelength_per_realization",
    "transverse/zone_width",
    "transverse/zone_width_per_realization",
    // Beyond the paper (paper/BEYOND.md): the growth of the transverse structure, its spectrum,
    // and the vorticity observable's relaxation-zone series (runs that have it).
    "transverse/excess_variance",
    "transverse/excess_variance_stderr",
    "transverse/excess_variance_per_realization",
    "transverse/spectrum",
    "vorticity/time",
    "vorticity/series/front",
    "vorticity/series/front_stderr",
    "vorticity/series/enstrophy",
    "vorticity/series/enstrophy_stderr",
    "vorticity/series/enstrophy_per_realization",
    "vorticity/series/enstrophy_noise",
    "vorticity/series/enstrophy_noise_stderr",
    "vorticity/series/baroclinic_production",
    "vorticity/series/baroclinic_production_stderr",
    "vorticity/series/baroclinic_production_per_realization",
    "upstream_noise/wavelength",
    "upstream_noise/initial",
    "upstream_noise/initial_stderr",
    "upstream_noise/initial_per_realization",
    "upstream_noise/ahead",
    "upstream_noise/ahead_stderr",
    "upstream_noise/ahead_per_realization",
    "upstream_noise/zone",
    "upstream_noise/zone_stderr",
    "upstream_noise/zone_per_realization",
};

/// What a sweep point (a directory beside a sweep.csv) keeps: its end state is in sweep.csv,
/// the report reads only the temperature of the registration strips.
inline constexpr const char* kPointDatasets[] = {"piston_frame/time", "piston_frame/x",
                                                 "piston_frame/temperature"};

struct ReduceSummary {
  std::size_t directories = 0;  ///< run or sweep directories written
  std::size_t reduced_h5 = 0;   ///< reduced.h5 files written
  std::uintmax_t bytes = 0;     ///< total size written
};

/// Throws std::invalid_argument (one line naming the path) if runs is not a directory or out
/// lies inside it, std::runtime_error on I/O failures.
ReduceSummary reduce_runs(const std::filesystem::path& runs, const std::filesystem::path& out);

}  // namespace hardshock::analysis
