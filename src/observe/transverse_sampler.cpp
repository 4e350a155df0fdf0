#include "observe/transverse_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "observe/shock_front.hpp"
#include "theory/eos.hpp"

namespace hardshock {

namespace {
double mean_of(std::span<const double> c) {
  double mean = 0;
  for (double v : c) mean += v;
  return mean / static_cast<double>(c.size());
}
}  // namespace

double transverse_excess_variance(std::span<const double> c, double eta_per_disk) {
  const double mean = mean_of(c);
  if (mean < 1.0) return std::numeric_limits<double>::quiet_NaN();
  double var = 0;
  for (double v : c) var += (v - mean) * (v - mean);
  var /= static_cast<double>(c.size());
  const double eta = std::min(0.9, mean * eta_per_disk);
  return var / (mean * mean) - theory::helfand_s0(eta) / mean;
}

std::size_t peak_mode(std::span<const double> spectrum) {
  std::size_t best = 0;
  for (std::size_t m = 0; m < spectrum.size(); ++m)
    if (std::isfinite(spectrum[m]) && (best == 0 || spectrum[m] > spectrum[best - 1])) best = m + 1;
  return best;
}

TransverseDft::TransverseDft(std::size_t ny, std::size_t modes) : ny_(ny), modes_(modes) {
  cos_.resize(modes * ny);
  sin_.resize(modes * ny);
  for (std::size_t m = 1; m <= modes; ++m)
    for (std::size_t j = 0; j < ny; ++j) {
      const double ph =
          2.0 * std::numbers::pi * static_cast<double>(m * j) / static_cast<double>(ny);
      cos_[(m - 1) * ny + j] = std::cos(ph);
      sin_[(m - 1) * ny + j] = std::sin(ph);
    }
}

void TransverseDft::add_spectrum(std::span<const double> c, std::span<double> spectrum) const {
  const double mean = mean_of(c);
  for (std::size_t m = 1; m <= modes_; ++m) {
    const double* cs = cos_.data() + (m - 1) * ny_;
    const double* sn = sin_.data() + (m - 1) * ny_;
    double re = 0, im = 0;
    for (std::size_t j = 0; j < ny_; ++j) {
      const double f = (c[j] - mean) / mean;
      re += f * cs[j];
      im += f * sn[j];
    }
    spectrum[m - 1] += (re * re + im * im) / static_cast<double>(ny_ * ny_);
  }
}

void add_transverse_spectrum(std::span<const double> c, std::span<double> spectrum) {
  TransverseDft(c.size(), spectrum.size()).add_spectrum(c, spectrum);
}

TransverseSampler::TransverseSampler(double t0, double dt, std::size_t samples, double w, double h,
                                     double lx, double ly, double up, double min_count,
                                     double eta_per_disk)
    : t0_(t0),
      dt_(dt),
      w_(w),
      ly_(ly),
      up_(up),
      min_count_(min_count),
      eta_per_disk_(eta_per_disk),
      samples_(samples) {
  strips_ = static_cast<std::size_t>(std::ceil(lx / w));
  ny_ = std::max<std::size_t>(2, static_cast<std::size_t>(std::floor(ly / h)));
  rec_.modes = ny_ / 2;
  dft_ = TransverseDft(ny_, rec_.modes);
  rec_.excess_variance.assign(samples, std::numeric_limits<double>::quiet_NaN());
  rec_.dominant_wavelength = rec_.excess_variance;
  rec_.zone_width = rec_.excess_variance;
  rec_.spectrum.assign(samples * rec_.modes, 0.0);
}

double TransverseSampler::next_time() const {
  return next_ < samples_ ? t0_ + static_cast<double>(next_) * dt_ : Simulation::kNever;
}

void TransverseSampler::execute(Simulation& sim) {
  const std::size_t k = next_++;
  const double xp = sim.piston_position();
  cells_.assign(strips_ * ny_, 0.0);
  strip_u_.assign(strips_, 0.0);
  strip_n_.assign(strips_, 0.0);
  const double hy = ly_ / static_cast<double>(ny_);
  for (const Disk& a : sim.disks()) {
    const auto s = std::min<std::size_t>(strips_ - 1,
                                         static_cast<std::size_t>(std::max(0.0, (a.x - xp) / w_)));
    const auto j =
        std::min<std::size_t>(ny_ - 1, static_cast<std::size_t>(std::max(0.0, a.y / hy)));
    cells_[s * ny_ + j] += 1;
    strip_u_[s] += a.vx;
    strip_n_[s] += 1;
  }
  for (std::size_t s = 0; s < strips_; ++s)
    strip_u_[s] =
        strip_n_[s] > 0 ? strip_u_[s] / strip_n_[s] : std::numeric_limits<double>::quiet_NaN();
  const double front = shock_front(strip_u_, strip_n_, up_, w_, min_count_);
  if (!std::isfinite(front)) return;
  rec_.zone_width[k] = front;
  // The zone: whole strips from the piston face to one strip short of the front.
  const auto last = static_cast<std::size_t>(std::max(0.0, std::floor(front / w_) - 1));
  double var_sum = 0;
  std::size_t used = 0;
  double* spec = rec_.spectrum.data() + k * rec_.modes;
  for (std::size_t s = 0; s < last && s < strips_; ++s) {
    const std::span<const double> c(cells_.data() + s * ny_, ny_);
    const double excess = transverse_excess_variance(c, eta_per_disk_);
    if (std::isnan(excess)) continue;
    var_sum += excess;
    dft_.add_spectrum(c, std::span<double>(spec, rec_.modes));
    ++used;
  }
  if (used == 0) return;
  rec_.excess_variance[k] = var_sum / static_cast<double>(used);
  for (std::size_t m = 0; m < rec_.modes; ++m) spec[m] /= static_cast<double>(used);
  rec_.dominant_wavelength[k] =
      ly_ / static_cast<double>(peak_mode(std::span<const double>(spec, rec_.modes)));
}

}  // namespace hardshock
