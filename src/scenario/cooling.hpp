#pragma once
// scenario = "cooling": homogeneous cooling of a granular gas in a periodic box (Haff's law and
// the clustering onset, PHYSICS.md "Haff's law").
//
// Each realization: lattice start, elastic thermalization over run.thermalize (a Simulation
// with ElasticRule), then a second Simulation built from the thermalized disks with the
// configured rule (restitution, tc, activated; elastic gives T = const) that cools over
// run.duration. At the hand-off the peculiar velocities are rescaled so that T1 = 1/2 exactly
// (the elastic run conserves energy and momentum, so the factor differs from 1 by round-off
// only); hence u_rms = 1 at the start of cooling and the time unit is the initial mean free
// time tau1 of this eta, with no further rescaling. Samples at k * sampling.interval (and at
// run.duration): T/T1, the local time t' = int_0^t sqrt(T/T1) dt (trapezoid over the samples;
// local mean free times at constant density), Haff's law at the same t.
//
// Writes DIR/cooling.h5 (ensemble mean and stderr per sample; the per-realization series a merge
// reads back in temperature_per_realization and ensemble_state/) and returns the summary (with
// the per-realization scalars in per_realization):
// temperature_ratio, haff_temperature_ratio, clustering_time (tau1) and clustering_time_local
// (local mean free times; both null when T stays within 5% of the reference), collisions,
// energy_dissipated, wall_seconds, collisions_per_second, ... (see run_cooling).
//
// For collision.model = "activated" the reference is the Maxwellian homogeneous ODE (see
// theory/cooling_reference.hpp); the threshold depletes the fast tail, so a 5% departure there also
// measures non-Maxwellian cooling, not only clustering (compare clustering_time_coarse and
// temperature_coarse, which exclude flow energy). The elastic thermalization should be long
// enough for a Maxwellian (the lattice start's kurtosis relaxes as ~exp(-0.46 t); the default
// run.thermalize = 15 brings it within 0.5% of 2); the summary reports
// thermalized_velocity_kurtosis (2 for a Maxwellian) with its sampling standard error.
//
// Inelastic collapse (constant eps) is detected by a CollapseGuard (observe/cooling_collapse.hpp)
// and ends the run with an InelasticCollapseError (a std::runtime_error): the message of the
// lowest-numbered collapsing realization, the same for any --jobs.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/config.hpp"
#include "scenario/setup.hpp"

namespace hardshock {

nlohmann::json run_cooling(const Config& cfg, const RunOptions& opt, io::OutputDir& dir);
/// A run's late bad-input checks, without running (driver.hpp check_config).
void check_cooling(const Config& cfg);
/// `hardshock merge` of cooling parts (run directories of disjoint realizations of `cfg`).
nlohmann::json merge_cooling(const Config& cfg, const std::vector<std::filesystem::path>& parts,
                             io::OutputDir& dir);

namespace cooling {

/// Relative departure from the reference law that marks the clustering onset (Mitrano et al. 2011).
inline constexpr double kClusteringThreshold = 0.05;

/// t'(t) = int_0^t sqrt(ratio) dt by the trapezoid rule over the samples (t[0] = 0).
std::vector<double> local_time(const std::vector<double>& t, const std::vector<double>& ratio);

/// First time (linearly interpolated between samples) where |ratio/reference - 1| exceeds the
/// threshold; NaN when it never does.
double departure_time(const std::vector<double>& t, const std::vector<double>& ratio,
                      const std::vector<double>& reference,
                      double threshold = kClusteringThreshold);

/// Linear interpolation of y(x) at x0 (x increasing); NaN outside or for NaN x0.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double x0);

/// Sample times: 0, dt, 2 dt, ... <= duration, plus duration itself when it is not on the grid.
std::vector<double> sample_times(double duration, double dt);

}  // namespace cooling
}  // namespace hardshock
