#include "observe/vorticity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "observe/shock_front.hpp"
#include "observe/strip_sampler.hpp"
#include "theory/eos.hpp"

namespace hardshock {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Ensemble fields, their units and how each is taken from a frame.
enum Field { kRho, kU, kV, kP, kOmega, kB, kOmega2, kB2, kNoise, kFields };
const std::vector<std::string> kFieldNames = {
    "density",    "velocity_x",        "velocity_y",         "pressure",       "vorticity",
    "baroclinic", "vorticity_squared", "baroclinic_squared", "vorticity_noise"};
const char* const kFieldUnits[] = {"rho/rho1",
                                   "u_rms1 (lab frame)",
                                   "u_rms1 (lab frame)",
                                   "rho1 u_rms1^2 (Helfand EOS of the cell)",
                                   "1/tau1 (omega = dv/dx - du/dy)",
                                   "1/tau1^2 (B = (grad rho x grad p)/rho^2)",
                                   "1/tau1^2 (omega^2)",
                                   "1/tau1^4 (B^2)",
                                   "1/tau1^2 (variance of omega from the cells' sampling noise)"};

double field_value(const VorticityFrame& f, int field, std::size_t c) {
  switch (field) {
    case kRho:
      return f.density[c];
    case kU:
      return f.velocity_x[c];
    case kV:
      return f.velocity_y[c];
    case kP:
      return f.pressure[c];
    case kOmega:
      return f.vorticity[c];
    case kB:
      return f.baroclinic[c];
    case kOmega2:
      return f.vorticity[c] * f.vorticity[c];
    case kB2:
      return f.baroclinic[c] * f.baroclinic[c];
    default:
      return f.vorticity_noise[c];
  }
}

// A finite difference of a cell field and the variance it inherits from independent cell
// noises (`var` per cell, or none).
struct Difference {
  double value = kNaN, variance = kNaN;
};

// d f / d(axis) at cell (i, j): centred where both neighbours hold a value, one-sided where one
// does, NaN where neither does or the cell itself does not.
Difference derivative(const VorticityGrid& g, const std::vector<double>& f,
                      const std::vector<double>* var, std::size_t i, std::size_t j, bool along_x) {
  const std::size_t c = j * g.nx + i;
  Difference d;
  if (std::isnan(f[c])) return d;
  const std::size_t n = along_x ? g.nx : g.ny;
  const std::size_t at = along_x ? i : j;
  const bool wrap = !along_x && g.periodic_y && n >= 3;
  const double h = along_x ? g.hx : g.hy;
  auto cell = [&](std::size_t k) { return along_x ? j * g.nx + k : k * g.nx + i; };
  const bool has_lo = at > 0 || wrap, has_hi = at + 1 < n || wrap;
  const std::size_t lo = cell(at > 0 ? at - 1 : n - 1), hi = cell(at + 1 < n ? at + 1 : 0);
  const bool lo_ok = has_lo && !std::isnan(f[lo]), hi_ok = has_hi && !std::isnan(f[hi]);
  auto v = [&](std::size_t k) { return var ? (*var)[k] : 0.0; };
  if (lo_ok && hi_ok) {
    d.value = (f[hi] - f[lo]) / (2 * h);
    d.variance = (v(hi) + v(lo)) / (4 * h * h);
  } else if (hi_ok) {
    d.value = (f[hi] - f[c]) / h;
    d.variance = (v(hi) + v(c)) / (h * h);
  } else if (lo_ok) {
    d.value = (f[c] - f[lo]) / h;
    d.variance = (v(c) + v(lo)) / (h * h);
  }
  return d;
}

}  // namespace

void VorticityCellSums::assign(std::size_t cells) {
  for (auto* v : {&count, &sum_vx, &sum_vy, &sum_v2}) v->assign(cells, 0.0);
}

