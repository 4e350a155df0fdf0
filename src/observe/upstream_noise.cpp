#include "observe/upstream_noise.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>

#include "observe/shock_front.hpp"
#include "observe/transverse_sampler.hpp"
#include "stats/mean_stderr.hpp"

namespace hardshock {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Adds b to a entry by entry (a empty: a = b).
void accumulate(std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty()) a.assign(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += b[i];
}

const char* const kNames[] = {"initial", "ahead", "zone"};
const char* const kUnits[] = {
    "1 (S(k): transverse spectrum x disks per strip; 1 for Poisson disks, S0(eta) for a "
    "hard-disk fluid at long wavelengths), the whole gas at the piston start",
    "1 (S(k) as initial) of the gas just ahead of the front, late third of the run",
    "1 (relative power |DFT_y(dc/c)|^2 / ny^2) of the relaxation zone, late third of the run"};

std::vector<double>& member(UpstreamNoise::Spectra& s, int k) {
  return k == 0 ? s.initial : k == 1 ? s.ahead : s.zone;
}
const std::vector<double>& member(const UpstreamNoise::Spectra& s, int k) {
  return k == 0 ? s.initial : k == 1 ? s.ahead : s.zone;
}

}  // namespace

RegionSpectrum region_spectrum(const std::vector<double>& counts, std::size_t ny, std::size_t begin,
                               std::size_t end, double min_count) {
  RegionSpectrum r;
  r.power.assign(ny / 2, 0.0);
  r.structure.assign(ny / 2, 0.0);
  std::vector<double> one(ny / 2);
  const TransverseDft dft(ny, ny / 2);
  double total = 0;
  for (std::size_t s = begin; s < end && (s + 1) * ny <= counts.size(); ++s) {
    const std::span<const double> c(counts.data() + s * ny, ny);
    double n = 0;
    for (double v : c) n += v;
    if (!(n >= min_count) || n <= 0) continue;
    std::fill(one.begin(), one.end(), 0.0);
    dft.add_spectrum(c, one);
    for (std::size_t k = 0; k < one.size(); ++k) {
      r.power[k] += one[k];
      r.structure[k] += n * one[k];
    }
    total += n;
    r.strips += 1;
  }
  if (r.strips == 0) {
    std::fill(r.power.begin(), r.power.end(), kNaN);
    std::fill(r.structure.begin(), r.structure.end(), kNaN);
    return r;
  }
  for (double& v : r.power) v /= static_cast<double>(r.strips);
  for (double& v : r.structure) v /= static_cast<double>(r.strips);
  r.mean_count = total / static_cast<double>(r.strips);
  return r;
}

UpstreamNoise::UpstreamNoise(const ObservableSetup& setup, const Options& o)
    : opt_(o),
      schedule_(FrameSchedule::over(setup.t_start, setup.duration, o.interval)),
      duration_(setup.duration),
      lx_(setup.lx),
      ly_(setup.ly),
      realization_(setup.realization) {
  ny_ = std::max<std::size_t>(2, static_cast<std::size_t>(std::floor(setup.ly / o.cell)));
  strips_ = strip_count(setup.lx, o.strip);
}

double UpstreamNoise::next_time() const {
  return schedule_.next_time(pending_, next_);
}

