#include "observe/strip_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stats/mean_stderr.hpp"
#include "theory/eos.hpp"

namespace hardshock {

const std::vector<std::string> kStripFieldUnits = {
    "disks",
    "rho/rho1",
    "-",
    "u_rms1",
    "u_rms1",
    "T/T1",
    "p/p1",
    "u_rms1",
    "collisions per strip per sampling interval",
    "u_rms1^2 (unit mass) per strip per sampling interval"};

StripAxes write_strip_axes(io::h5::Group& file, const std::string& group,
                           const std::vector<double>& time, double width, std::size_t strips,
                           const char* x_description) {
  std::vector<double> xs(strips);
  for (std::size_t q = 0; q < strips; ++q) xs[q] = (static_cast<double>(q) + 0.5) * width;
  // In this order (the file's layout, bit for bit): time and its attributes, then x.
  auto t = file.create_dataset<double>(group + "/time", {time.size()}, time);
  t.set_attr("units", "tau1");
  t.make_scale("time");
  auto x = file.create_dataset<double>(group + "/x", {strips}, xs);
  x.set_attr("units", "lambda1");
  x.set_attr("description", x_description);
  x.make_scale("x");
  return {.time = std::move(t), .x = std::move(x)};
}

const std::vector<std::string> kStripFieldNames = {
    "count",    // disks per strip
    "density",  // rho / rho1
    "packing_fraction",
    "velocity_x",            // mean u (u_rms1), lab-frame velocity in both frames
    "velocity_y",            // mean v (u_rms1)
    "temperature",           // T / T1 of the peculiar velocity
    "pressure",              // p / p1, Helfand EOS
    "sound_speed",           // c (u_rms1), PHYSICS.md EOS-derived formula
    "activated_collisions",  // per strip and sampling interval
    "energy_dissipated",     // per strip and sampling interval (unit mass, u_rms1^2)
};

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
enum Field { kCount, kDensity, kEta, kU, kV, kT, kP, kC, kAct, kDiss, kFields };
}  // namespace

StripSampler::StripSampler(double t0, double dt, std::size_t samples, double width, double lx)
    : t0_(t0), dt_(dt), width_(width), lx_(lx) {
  rec_.samples = samples;
  rec_.strips = static_cast<std::size_t>(std::ceil(lx / width));
  const std::size_t n = rec_.samples * rec_.strips;
  for (auto* v : rec_.per_strip_sums()) v->assign(n, 0.0);
  rec_.taken = samples;
  rec_.time.resize(samples);
  for (std::size_t k = 0; k < samples; ++k) rec_.time[k] = dt * static_cast<double>(k);
  rec_.piston_position.assign(samples, 0.0);
}

double StripSampler::next_time() const {
  return next_ < rec_.samples ? t0_ + static_cast<double>(next_) * dt_ : Simulation::kNever;
}

void StripSampler::execute(Simulation& sim) {
  const std::size_t k = next_++;
  const double xp = sim.piston_position();
  rec_.time[k] = sim.time() - t0_;
  rec_.piston_position[k] = xp;
  const std::size_t base = k * rec_.strips;
  const auto last = static_cast<std::int64_t>(rec_.strips) - 1;
  for (const Disk& a : sim.disks()) {
    const double v2 = a.vx * a.vx + a.vy * a.vy;
    auto bin = [&](double x) {
      return static_cast<std::size_t>(
          std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(x / width_)), 0, last));
    };
    const std::size_t s = base + bin(a.x - xp), l = base + bin(a.x);
    rec_.count[s] += 1;
    rec_.sum_vx[s] += a.vx;
    rec_.sum_vy[s] += a.vy;
    rec_.sum_v2[s] += v2;
    rec_.lab_count[l] += 1;
    rec_.lab_sum_vx[l] += a.vx;
    rec_.lab_sum_vy[l] += a.vy;
    rec_.lab_sum_v2[l] += v2;
  }
  // The piston law in absolute time, for binning collisions until the next sample.
  piston_u_ = sim.boundaries().piston_u;
  piston_x_ = xp;
  piston_t_ = sim.time();
}

void StripSampler::on_pair(const PairImpact& im) {
  // Tallied into the interval that ends at the next sample.
  if (next_ >= rec_.samples || next_ == 0) return;
  const double xp = piston_x_ + piston_u_ * (im.time - piston_t_);
  const auto last = static_cast<std::int64_t>(rec_.strips) - 1;
  const auto s = static_cast<std::size_t>(std::clamp<std::int64_t>(
      static_cast<std::int64_t>(std::floor((im.x - xp) / width_)), 0, last));
  const std::size_t i = next_ * rec_.strips + s;
  rec_.activated[i] += im.activated ? 1.0 : 0.0;
  rec_.dissipated[i] += im.dissipated;
}

double peculiar_temperature(double n, double sx, double sy, double s2) {
  return std::max(0.0, (s2 - (sx * sx + sy * sy) / n) / (2.0 * (n - 1)));
}