void VorticityCellSums::add(const VorticityGrid& g, double x, double y, double vx, double vy) {
  if (!(x < static_cast<double>(g.nx) * g.hx)) return;  // beyond the grid's depth
  const auto i = static_cast<std::size_t>(std::max(0.0, std::floor(x / g.hx)));
  const auto j = std::min(g.ny - 1, static_cast<std::size_t>(std::max(0.0, std::floor(y / g.hy))));
  const std::size_t c = j * g.nx + std::min(i, g.nx - 1);
  count[c] += 1;
  sum_vx[c] += vx;
  sum_vy[c] += vy;
  sum_v2[c] += vx * vx + vy * vy;
}

VorticityFrame vorticity_frame(const VorticityGrid& g, const VorticityCellSums& s, double n1,
                               double eta1) {
  const std::size_t cells = g.cells();
  VorticityFrame f;
  for (auto* v : {&f.density, &f.velocity_x, &f.velocity_y, &f.temperature, &f.pressure,
                  &f.vorticity, &f.baroclinic, &f.vorticity_noise})
    v->assign(cells, kNaN);
  const double per_cell = n1 * g.hx * g.hy;   // disks in a cell at n1
  std::vector<double> mean_var(cells, kNaN);  // variance of a cell's mean velocity component
  for (std::size_t c = 0; c < cells; ++c) {
    const double n = s.count[c];
    if (!(n > 0)) continue;
    const double rho = n / per_cell;
    f.density[c] = rho;
    f.velocity_x[c] = s.sum_vx[c] / n;
    f.velocity_y[c] = s.sum_vy[c] / n;
    if (n < 2) continue;
    const double T = peculiar_temperature(n, s.sum_vx[c], s.sum_vy[c], s.sum_v2[c]);
    f.temperature[c] = T;
    f.pressure[c] = theory::helfand_pressure(rho, T, eta1 * rho);
    mean_var[c] = T / n;  // unit mass: each component of a disk's velocity has variance T
  }
  for (std::size_t j = 0; j < g.ny; ++j)
    for (std::size_t i = 0; i < g.nx; ++i) {
      const std::size_t c = j * g.nx + i;
      const Difference dvdx = derivative(g, f.velocity_y, &mean_var, i, j, true);
      const Difference dudy = derivative(g, f.velocity_x, &mean_var, i, j, false);
      f.vorticity[c] = dvdx.value - dudy.value;
      f.vorticity_noise[c] = dvdx.variance + dudy.variance;
      const Difference rx = derivative(g, f.density, nullptr, i, j, true);
      const Difference ry = derivative(g, f.density, nullptr, i, j, false);
      const Difference px = derivative(g, f.pressure, nullptr, i, j, true);
      const Difference py = derivative(g, f.pressure, nullptr, i, j, false);
      const double rho = f.density[c];
      if (!std::isnan(f.pressure[c]))
        f.baroclinic[c] = (rx.value * py.value - ry.value * px.value) / (rho * rho);
    }
  return f;
}

VorticityZone vorticity_zone(const VorticityGrid& g, const VorticityCellSums& s,
                             const VorticityFrame& f, double up, double n1) {
  // The front of the column profile, as the strip fields' (half the disks a column holds at n1:
  // below that a column is partly empty).
  std::vector<double> u(g.nx, kNaN), count(g.nx, 0.0);
  for (std::size_t i = 0; i < g.nx; ++i) {
    double sx = 0;
    for (std::size_t j = 0; j < g.ny; ++j) {
      count[i] += s.count[j * g.nx + i];
      sx += s.sum_vx[j * g.nx + i];
    }
    if (count[i] > 0) u[i] = sx / count[i];
  }
  const double ly = g.hy * static_cast<double>(g.ny);
  VorticityZone z;
  z.front = shock_front(u, count, up, g.hx, 0.5 * n1 * g.hx * ly);
  if (std::isnan(z.front)) return {kNaN, kNaN, kNaN, kNaN};
  const double area = g.hx * g.hy;
  for (std::size_t i = 0; i < g.nx && (static_cast<double>(i) + 0.5) * g.hx < z.front; ++i)
    for (std::size_t j = 0; j < g.ny; ++j) {
      const std::size_t c = j * g.nx + i;
      if (!std::isnan(f.vorticity[c])) z.enstrophy += 0.5 * f.vorticity[c] * f.vorticity[c] * area;
      if (!std::isnan(f.vorticity_noise[c])) z.enstrophy_noise += 0.5 * f.vorticity_noise[c] * area;
      if (!std::isnan(f.vorticity[c]) && !std::isnan(f.baroclinic[c]))
        z.baroclinic_production += f.vorticity[c] * f.baroclinic[c] * area;
    }
  return z;
}

