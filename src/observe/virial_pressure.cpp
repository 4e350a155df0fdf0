#include "observe/virial_pressure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <sstream>
#include <stdexcept>

#include "observe/shock_front.hpp"
#include "observe/strip_sampler.hpp"
#include "stats/mean_stderr.hpp"
#include "theory/eos.hpp"

namespace hardshock {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum Field { kRho, kT, kKin, kColl, kP, kHelfand, kEos, kZ, kFields };
const std::vector<std::string> kFieldNames = {
    "density",  "temperature",      "pressure_kinetic", "pressure_collisional",
    "pressure", "pressure_helfand", "pressure_eos",     "compressibility"};
const char* const kFieldUnits[] = {
    "rho/rho1",
    "u_rms1^2 (T1 = 1/2; unbiased peculiar temperature of the strip)",
    "rho1 u_rms1^2 (N T / A at the frame time)",
    "rho1 u_rms1^2 (sum d |J| / (2 A dt) over the window ending at the frame)",
    "rho1 u_rms1^2 (measured: kinetic + collisional virial)",
    "rho1 u_rms1^2 (Helfand EOS rho T / (1 - eta)^2 of the strip)",
    "rho1 u_rms1^2 (Kolafa-Rottner EOS rho T Z_KR(eta) of the strip; NaN above eta 0.70)",
    "1 (measured p / (rho T))"};

const std::vector<double>& field_of(const VirialProfile& p, int f) {
  switch (f) {
    case kRho:
      return p.density;
    case kT:
      return p.temperature;
    case kKin:
      return p.kinetic;
    case kColl:
      return p.collisional;
    case kP:
      return p.pressure;
    case kHelfand:
      return p.helfand;
    case kEos:
      return p.eos;
    default:
      return p.compressibility;
  }
}

// Mean of a field over strips [from, to) where it is finite, or NaN.
double strip_mean(const std::vector<double>& v, std::size_t from, std::size_t to) {
  const std::size_t end = std::min(to, v.size());
  if (from >= end) return kNaN;
  return stats::mean_stderr(std::span<const double>(v).subspan(from, end - from),
                            stats::NonFinite::kSkip)
      .mean;
}

}  // namespace

void VirialFrameSums::assign(std::size_t strips) {
  for (auto* v : {&count, &sum_vx, &sum_vy, &sum_v2, &virial}) v->assign(strips, 0.0);
}

VirialProfile virial_profile(const VirialStrips& g, const VirialFrameSums& s, double window) {
  VirialProfile p;
  for (auto* v : {&p.density, &p.temperature, &p.kinetic, &p.collisional, &p.pressure, &p.helfand,
                  &p.eos, &p.compressibility})
    v->assign(g.strips, kNaN);
  const double area = g.width * g.ly;
  const double per_strip = g.number_density * area;  // disks in a strip at n1
  for (std::size_t i = 0; i < g.strips; ++i) {
    const double n = s.count[i];
    if (!(n > 0)) continue;
    const double rho = n / per_strip;
    p.density[i] = rho;
    if (n < 2) continue;
    const double T = peculiar_temperature(n, s.sum_vx[i], s.sum_vy[i], s.sum_v2[i]);
    const double eta = g.packing_fraction * rho;
    p.temperature[i] = T;
    p.kinetic[i] = rho * T;
    p.helfand[i] = theory::helfand_pressure(rho, T, eta);
    p.eos[i] = rho * T * theory::kolafa_rottner_z(eta);
    if (window > 0) {
      p.collisional[i] = s.virial[i] / (2.0 * area * window * g.number_density);
      p.pressure[i] = p.kinetic[i] + p.collisional[i];
      p.compressibility[i] = p.pressure[i] / (rho * T);
    }
  }
  return p;
}

const std::vector<std::string>& VirialPressure::field_names() {
  return kFieldNames;
}