void strip_values(const StripRecord& r, std::size_t k, const ReferenceState& ref, double w,
                  bool piston_frame, std::size_t field, std::vector<double>& out) {
  out.assign(r.strips, kNaN);
  const double* cnt = (piston_frame ? r.count : r.lab_count).data() + k * r.strips;
  const double* sx = (piston_frame ? r.sum_vx : r.lab_sum_vx).data() + k * r.strips;
  const double* sy = (piston_frame ? r.sum_vy : r.lab_sum_vy).data() + k * r.strips;
  const double* s2 = (piston_frame ? r.sum_v2 : r.lab_sum_v2).data() + k * r.strips;
  const double n_strip = ref.number_density * w * ref.ly;  // disks in a strip at n1
  const double p1 = theory::helfand_pressure(1.0, 1.0, ref.packing_fraction);  // rho1 T1 units
  for (std::size_t s = 0; s < r.strips; ++s) {
    const double n = cnt[s];
    const double rho = n / n_strip;
    const double eta = ref.packing_fraction * rho;
    double v = kNaN;
    switch (field) {
      case kCount:
        v = n;
        break;
      case kDensity:
        v = rho;
        break;
      case kEta:
        v = eta;
        break;
      case kU:
        if (n > 0) v = sx[s] / n;
        break;
      case kV:
        if (n > 0) v = sy[s] / n;
        break;
      case kT:
      case kP:
      case kC:
        if (n >= 2) {
          const double T = peculiar_temperature(n, sx[s], sy[s], s2[s]);
          if (field == kT)
            v = T / ref.temperature;
          else if (field == kP)
            v = theory::helfand_pressure(rho, T / ref.temperature, eta) / p1;
          else
            v = theory::sound_speed(eta, T);
        }
        break;
      case kAct:
        if (piston_frame) v = r.activated[k * r.strips + s];
        break;
      case kDiss:
        if (piston_frame) v = r.dissipated[k * r.strips + s];
        break;
      default:
        break;
    }
    out[s] = v;
  }
}

void StripRecord::truncate(std::size_t n) {
  const std::size_t keep = std::min(n, samples) * strips;
  for (auto* v : per_strip_sums()) {
    if (v->size() <= keep) continue;
    v->resize(keep);
    v->shrink_to_fit();
  }
  taken = std::min(taken, n);
}

StripFields::StripFields(std::size_t samples, std::size_t strips)
    : samples_(samples), strips_(strips) {
  sum_.assign(kFields, {});
  sum2_.assign(kFields, {});
  n_.assign(kFields, {});
}

void StripFields::grow(std::size_t rows) {
  rows = std::min(rows, samples_);
  if (rows <= rows_) return;
  for (std::size_t f = 0; f < kFields; ++f) {
    sum_[f].resize(rows * strips_);
    sum2_[f].resize(rows * strips_);
    n_[f].resize(rows * strips_, 0);
  }
  rows_ = rows;
}

void StripFields::add(const StripRecord& r, const ReferenceState& ref, double w,
                      bool piston_frame) {
  const std::size_t taken = std::min(samples_, r.taken);
  grow(taken);
  std::vector<double> vals;
  for (std::size_t f = 0; f < kFields; ++f) {
    for (std::size_t k = 0; k < taken; ++k) {
      strip_values(r, k, ref, w, piston_frame, f, vals);
      for (std::size_t s = 0; s < strips_; ++s) {
        const double v = vals[s];
        if (std::isnan(v)) continue;
        const std::size_t i = k * strips_ + s;
        sum_[f][i].add(v);
        sum2_[f][i].add(v * v);
        n_[f][i] += 1;
      }
    }
  }
  ++realizations_;
}

void StripFields::merge(const StripFields& o) {
  grow(o.rows_);
  for (std::size_t f = 0; f < kFields; ++f)
    for (std::size_t i = 0; i < o.sum_[f].size(); ++i) {
      sum_[f][i].merge(o.sum_[f][i]);
      sum2_[f][i].merge(o.sum2_[f][i]);
      n_[f][i] += o.n_[f][i];
    }
  realizations_ += o.realizations_;
}

std::vector<double> StripFields::mean(std::size_t f) const {
  std::vector<double> m(samples_ * strips_, kNaN);
  for (std::size_t i = 0; i < n_[f].size(); ++i)
    if (n_[f][i] > 0) m[i] = sum_[f][i].value() / static_cast<double>(n_[f][i]);
  return m;
}

std::vector<double> StripFields::stderr_of(std::size_t f) const {
  std::vector<double> e(samples_ * strips_, kNaN);
  for (std::size_t i = 0; i < n_[f].size(); ++i) {
    const auto n = static_cast<double>(n_[f][i]);
    if (n < 2) continue;
    e[i] = stats::stderr_from_sums(n, sum_[f][i].value(), sum2_[f][i].value());
  }
  return e;
}

StripFields::Raw StripFields::raw(std::size_t f) const {
  // Full size (samples x strips), the rows never reached as empty sums, so files keep their shape.
  const std::size_t full = samples_ * strips_;
  Raw r;
  r.sum_hi.assign(full, 0);
  r.sum_lo.assign(full, 0);
  r.sum2_hi.assign(full, 0);
  r.sum2_lo.assign(full, 0);
  r.n.assign(full, 0);
  for (std::size_t i = 0; i < n_[f].size(); ++i) {
    r.sum_hi[i] = sum_[f][i].high();
    r.sum_lo[i] = sum_[f][i].low();
    r.sum2_hi[i] = sum2_[f][i].high();
    r.sum2_lo[i] = sum2_[f][i].low();
    r.n[i] = n_[f][i];
  }
  return r;
}

void StripFields::set_raw(std::size_t f, const Raw& r) {
  grow(samples_);
  for (std::size_t i = 0; i < n_[f].size(); ++i) {
    sum_[f][i] = ExactSum::from_parts(r.sum_hi[i], r.sum_lo[i]);
    sum2_[f][i] = ExactSum::from_parts(r.sum2_hi[i], r.sum2_lo[i]);
    n_[f][i] = r.n[i];
  }
}

}  // namespace hardshock