// ------------------------------------------------------------------ the observable

const std::vector<std::string>& Vorticity::field_names() {
  return kFieldNames;
}

Vorticity::Vorticity(const ObservableSetup& setup, const Options& o)
    : opt_(o),
      schedule_(FrameSchedule::over(setup.t_start, setup.duration, o.interval)),
      realization_(setup.realization) {
  grid_.ny = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(setup.ly / o.cell)));
  grid_.hy = setup.ly / static_cast<double>(grid_.ny);
  grid_.hx = o.cell;
  const double depth = std::min(o.depth > 0 ? o.depth : setup.lx, setup.lx);
  grid_.nx = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(depth / o.cell - 1e-9)));
  grid_.periodic_y = setup.periodic_y;
  pending_ = realization_ >= 0;
  if (pending_)
    for (auto* v :
         {&mine_.front, &mine_.enstrophy, &mine_.enstrophy_noise, &mine_.baroclinic_production})
      v->assign(schedule_.count, kNaN);
}

double Vorticity::next_time() const {
  return schedule_.next_time(pending_, next_);
}

void Vorticity::execute(Simulation& sim) {
  const std::size_t k = next_++;
  const double xp = sim.piston_position();
  VorticityCellSums s;
  s.assign(grid_.cells());
  for (const Disk& a : sim.disks()) s.add(grid_, a.x - xp, a.y, a.vx, a.vy);
  const VorticityFrame f = vorticity_frame(grid_, s, opt_.number_density, opt_.packing_fraction);
  const VorticityZone z = vorticity_zone(grid_, s, f, opt_.piston_speed, opt_.number_density);
  mine_.front[k] = z.front;
  mine_.enstrophy[k] = z.enstrophy;
  mine_.enstrophy_noise[k] = z.enstrophy_noise;
  mine_.baroclinic_production[k] = z.baroclinic_production;
  taken_.push_back(std::move(s));
}

VorticityFrame Vorticity::frame(std::size_t k) const {
  return vorticity_frame(grid_, taken_.at(k), opt_.number_density, opt_.packing_fraction);
}

namespace {
// The largest finite value of a series and its frame, or NaN.
std::pair<double, std::size_t> peak(const std::vector<double>& v) {
  double best = kNaN;
  std::size_t at = 0;
  for (std::size_t k = 0; k < v.size(); ++k)
    if (std::isfinite(v[k]) && !(v[k] <= best)) {
      best = v[k];
      at = k;
    }
  return {best, at};
}

std::vector<double> excess(const Vorticity::Series& s) {
  std::vector<double> e(s.enstrophy.size());
  for (std::size_t k = 0; k < e.size(); ++k) e[k] = s.enstrophy[k] - s.enstrophy_noise[k];
  return e;
}
}  // namespace