VirialPressure::VirialPressure(const ObservableSetup& setup, const Options& o)
    : opt_(o),
      schedule_(FrameSchedule::over(setup.t_start, setup.duration, o.interval)),
      lx_(setup.lx),
      diameter_(setup.diameter),
      periodic_x_(setup.periodic_x),
      realization_(setup.realization) {
  strips_.width = o.strip;
  strips_.ly = setup.ly;
  strips_.strips = strip_count(setup.lx, o.strip);
  strips_.number_density = setup.number_density;
  strips_.packing_fraction = setup.packing_fraction;
  // Every instance samples when a simulation runs it (equilibrium builds its per-realization
  // observables with realization -1); one that never ran holds no frame and adds nothing.
  pending_ = true;
  window_.assign(strips_.strips, 0.0);
}

double VirialPressure::next_time() const {
  return schedule_.next_time(pending_, next_);
}

void VirialPressure::take(const Simulation& sim) {
  VirialFrameSums s;
  s.assign(strips_.strips);
  const double origin = opt_.piston_frame ? sim.piston_position() : 0.0;
  for (const Disk& a : sim.disks()) {
    const double x = a.x - origin;
    if (!(x >= 0)) continue;
    const auto i = static_cast<std::size_t>(x / strips_.width);
    if (i >= strips_.strips) continue;
    s.count[i] += 1;
    s.sum_vx[i] += a.vx;
    s.sum_vy[i] += a.vy;
    s.sum_v2[i] += a.vx * a.vx + a.vy * a.vy;
  }
  if (next_ > 0) s.virial = window_;  // frame 0 closes no window
  std::fill(window_.begin(), window_.end(), 0.0);
  s.piston_work = sim.counters().piston_work;
  anchor_time_ = sim.time();
  anchor_piston_ = opt_.piston_frame ? sim.piston_position() : 0.0;
  taken_.push_back(std::move(s));
  ++next_;
}

void VirialPressure::execute(Simulation& sim) {
  take(sim);
}

void VirialPressure::finish(const Simulation& sim) {
  // The engine runs a system event only strictly before the end: the frame due at the end
  // time itself is taken here.
  if (schedule_.due_by(pending_, next_, sim.time())) take(sim);
}

void VirialPressure::on_pair(const PairImpact& impact) {
  if (!pending_ || next_ == 0 || next_ >= schedule_.count) return;  // outside the frames' windows
  double x = impact.x;
  if (opt_.piston_frame) {
    x -= anchor_piston_ + opt_.piston_speed * (impact.time - anchor_time_);
  } else if (periodic_x_) {
    x -= lx_ * std::floor(x / lx_);  // a contact point across the periodic seam
  }
  if (!(x >= 0)) return;
  const auto i = static_cast<std::size_t>(x / strips_.width);
  if (i < strips_.strips) window_[i] += diameter_ * impact.impulse;
}

VirialProfile VirialPressure::profile(std::size_t k) const {
  return virial_profile(strips_, taken_.at(k), k > 0 ? opt_.interval : 0.0);
}

