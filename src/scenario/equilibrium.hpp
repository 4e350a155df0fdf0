#pragma once
// scenario = "equilibrium": a thermalized gas measured over run.duration; kinetic-theory
// checks (collision frequency over the Boltzmann value = g(eta), Z from the collisional virial,
// velocity kurtosis, activated fraction), and the observables of observe.list over the
// measurement phase (by default g(r) and the velocity distribution: observe/registry.cpp).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "scenario/setup.hpp"

namespace hardshock {

/// Runs the ensemble and returns the summary (ensemble means, `_stderr` when > 1 realization),
/// the observables' keys included; writes DIR/observables.h5 (none when observe.list = "none").
nlohmann::json run_equilibrium(const Config& cfg, const RunOptions& opt, io::OutputDir& dir);
/// A run's late bad-input checks, without running (driver.hpp check_config).
void check_equilibrium(const Config& cfg);
/// The same summary without any output file.
nlohmann::json run_equilibrium(const Config& cfg, const RunOptions& opt);
/// `hardshock merge` of equilibrium parts (run directories of disjoint realizations of `cfg`).
nlohmann::json merge_equilibrium(const Config& cfg, const std::vector<std::filesystem::path>& parts,
                                 io::OutputDir& dir);

}  // namespace hardshock