void Vorticity::scalars(ObservableScalars& out) const {
  if (realization_ < 0) return;
  const auto [ens, at] = peak(excess(mine_));
  out["vorticity_peak_enstrophy"] = ens;
  out["vorticity_peak_enstrophy_time"] =
      std::isnan(ens) ? kNaN : static_cast<double>(at) * opt_.interval;
  const auto [prod, pat] = peak(mine_.baroclinic_production);
  out["vorticity_peak_baroclinic_production"] = prod;
  out["vorticity_peak_baroclinic_production_time"] =
      std::isnan(prod) ? kNaN : static_cast<double>(pat) * opt_.interval;
}

void Vorticity::allocate() {
  if (!sums_.empty()) return;
  sums_.assign(kFields, ExactMoments(schedule_.count * grid_.cells()));
}

void Vorticity::check_new(std::int64_t index) const {
  if (std::binary_search(index_.begin(), index_.end(), index))
    throw std::runtime_error("vorticity: realization " + std::to_string(index) + " merged twice");
}

void Vorticity::add_series(std::int64_t index, const Series& s) {
  const auto at = std::lower_bound(index_.begin(), index_.end(), index);
  series_.insert(series_.begin() + (at - index_.begin()), s);
  index_.insert(at, index);
}

void Vorticity::add_record(const Vorticity& src) {
  allocate();
  const std::size_t cells = grid_.cells();
  for (std::size_t k = 0; k < src.taken_.size() && k < schedule_.count; ++k) {
    const VorticityFrame f = src.frame(k);
    for (int field = 0; field < kFields; ++field)
      for (std::size_t c = 0; c < cells; ++c)
        sums_[static_cast<std::size_t>(field)].add(k * cells + c, field_value(f, field, c));
  }
  add_series(src.realization_, src.mine_);
  realizations_ += 1;
}

void Vorticity::absorb() {
  if (!pending_) return;
  add_record(*this);
  pending_ = false;
  taken_.clear();
  taken_.shrink_to_fit();
}

void Vorticity::merge_same(const Vorticity& o) {
  if (o.grid_.nx != grid_.nx || o.grid_.ny != grid_.ny || o.schedule_.count != schedule_.count)
    throw std::runtime_error("vorticity: merging grids of different shapes");
  absorb();
  if (o.pending_) check_new(o.realization_);
  for (const std::int64_t k : o.index_) check_new(k);
  allocate();
  if (o.pending_) add_record(o);
  if (!o.sums_.empty())
    for (std::size_t f = 0; f < sums_.size(); ++f) sums_[f].merge(o.sums_[f]);
  for (std::size_t q = 0; q < o.index_.size(); ++q) add_series(o.index_[q], o.series_[q]);
  realizations_ += o.realizations_;
}

template <class Ar>
void Vorticity::serialize(Ar& ar) {
  ar(realization_, pending_, next_, taken_, mine_, realizations_, sums_, index_, series_);
}
template void Vorticity::serialize(io::OutArchive&);
template void Vorticity::serialize(io::InArchive&);

void Vorticity::check_loaded() const {
  for (const auto& s : taken_)
    if (s.count.size() != grid_.cells())
      throw io::ArchiveError("vorticity: saved frame of another grid");
}

// ------------------------------------------------------------------ HDF5 group "/vorticity"

namespace {
const char* const kSeriesNames[] = {"front", "enstrophy", "enstrophy_noise",
                                    "baroclinic_production"};
const char* const kSeriesUnits[] = {
    "lambda1 from the piston face (front of the grid's columns: u crosses u_p/2)",
    "lambda1^2/tau1^2: (1/2) int omega^2 dA over the relaxation zone [piston, front]",
    "lambda1^2/tau1^2: (1/2) int omega_noise dA over the relaxation zone (sampling-noise floor)",
    "lambda1^2/tau1^3: int omega B dA over the relaxation zone (baroclinic source of enstrophy)"};
std::vector<double>* series_member(Vorticity::Series& s, int k) {
  std::vector<double>* all[] = {&s.front, &s.enstrophy, &s.enstrophy_noise,
                                &s.baroclinic_production};
  return all[k];
}
}  // namespace

