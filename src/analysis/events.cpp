#include "analysis/events.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "analysis/far_wall.hpp"
#include "analysis/statistics.hpp"
#include "stats/line_fit.hpp"
#include "theory/eos.hpp"

namespace hardshock::analysis {

// ------------------------------------------------------------------ pull-back

Pullback detect_pullback(const std::vector<double>& t, const std::vector<double>& d,
                         std::size_t window, double threshold) {
  const std::vector<double> s = moving_average(d, std::max<std::size_t>(1, window));
  Pullback out, largest;
  largest.depth = -HUGE_VAL;
  double m = kNaN, mn = kNaN;
  std::size_t im = 0, jm = 0;
  // Closes the current candidate; true when it is the pull-back.
  auto close = [&]() {
    if (!std::isfinite(m) || !std::isfinite(mn)) return false;
    const double drop = m - mn;
    if (drop > largest.depth) {
      largest.max_time = t[im];
      largest.max_distance = m;
      largest.time = t[jm];
      largest.min_distance = mn;
      largest.depth = drop;
    }
    return drop > threshold;
  };
  bool found = false;
  for (std::size_t j = 0; j < s.size() && j < t.size(); ++j) {
    if (!std::isfinite(s[j])) continue;
    if (!std::isfinite(m) || s[j] > m) {
      if (close()) {
        found = true;
        break;
      }
      m = s[j];
      im = j;
      mn = kNaN;
    } else if (!std::isfinite(mn) || s[j] < mn) {
      mn = s[j];
      jm = j;
    }
  }
  if (!found) found = close();
  if (found) {
    out.max_time = t[im];
    out.max_distance = m;
    out.time = t[jm];
    out.min_distance = mn;
    out.depth = m - mn;
    out.present = true;
    for (std::size_t j = jm + 1; j < s.size(); ++j)
      if (std::isfinite(s[j]) && s[j] - mn > threshold) {
        out.recovered = true;
        break;
      }
  } else if (largest.depth > -HUGE_VAL) {
    out = largest;
  } else if (std::isfinite(m)) {
    // The smoothed front never fell: the largest drop is 0, at its last maximum (not NaN, which
    // would read as "could not be measured").
    out.max_time = out.time = t[im];
    out.max_distance = out.min_distance = m;
    out.depth = 0.0;
  }
  out.threshold = threshold;
  return out;
}

double pullback_threshold(const std::vector<double>& d, const std::vector<double>& d_stderr,
                          std::size_t window, double n_sigma, double rel_floor) {
  window = std::max<std::size_t>(1, window);
  const std::vector<double> s = moving_average(d, window);
  double ss = 0, n = 0, smax = -HUGE_VAL;
  for (std::size_t k = 0; k < d.size(); ++k) {
    if (!std::isfinite(d[k]) || !std::isfinite(s[k])) continue;
    ss += (d[k] - s[k]) * (d[k] - s[k]);
    n += 1;
    smax = std::max(smax, s[k]);
  }
  double noise = n > 0 ? std::sqrt(ss / n) : 0.0;
  std::vector<double> se;
  for (double v : d_stderr)
    if (std::isfinite(v)) se.push_back(v);
  if (!se.empty()) {
    std::nth_element(se.begin(), se.begin() + static_cast<std::ptrdiff_t>(se.size() / 2), se.end());
    noise = std::max(noise, se[se.size() / 2]);
  }
  const double sigma = noise / std::sqrt(static_cast<double>(window));
  return std::max(n_sigma * sigma, smax > 0 ? rel_floor * smax : 0.0);
}

// ------------------------------------------------------------------ stall

Slope slope_of(std::span<const double> t, std::span<const double> y, std::size_t a, std::size_t b) {
  const stats::LineFit f = stats::fit_line(t, y, a, std::min({b, t.size(), y.size()}));
  if (f.n < 4) return Slope{};
  return Slope{.v = f.slope, .se = f.slope_se, .n = f.n};
}

FrontSpeeds front_speeds(std::span<const double> t, std::span<const double> d,
                         std::span<const double> per, std::size_t R, double up, double lx) {
  FrontSpeeds fs;
  const std::size_t nt = std::min(t.size(), d.size());
  if (nt < 8) return fs;
  const std::size_t end = far_wall_window(t.first(nt), d.first(nt), up, lx).end;
  const double dt = t[1] - t[0];
  if (!(dt > 0) || end < 8) return fs;
  const bool spread = R >= 3 && per.size() >= R * t.size();
  auto slope = [&](std::size_t a, std::size_t b) {
    Slope q = slope_of(t, d, a, b);
    if (!spread || !q.ok()) return q;
    std::vector<double> sl;
    for (std::size_t r = 0; r < R; ++r)
      sl.push_back(slope_of(t, per.subspan(r * t.size(), t.size()), a, b).v);
    q.se = stderr_of(sl);
    q.n = R;
    return q;
  };
  fs.late = slope(2 * end / 3, end);
  const auto w = static_cast<std::size_t>(std::llround(kStallWindow / dt));
  for (auto a = static_cast<std::size_t>(std::llround(kStallStart / dt)); w >= 4 && a + w <= end;
       a += w) {
    const Slope q = slope(a, a + w);
    if (!q.ok()) continue;
    ++fs.windows;
    if (!fs.slowest.ok() || q.v < fs.slowest.v) {
      fs.slowest = q;
      fs.at = t[a];
    }
  }
  if (fs.ok()) {
    fs.threshold_se = minimum_threshold(fs.windows);
    auto se0 = [](const Slope& q) { return std::isfinite(q.se) ? q.se : 0.0; };
    const double se = std::hypot(se0(fs.slowest), kStallFraction * se0(fs.late));
    fs.stalled = fs.slowest.v < kStallFraction * fs.late.v - fs.threshold_se * se;
  }
  return fs;
}

// ------------------------------------------------------------------ re-pressurization

Repressurization detect_repressurization(const std::vector<double>& t, const std::vector<double>& p,
                                         const std::vector<double>& p_stderr, std::size_t start,
                                         double n_sigma, double rel) {
  Repressurization out;
  auto se = [&](std::size_t k) {
    const double v = k < p_stderr.size() ? p_stderr[k] : kNaN;
    return std::isfinite(v) ? v : 0.0;
  };
  auto significant = [&](double change, double ref, std::size_t a, std::size_t b) {
    const double sig = n_sigma * std::sqrt(se(a) * se(a) + se(b) * se(b));
    return change > sig && change > rel * std::abs(ref);
  };
  const std::size_t n = std::min(t.size(), p.size());
  int phase = 1;
  double ext = kNaN;  // running extreme of the current phase
  std::size_t iext = start;
  for (std::size_t k = start; k < n; ++k) {
    const double v = p[k];
    if (!std::isfinite(v)) continue;
    if (!std::isfinite(ext)) {
      ext = v;
      iext = k;
      continue;
    }
    if (phase == 1 || phase == 3) {
      if (v > ext) {
        ext = v;
        iext = k;
      } else if (significant(ext - v, ext, iext, k)) {
        if (phase == 3) break;
        phase = 2;
        ext = v;
        iext = k;
      }
    } else {  // phase 2: running minimum
      if (v < ext) {
        ext = v;
        iext = k;
      } else if (significant(v - ext, ext, iext, k)) {
        out.present = true;
        out.min_time = t[iext];
        out.min_pressure = ext;
        out.time = t[k];
        phase = 3;
        ext = v;
        iext = k;
      }
    }
  }
  if (out.present) out.amplitude = ext - out.min_pressure;
  return out;
}

// ------------------------------------------------------------------ instability

std::vector<double> transverse_spectrum(std::span<const double> c) {
  const std::size_t n = c.size();
  if (n < 2) return {};
  double mean = 0;
  for (double v : c) mean += v;
  if (!(mean > 0)) return {};
  std::vector<double> spec(n / 2, 0.0);
  add_transverse_spectrum(c, spec);
  return spec;
}

double dominant_wavelength(std::span<const double> profile, double ly) {
  const std::vector<double> spec = transverse_spectrum(profile);
  double total = 0;
  for (double v : spec) total += v;
  if (!(total > 1e-300)) return kNaN;  // flat profile: no structure
  const std::size_t k = peak_mode(spec);
  return k > 0 ? ly / static_cast<double>(k) : kNaN;
}

InstabilityVerdict instability_verdict(const std::vector<double>& t, const std::vector<double>& ev,
                                       const std::vector<double>& per, std::size_t R) {
  InstabilityVerdict v;
  const std::size_t n = std::min(t.size(), ev.size());
  if (n == 0) return v;
  const double t0 = t.front(), t1 = t[n - 1];
  v.window_start = t0 + 2.0 / 3.0 * (t1 - t0);
  std::size_t first = n;
  for (std::size_t k = 0; k < n; ++k)
    if (t[k] >= v.window_start - 1e-12 * std::max(1.0, std::abs(t1))) {
      first = k;
      break;
    }
  const std::span<const double> late = std::span<const double>(ev).subspan(first, n - first);
  for (double x : late) v.window_samples += std::isfinite(x) ? 1 : 0;
  if (v.window_samples == 0) return v;
  v.late_excess_variance = mean_of(late);
  // Per-realization late means.
  std::vector<double> means;
  if (R >= kMinRealizationsForSpread && per.size() >= R * t.size()) {
    for (std::size_t r = 0; r < R; ++r) {
      const double m =
          mean_of(std::span<const double>(per).subspan(r * t.size() + first, n - first));
      if (std::isfinite(m)) means.push_back(m);
    }
  }
  if (means.size() >= kMinRealizationsForSpread) {
    v.late_excess_variance_stderr = stderr_of(means);
    v.stderr_method = "realizations";
  } else {
    // Few realizations: the late samples of their mean are serially correlated, so batch means.
    v.late_excess_variance_stderr = batch_means_stderr(late);
    v.stderr_method = "batch_means";
  }
  v.unstable = std::isfinite(v.late_excess_variance_stderr) &&
               v.late_excess_variance > 4.0 * v.late_excess_variance_stderr;
  return v;
}

std::vector<double> excess_variance_floor(const XtField& density, const std::vector<double>& front,
                                          double eta1, double disks_at_rho1) {
  std::vector<double> out(density.nt(), kNaN);
  for (std::size_t i = 0; i < density.nt() && i < front.size(); ++i) {
    if (!std::isfinite(front[i])) continue;
    double sum = 0, n = 0;
    for (std::size_t j = 0; j < density.nx() && density.x[j] < front[i]; ++j) {
      const double rho = density.at(i, j);
      if (!(rho >= 0.5) || !(eta1 * rho < 0.9)) continue;
      sum += -theory::helfand_s0(eta1 * rho) / (rho * disks_at_rho1);
      n += 1;
    }
    if (n > 0) out[i] = sum / n;
  }
  return out;
}

}  // namespace hardshock::analysis
