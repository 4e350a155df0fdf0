#pragma once
// Features of the shock's evolution (paper sec. III.A and IV.C): the pull-back of the lead shock
// towards the piston, the re-pressurization along early particle paths, and the verdict on the
// transverse (multi-dimensional) instability.
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "analysis/xt_field.hpp"
#include "observe/transverse_sampler.hpp"  // peak_mode, add_transverse_spectrum

namespace hardshock::analysis {

// ------------------------------------------------------------------ pull-back

struct Pullback {
  bool present = false;
  double max_time = kNaN, max_distance = kNaN;  ///< the initial maximum of the front distance
  double time = kNaN, min_distance = kNaN;      ///< the following minimum
  double depth = kNaN;                          ///< max_distance - min_distance (lambda1)
  double threshold = kNaN;                      ///< the drop that counted as significant
  bool recovered = false;  ///< the front moved away again by more than threshold after the minimum
};

/// Detector on a front-distance series d(t) (distance of the shock from the piston face).
/// d is smoothed by a centred moving average over `window` samples. Scanning forward, the
/// running maximum of the smoothed curve is the candidate "initial maximum"; the deepest point
/// after it, before the curve climbs above it again, is the candidate minimum. The first
/// candidate whose drop exceeds `threshold` is the pull-back (present = true). If none does,
/// present = false and the fields hold the largest drop found (for diagnostics; 0 at the last
/// maximum when the smoothed curve never falls; NaN only without finite samples). recovered: the
/// smoothed curve rises above the minimum by more than `threshold` before the series ends (if
/// not, the minimum may just be the end of the run).
Pullback detect_pullback(const std::vector<double>& t, const std::vector<double>& d,
                         std::size_t window, double threshold);

/// Noise-based threshold for detect_pullback: max(n_sigma * sigma, rel_floor * max(d_smoothed)),
/// sigma = per-sample noise / sqrt(window), per-sample noise = max(rms of d minus its
/// smoothed curve, median of `d_stderr` (pass empty if unknown)).
double pullback_threshold(const std::vector<double>& d, const std::vector<double>& d_stderr,
                          std::size_t window, double n_sigma = 3.0, double rel_floor = 0.02);

// ------------------------------------------------------------------ stall

/// A least-squares slope with its standard error over n samples or realizations.
struct Slope {
  double v = kNaN, se = kNaN;
  std::size_t n = 0;
  bool ok() const { return std::isfinite(v); }
};

/// Least-squares slope of y(t) over samples [a, b) with finite y, its standard error from the
/// residuals; not ok with fewer than 4 points.
Slope slope_of(std::span<const double> t, std::span<const double> y, std::size_t a, std::size_t b);

inline constexpr double kStallWindow = 1.0;     ///< tau1: length of the speed windows
inline constexpr double kStallStart = 0.5;      ///< tau1: the first window, once the front formed
inline constexpr double kStallFraction = 0.25;  ///< stalled: slower than this x the late speed

/// The front's speed relative to the piston (lambda1/tau1) and the stall detector.
struct FrontSpeeds {
  Slope slowest, late;
  double at = kNaN;            ///< start of the slowest window (tau1)
  std::size_t windows = 0;     ///< windows measured
  double threshold_se = kNaN;  ///< q(windows): the look-elsewhere threshold, in SE
  bool stalled = false;
  bool ok() const { return slowest.ok() && late.ok() && late.v > 0; }
};

/// From the front's distance from the piston d(t) (lambda1), up to the far-wall cut
/// (far_wall.hpp, piston speed up, box length lx): late = the slope over the last third of the
/// samples kept; windows = non-overlapping kStallWindow windows from t = kStallStart; slowest =
/// the one with the smallest slope. A window's error: the spread of the per-realization slopes
/// (sd/sqrt(R)) with >= 3 realizations (per_realization [R][samples]), else the regression's.
/// stalled: slowest < kStallFraction late - q(m) SE, SE combining the slowest window's and a
/// quarter of the late speed's, q(m) = minimum_threshold(m) (statistics.hpp): under a front
/// that never goes below a quarter of its late speed, the minimum of the m windows crosses that
/// line by chance only with the probability of one 2 SE excursion.
FrontSpeeds front_speeds(std::span<const double> t, std::span<const double> d,
                         std::span<const double> per_realization, std::size_t realizations,
                         double up, double lx);

// ------------------------------------------------------------------ re-pressurization

struct Repressurization {
  bool present = false;
  double min_time = kNaN, min_pressure = kNaN;  ///< the post-shock pressure minimum (tau1, p/p1)
  double time = kNaN;       ///< first time p has risen significantly above the minimum (tau1)
  double amplitude = kNaN;  ///< rise from the minimum to the following maximum (p/p1)
};

/// Along a path (t, p, stderr of p), from sample `start` (the shock arrival) on. A change
/// counts when it exceeds both n_sigma combined standard errors and `rel` of the reference
/// value. Phase 1: follow the running maximum (the shock's pressure peak) until p falls
/// significantly below it. Phase 2: follow the running minimum; the first sample where p rises
/// significantly above it is the re-pressurization (time), the minimum so far is
/// (min_time, min_pressure). Phase 3: follow the running maximum again until p falls
/// significantly or the path ends: amplitude = that maximum - min_pressure.
/// NaN stderr counts as 0 (the relative threshold still applies).
Repressurization detect_repressurization(const std::vector<double>& t, const std::vector<double>& p,
                                         const std::vector<double>& p_stderr, std::size_t start,
                                         double n_sigma = 3.0, double rel = 0.05);

// ------------------------------------------------------------------ instability

/// Power |DFT((c - mean)/mean)|^2 / n^2 of a y-profile (n cells over the height) for the modes
/// k = 1..n/2, as the transverse sampler computes it. Empty if mean <= 0 or n < 2.
std::vector<double> transverse_spectrum(std::span<const double> profile);

/// Dominant wavelength Ly / k* of a y-profile over the box height ly (lambda1); NaN if the
/// profile is flat or empty.
double dominant_wavelength(std::span<const double> profile, double ly);

struct InstabilityVerdict {
  double late_excess_variance = kNaN;  ///< mean over the last third of the run
  double late_excess_variance_stderr = kNaN;
  std::string stderr_method;   ///< "realizations" or "batch_means"
  double window_start = kNaN;  ///< first time in the late window (tau1)
  std::size_t window_samples = 0;
  bool unstable = false;
};

/// The rule: late window = samples with t >= t0 + (2/3)(t_end - t0). late = mean of the finite
/// excess variance there. Its standard error: with >= kMinRealizationsForSpread (5)
/// realizations, the spread of the per-realization late means, sd / sqrt(R); otherwise the
/// batch-means estimate over the late samples of the mean (statistics.hpp: they are serially
/// correlated). unstable = late > 4 stderr (stderr
/// finite). per_realization is [R][samples] row-major (may be empty).
InstabilityVerdict instability_verdict(const std::vector<double>& t,
                                       const std::vector<double>& excess_variance,
                                       const std::vector<double>& per_realization,
                                       std::size_t realizations);

/// The excess variance a planar zone of uniform hard-disk fluid still shows, per sample: the
/// variance about a strip's own mean misses one of its cells' degrees of freedom, so a strip
/// of N disks at packing fraction eta has E[excess variance] = -S0(eta) / N
/// (observe/transverse_sampler.hpp, theory::helfand_s0). Here the mean of that over the zone's
/// strips (centre between the piston face and the front, at least half the disks a strip holds
/// at rho1) of the ensemble-mean density field: rho = density (rho/rho1) at x, N = rho
/// disks_at_rho1, eta = eta1 rho. NaN where the zone holds no such strip. The floor scales as
/// 1/Ly: without it, channels of different widths are compared with different offsets.
std::vector<double> excess_variance_floor(const XtField& density, const std::vector<double>& front,
                                          double eta1, double disks_at_rho1);

inline constexpr const char* kInstabilityRule =
    "late = mean of transverse excess variance over the last third of the run (t >= t0 + 2/3 "
    "(t_end - t0)); stderr from the spread of per-realization late means (sd/sqrt(R), R >= 5), "
    "else the batch-means estimate over the late samples (5 contiguous blocks: sd of the block "
    "means/sqrt(5)); unstable = late > 4 stderr";

}  // namespace hardshock::analysis