void UpstreamNoise::take(const std::vector<Disk>& disks, double xp, double t) {
  // Cells of the piston frame (x from the face) and, at the first frame, of the lab frame.
  std::vector<double> counts(strips_ * ny_, 0.0), sum_vx(strips_, 0.0), per_strip(strips_, 0.0);
  const double hy = ly_ / static_cast<double>(ny_);
  for (const Disk& a : disks) {
    const double x = a.x - xp;
    if (!(x >= 0)) continue;
    const auto s = static_cast<std::size_t>(x / opt_.strip);
    if (s >= strips_) continue;
    const auto j = std::min(ny_ - 1, static_cast<std::size_t>(std::max(0.0, a.y / hy)));
    counts[s * ny_ + j] += 1;
    sum_vx[s] += a.vx;
    per_strip[s] += 1;
  }
  const double min_count = 0.5 * opt_.number_density * opt_.strip * ly_;  // half-full strips out
  if (next_ == 0) {
    mine_.initial = region_spectrum(counts, ny_, 0, strips_, min_count).structure;
    return;
  }
  if (t - schedule_.t_start < 2.0 / 3.0 * duration_ - 1e-9) return;  // the late third only
  std::vector<double> u(strips_, kNaN);
  for (std::size_t s = 0; s < strips_; ++s)
    if (per_strip[s] > 0) u[s] = sum_vx[s] / per_strip[s];
  const double front = shock_front(u, per_strip, opt_.piston_speed, opt_.strip, min_count);
  if (!std::isfinite(front)) return;
  const auto zone_end = static_cast<std::size_t>(front / opt_.strip);
  const auto ahead_begin = static_cast<std::size_t>(std::ceil((front + opt_.gap) / opt_.strip));
  const auto ahead_end = static_cast<std::size_t>((front + opt_.gap + opt_.depth) / opt_.strip);
  const RegionSpectrum zone = region_spectrum(counts, ny_, 0, zone_end, 1.0);
  if (zone.strips > 0) {
    accumulate(mine_.zone, zone.power);
    mine_.zone_frames += 1;
  }
  const RegionSpectrum ahead = region_spectrum(counts, ny_, ahead_begin, ahead_end, min_count);
  if (ahead.strips > 0) {
    accumulate(mine_.ahead, ahead.structure);
    mine_.ahead_frames += 1;
  }
}

void UpstreamNoise::execute(Simulation& sim) {
  take(sim.disks(), sim.piston_position(), sim.time());
  ++next_;
}

void UpstreamNoise::finish(const Simulation& sim) {
  if (schedule_.due_by(pending_, next_, sim.time())) {
    take(sim.disks(), sim.piston_position(), sim.time());
    ++next_;
  }
  close();
}

void UpstreamNoise::close() {
  if (!pending_ || next_ == 0) return;
  auto mean = [&](std::vector<double>& v, double n) {
    if (v.empty()) v.assign(modes(), kNaN);
    for (double& x : v) x = n > 0 ? x / n : kNaN;
  };
  mean(mine_.zone, mine_.zone_frames);
  mean(mine_.ahead, mine_.ahead_frames);
  if (mine_.initial.empty()) mine_.initial.assign(modes(), kNaN);
  const auto at = std::lower_bound(index_.begin(), index_.end(), realization_);
  all_.insert(all_.begin() + (at - index_.begin()), mine_);
  index_.insert(at, realization_);
  pending_ = false;
}

namespace {
// Ly / k at the largest finite entry (k = 1-based), NaN if none.
double peak_wavelength(const std::vector<double>& s, double ly) {
  const std::size_t k = peak_mode(s);
  return k > 0 ? ly / static_cast<double>(k) : kNaN;
}
double mean_finite(const std::vector<double>& v) {
  return stats::mean_stderr(v, stats::NonFinite::kSkip).mean;
}
}  // namespace

void UpstreamNoise::scalars(ObservableScalars& out) const {
  const Spectra* s = nullptr;
  for (std::size_t q = 0; q < index_.size(); ++q)
    if (index_[q] == realization_) s = &all_[q];
  if (!s) return;
  out["upstream_noise_initial_s"] = mean_finite(s->initial);
  out["upstream_noise_ahead_s"] = mean_finite(s->ahead);
  out["upstream_noise_zone_peak_wavelength"] = peak_wavelength(s->zone, ly_);
  out["upstream_noise_ahead_peak_wavelength"] = peak_wavelength(s->ahead, ly_);
}

template <class Ar>
void UpstreamNoise::serialize(Ar& ar) {
  ar(realization_, pending_, next_, mine_, index_, all_);
}
template void UpstreamNoise::serialize(io::OutArchive&);
template void UpstreamNoise::serialize(io::InArchive&);