void Vorticity::write(io::h5::Group& group) const {
  // A copy with this realization (if not merged yet) folded in, and sums of the right shape
  // even for an empty ensemble.
  Vorticity total = *this;
  total.absorb();
  total.allocate();
  total.write_ensemble(group);
}

void Vorticity::write_ensemble(io::h5::Group& group) const {
  const io::h5::DatasetOptions z{false, 4, {}};
  const std::size_t F = schedule_.count, nx = grid_.nx, ny = grid_.ny, cells = grid_.cells();
  const std::size_t R = index_.size();
  group.set_attr("description",
                 "vorticity and baroclinic production on a 2D grid in the piston frame (x from "
                 "the piston face, as the strip fields; velocities lab frame); fields per "
                 "[frame][y][x], mean over realizations with _stderr, rms = sqrt(mean square)");
  group.set_attr("frame", "piston (x measured from the piston face)");
  group.set_attr("cell_x", grid_.hx);
  group.set_attr("cell_y", grid_.hy);
  group.set_attr("periodic_y", static_cast<std::int64_t>(grid_.periodic_y ? 1 : 0));
  group.set_attr("realizations", static_cast<std::int64_t>(realizations_));
  std::vector<double> t(F), x(nx), y(ny);
  for (std::size_t k = 0; k < F; ++k) t[k] = static_cast<double>(k) * opt_.interval;
  for (std::size_t i = 0; i < nx; ++i) x[i] = (static_cast<double>(i) + 0.5) * grid_.hx;
  for (std::size_t j = 0; j < ny; ++j) y[j] = (static_cast<double>(j) + 0.5) * grid_.hy;
  group.create_dataset<double>("time", {F}, t).set_attr("units", "tau1 since the piston started");
  group.create_dataset<double>("x", {nx}, x)
      .set_attr("units", "lambda1 from the piston face (cell centres; piston frame)");
  group.create_dataset<double>("y", {ny}, y).set_attr("units", "lambda1 (cell centres)");
  for (int f = 0; f < kFields; ++f) {
    const ExactMoments& m = sums_[static_cast<std::size_t>(f)];
    const std::string& name = kFieldNames[static_cast<std::size_t>(f)];
    write_mean_stderr(group, name, {F, ny, nx}, m, kFieldUnits[f], z);
    if (f == kOmega2 || f == kB2) {
      std::vector<double> rms(F * cells);
      for (std::size_t i = 0; i < F * cells; ++i) rms[i] = std::sqrt(m.mean(i));
      group
          .create_dataset<double>(f == kOmega2 ? "vorticity_rms" : "baroclinic_rms", {F, ny, nx},
                                  rms, z)
          .set_attr("units",
                    f == kOmega2 ? "1/tau1 (sqrt of mean omega^2)" : "1/tau1^2 (sqrt of mean B^2)");
    }
    // The exact sums (observe/exact_moments.hpp), so read() restores the ensemble exactly.
    write_raw_moments(group, "ensemble_state/" + name + "/", {F, ny, nx}, m, kFieldUnits[f], z,
                      "cell");
  }
  group.create_dataset<std::int64_t>("series/index", {R}, index_)
      .set_attr("units", "1 (realization index)");
  for (int k = 0; k < 4; ++k) {
    std::vector<double> flat, mean(F), se(F);
    for (const auto& s : series_) {
      const auto& v = *series_member(const_cast<Series&>(s), k);
      flat.insert(flat.end(), v.begin(), v.end());
    }
    for (std::size_t q = 0; q < F; ++q) {
      ExactMoments one(1);
      for (const auto& s : series_) one.add(0, (*series_member(const_cast<Series&>(s), k))[q]);
      mean[q] = one.mean(0);
      se[q] = one.stderr_of(0);
    }
    const std::string name = std::string("series/") + kSeriesNames[k];
    group.create_dataset<double>(name + "_per_realization", {R, F}, flat)
        .set_attr("units", kSeriesUnits[k]);
    group.create_dataset<double>(name, {F}, mean).set_attr("units", kSeriesUnits[k]);
    group.create_dataset<double>(name + "_stderr", {F}, se).set_attr("units", kSeriesUnits[k]);
  }
}