void VirialPressure::scalars(ObservableScalars& out) const {
  if (taken_.size() < 2) return;
  if (!opt_.piston_frame) {
    // The box: N T and the virial over every window, frames 1 .. last.
    double pv = 0, nt = 0;
    const double area = lx_ * strips_.ly, n1 = strips_.number_density;
    for (std::size_t k = 1; k < taken_.size(); ++k) {
      const VirialFrameSums& s = taken_[k];
      double n = 0, sx = 0, sy = 0, s2 = 0, vir = 0;
      for (std::size_t i = 0; i < strips_.strips; ++i) {
        n += s.count[i];
        sx += s.sum_vx[i];
        sy += s.sum_vy[i];
        s2 += s.sum_v2[i];
        vir += s.virial[i];
      }
      const double nT = n / (area * n1) * peculiar_temperature(n, sx, sy, s2);
      pv += nT + vir / (2.0 * area * opt_.interval * n1);
      nt += nT;
    }
    out["virial_pressure_compressibility"] = pv / nt;
    return;
  }
  const std::size_t last = taken_.size() - 1;
  const VirialProfile p = profile(last);
  const VirialFrameSums& s = taken_[last];
  std::vector<double> u(strips_.strips, kNaN);
  for (std::size_t i = 0; i < strips_.strips; ++i)
    if (s.count[i] > 0) u[i] = s.sum_vx[i] / s.count[i];
  const double w = strips_.width;
  const double front =
      shock_front(u, s.count, opt_.piston_speed, w, 0.5 * strips_.number_density * w * strips_.ly);
  std::size_t from = 0, to = 0;
  if (std::isfinite(front)) {  // the plateau of post_shock_density_ratio (scenario/shock.cpp)
    from = static_cast<std::size_t>(0.4 * front / w);
    for (to = from; (static_cast<double>(to) + 1) * w < 0.8 * front; ++to) {
    }
  }
  out["virial_pressure_plateau"] = strip_mean(p.pressure, from, to);
  out["virial_pressure_plateau_helfand"] = strip_mean(p.helfand, from, to);
  out["virial_pressure_plateau_eos"] = strip_mean(p.eos, from, to);
  out["virial_pressure_piston"] = strip_mean(p.pressure, 1, 3);
  out["virial_pressure_piston_helfand"] = strip_mean(p.helfand, 1, 3);
  out["virial_pressure_piston_eos"] = strip_mean(p.eos, 1, 3);
  out["virial_pressure_piston_eta"] = strips_.packing_fraction * strip_mean(p.density, 1, 3);
  const std::size_t mid = last / 2;
  const double dt = static_cast<double>(last - mid) * opt_.interval;
  out["virial_pressure_piston_mechanical"] =
      mid < last && opt_.piston_speed > 0
          ? (s.piston_work - taken_[mid].piston_work) /
                (opt_.piston_speed * dt * strips_.ly * strips_.number_density)
          : kNaN;
}

void VirialPressure::allocate() {
  if (!sums_.empty()) return;
  sums_.assign(kFields, ExactMoments(schedule_.count * strips_.strips));
}

void VirialPressure::add_record(const VirialPressure& src) {
  allocate();
  if (src.taken_.empty()) return;  // an instance that never sampled
  const std::size_t n = strips_.strips;
  for (std::size_t k = 0; k < src.taken_.size() && k < schedule_.count; ++k) {
    const VirialProfile p = src.profile(k);
    for (int f = 0; f < kFields; ++f) {
      const std::vector<double>& v = field_of(p, f);
      for (std::size_t i = 0; i < n; ++i) sums_[static_cast<std::size_t>(f)].add(k * n + i, v[i]);
    }
  }
  realizations_ += 1;
}

void VirialPressure::absorb() {
  if (!pending_) return;
  add_record(*this);
  pending_ = false;
  taken_.clear();
  taken_.shrink_to_fit();
}

void VirialPressure::merge_same(const VirialPressure& o) {
  if (o.strips_.strips != strips_.strips || o.schedule_.count != schedule_.count)
    throw std::runtime_error("virial_pressure: merging profiles of different shapes");
  absorb();
  allocate();
  if (o.pending_) add_record(o);
  if (!o.sums_.empty())
    for (std::size_t f = 0; f < sums_.size(); ++f) sums_[f].merge(o.sums_[f]);
  realizations_ += o.realizations_;
}

template <class Ar>
void VirialPressure::serialize(Ar& ar) {
  ar(realization_, pending_, next_, anchor_time_, anchor_piston_, window_, taken_, realizations_,
     sums_);
}
template void VirialPressure::serialize(io::OutArchive&);
template void VirialPressure::serialize(io::InArchive&);

void VirialPressure::check_loaded() const {
  for (const auto& s : taken_)
    if (s.count.size() != strips_.strips)
      throw io::ArchiveError("virial_pressure: saved frame of another strip count");
}