void UpstreamNoise::merge_same(const UpstreamNoise& o) {
  if (o.ny_ != ny_) throw std::runtime_error("upstream_noise: merging spectra of different modes");
  UpstreamNoise src = o;
  src.close();  // a realization whose finish() ran holds its spectra in all_ already
  for (std::size_t q = 0; q < src.index_.size(); ++q) {
    const auto at = std::lower_bound(index_.begin(), index_.end(), src.index_[q]);
    if (at != index_.end() && *at == src.index_[q])
      throw std::runtime_error("upstream_noise: realization " + std::to_string(src.index_[q]) +
                               " merged twice");
    all_.insert(all_.begin() + (at - index_.begin()), src.all_[q]);
    index_.insert(at, src.index_[q]);
  }
}

void UpstreamNoise::write(io::h5::Group& group) const {
  const std::size_t M = modes(), R = index_.size();
  group.set_attr("description",
                 "transverse density spectra of the gas at the piston start (initial), just "
                 "ahead of the front (ahead) and of the relaxation zone (zone), per mode k = "
                 "1..ny/2 (wavelength Ly/k); mean over realizations with _stderr, and every "
                 "realization's spectra");
  group.set_attr("cells_y", static_cast<std::int64_t>(ny_));
  group.set_attr("strip_width", opt_.strip);
  group.set_attr("realizations", static_cast<std::int64_t>(R));
  std::vector<double> wl(M);
  for (std::size_t k = 0; k < M; ++k) wl[k] = ly_ / static_cast<double>(k + 1);
  group.create_dataset<double>("wavelength", {M}, wl).set_attr("units", "lambda1 (Ly/k)");
  group.create_dataset<std::int64_t>("index", {R}, index_)
      .set_attr("units", "1 (realization index, the rows of *_per_realization)");
  for (int q = 0; q < 3; ++q) {
    ExactMoments m(M);
    std::vector<double> flat;
    for (const auto& s : all_) {
      const auto& v = member(s, q);
      for (std::size_t k = 0; k < M; ++k) m.add(k, k < v.size() ? v[k] : kNaN);
      flat.insert(flat.end(), v.begin(), v.end());
      flat.resize(flat.size() + (M - std::min(M, v.size())), kNaN);
    }
    write_mean_stderr(group, kNames[q], {M}, m, kUnits[q]);
    group.create_dataset<double>(std::string(kNames[q]) + "_per_realization", {R, M}, flat)
        .set_attr("units", kUnits[q]);
  }
}

void UpstreamNoise::read(const io::h5::Group& group) {
  const std::size_t M = modes();
  index_ = group.open_dataset("index").read<std::int64_t>().data;
  all_.assign(index_.size(), {});
  for (int q = 0; q < 3; ++q) {
    const auto a =
        group.open_dataset(std::string(kNames[q]) + "_per_realization").read<double>().data;
    if (a.size() != index_.size() * M)
      throw std::runtime_error("upstream_noise: the group's modes differ from the config's");
    for (std::size_t r = 0; r < index_.size(); ++r)
      member(all_[r], q)
          .assign(a.begin() + static_cast<std::ptrdiff_t>(r * M),
                  a.begin() + static_cast<std::ptrdiff_t>((r + 1) * M));
  }
  pending_ = false;
}

void UpstreamNoise::summarize(nlohmann::json& summary) const {
  summary["upstream_noise_modes"] = modes();
}

std::unique_ptr<Observable> make_upstream_noise(const Config& cfg, const ObservableSetup& setup) {
  const double own = cfg.real("observe.upstream_noise.interval");
  UpstreamNoise::Options o{.strip = cfg.real("sampling.strip_width"),
                           .cell = cfg.real("sampling.grid_cell"),
                           .interval = own > 0 ? own : cfg.real("sampling.interval"),
                           .gap = cfg.real("observe.upstream_noise.gap"),
                           .depth = cfg.real("observe.upstream_noise.depth"),
                           .piston_speed = cfg.real("piston.speed"),
                           .number_density = setup.number_density};
  return std::make_unique<UpstreamNoise>(setup, o);
}

}  // namespace hardshock