void Vorticity::read(const io::h5::Group& group) {
  const std::size_t cells = grid_.cells();
  const auto shape = group.open_dataset("density").shape();
  if (shape.size() != 3 || shape[0] != schedule_.count || shape[1] != grid_.ny ||
      shape[2] != grid_.nx)
    throw std::runtime_error("vorticity: the group's grid differs from the config's");
  pending_ = false;
  taken_.clear();
  sums_.clear();
  for (int f = 0; f < kFields; ++f) {
    const std::string b = "ensemble_state/" + kFieldNames[static_cast<std::size_t>(f)] + "/";
    const ExactMoments::Raw raw = read_raw_moments(group, b);
    if (raw.n.size() != schedule_.count * cells)
      throw std::runtime_error("vorticity: ensemble_state of another shape");
    sums_.push_back(ExactMoments::from_raw(raw));
  }
  index_ = group.open_dataset("series/index").read<std::int64_t>().data;
  series_.assign(index_.size(), {});
  for (int k = 0; k < 4; ++k) {
    const auto a = group.open_dataset(std::string("series/") + kSeriesNames[k] + "_per_realization")
                       .read<double>();
    for (std::size_t r = 0; r < index_.size(); ++r)
      series_member(series_[r], k)
          ->assign(a.data.begin() + static_cast<std::ptrdiff_t>(r * schedule_.count),
                   a.data.begin() + static_cast<std::ptrdiff_t>((r + 1) * schedule_.count));
  }
  realizations_ = group.attr<std::int64_t>("realizations").at(0);
}

void Vorticity::summarize(nlohmann::json& summary) const {
  // The peak of the ensemble-mean excess enstrophy (enstrophy above its noise floor).
  std::vector<double> mean(schedule_.count, kNaN);
  for (std::size_t q = 0; q < schedule_.count; ++q) {
    ExactMoments one(1);
    for (const auto& s : series_) one.add(0, s.enstrophy[q] - s.enstrophy_noise[q]);
    if (pending_) one.add(0, mine_.enstrophy[q] - mine_.enstrophy_noise[q]);
    mean[q] = one.mean(0);
  }
  const auto [ens, at] = peak(mean);
  summary["vorticity_ensemble_peak_enstrophy"] = ens;
  summary["vorticity_ensemble_peak_enstrophy_time"] =
      std::isnan(ens) ? kNaN : static_cast<double>(at) * opt_.interval;
  summary["vorticity_frames"] = schedule_.count;
}

std::unique_ptr<Observable> make_vorticity(const Config& cfg, const ObservableSetup& setup) {
  const double own_cell = cfg.real("observe.vorticity.cell");
  Vorticity::Options o{
      .cell = own_cell > 0 ? own_cell : cfg.real("sampling.grid_cell"),
      .interval = cfg.real("observe.vorticity.interval"),
      .depth = cfg.real("observe.vorticity.depth"),
      .piston_speed = cfg.real("piston.speed"),
      .number_density = setup.number_density,
      .packing_fraction = setup.packing_fraction,
  };
  if (setup.ly / o.cell < 2.5) {  // fewer than three rows: no du/dy
    std::ostringstream m;
    m << "config key '" << (own_cell > 0 ? "observe.vorticity.cell" : "sampling.grid_cell")
      << "' = " << o.cell << ": allowed at most Ly/2.5 = " << setup.ly / 2.5
      << " lambda1 for the vorticity observable (du/dy needs three cells along y)";
    throw ConfigError(m.str());
  }
  return std::make_unique<Vorticity>(setup, o);
}

}  // namespace hardshock