void VirialPressure::write(io::h5::Group& group) const {
  VirialPressure total = *this;
  total.absorb();
  total.allocate();
  const io::h5::DatasetOptions z{false, 4, {}};
  const std::size_t F = schedule_.count, S = strips_.strips;
  group.set_attr("description",
                 "pressure measured in strips from the collisional virial (kinetic + "
                 "collisional) beside the EOS pressures of the strip's density and temperature; "
                 "fields per [frame][strip], mean over realizations with _stderr");
  group.set_attr("frame", opt_.piston_frame ? "piston (x measured from the piston face)"
                                            : "lab (x from the box origin)");
  group.set_attr("strip_width", strips_.width);
  group.set_attr("interval", opt_.interval);
  group.set_attr("realizations", static_cast<std::int64_t>(total.realizations_));
  std::vector<double> t(F), x(S);
  for (std::size_t k = 0; k < F; ++k) t[k] = static_cast<double>(k) * opt_.interval;
  for (std::size_t i = 0; i < S; ++i) x[i] = (static_cast<double>(i) + 0.5) * strips_.width;
  group.create_dataset<double>("time", {F}, t)
      .set_attr("units",
                "tau1 since the measurement started (collisional window: the interval "
                "ending at the frame)");
  group.create_dataset<double>("x", {S}, x).set_attr("units", "lambda1 (strip centres)");
  for (int f = 0; f < kFields; ++f) {
    const std::string& name = kFieldNames[static_cast<std::size_t>(f)];
    const ExactMoments& m = total.sums_[static_cast<std::size_t>(f)];
    write_mean_stderr(group, name, {F, S}, m, kFieldUnits[f], z);
    write_raw_moments(group, "ensemble_state/" + name + "/", {F, S}, m, kFieldUnits[f], z,
                      "strip and frame");
  }
}

void VirialPressure::read(const io::h5::Group& group) {
  const auto shape = group.open_dataset("pressure").shape();
  if (shape.size() != 2 || shape[0] != schedule_.count || shape[1] != strips_.strips)
    throw std::runtime_error("virial_pressure: the group's strips differ from the config's");
  pending_ = false;
  taken_.clear();
  sums_.clear();
  for (const std::string& name : kFieldNames) {
    ExactMoments m =
        ExactMoments::from_raw(read_raw_moments(group, "ensemble_state/" + name + "/"));
    if (m.size() != schedule_.count * strips_.strips)
      throw std::runtime_error("virial_pressure: ensemble_state of another shape");
    sums_.push_back(std::move(m));
  }
  realizations_ = group.attr<std::int64_t>("realizations").at(0);
}

void VirialPressure::summarize(nlohmann::json& summary) const {
  summary["virial_pressure_frames"] = schedule_.count;
  summary["virial_pressure_strips"] = strips_.strips;
}

std::unique_ptr<Observable> make_virial_pressure(const Config& cfg, const ObservableSetup& setup) {
  const double own_strip = cfg.real("observe.virial_pressure.strip");
  const double own_interval = cfg.real("observe.virial_pressure.interval");
  const bool shock = cfg.string("scenario") == "shock";
  VirialPressure::Options o{
      .strip = own_strip > 0 ? own_strip : cfg.real("sampling.strip_width"),
      .interval = own_interval > 0 ? own_interval : cfg.real("sampling.interval"),
      .piston_frame = shock,
      .piston_speed = shock ? cfg.real("piston.speed") : 0.0,
  };
  if (o.strip > setup.lx) {
    std::ostringstream m;
    m << "config key '"
      << (own_strip > 0 ? "observe.virial_pressure.strip" : "sampling.strip_width")
      << "' = " << o.strip << ": allowed at most Lx = " << setup.lx
      << " lambda1 for the virial_pressure observable";
    throw ConfigError(m.str());
  }
  return std::make_unique<VirialPressure>(setup, o);
}

}  // namespace hardshock
