#include "observe/velocity_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "observe/observable_io.hpp"
#include "theory/maxwell.hpp"

namespace hardshock {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> spread_stderr(const std::vector<ExactSum>& s1, const std::vector<ExactSum>& s2,
                                  std::int64_t realizations) {
  std::vector<double> out(s1.size(), kNaN);
  if (realizations < 2) return out;
  const double r = static_cast<double>(realizations);
  for (std::size_t b = 0; b < s1.size(); ++b) {
    const double a = s1[b].value(), q = s2[b].value();
    out[b] = std::sqrt(std::max(0.0, (q - a * a / r) / (r - 1.0)) / r);
  }
  return out;
}

void add_squares(std::vector<ExactSum>& s1, std::vector<ExactSum>& s2,
                 const std::vector<double>& f) {
  for (std::size_t b = 0; b < f.size(); ++b) {
    s1[b].add(f[b]);
    s2[b].add(f[b] * f[b]);
  }
}

void merge_into(std::vector<ExactSum>& a, const std::vector<ExactSum>& b) {
  for (std::size_t i = 0; i < a.size(); ++i) a[i].merge(b[i]);
}
}  // namespace

VelocityDistribution::VelocityDistribution(const VelocityDistributionParams& p)
    : ObservableOf(p.t_first, p.interval), p_(p) {
  const auto bins =
      static_cast<std::size_t>(std::max<long long>(1, std::llround(p_.c_max / p_.bin_width)));
  p_.bin_width = p_.c_max / static_cast<double>(bins);  // whole bins over [0, c_max)
  counts_x_.assign(2 * bins, 0);
  counts_c_.assign(bins, 0);
  sum_fx_.assign(2 * bins, {});
  sum_fx2_.assign(2 * bins, {});
  sum_fc_.assign(bins, {});
  sum_fc2_.assign(bins, {});
}

std::unique_ptr<Observable> VelocityDistribution::make(const Config& cfg,
                                                       const ObservableSetup& s) {
  const double every = cfg.real("observe.velocity_distribution.interval");
  return std::make_unique<VelocityDistribution>(
      VelocityDistributionParams{.n = s.n,
                                 .c_max = cfg.real("observe.velocity_distribution.c_max"),
                                 .bin_width = cfg.real("observe.velocity_distribution.bin_width"),
                                 .t_first = s.t_start,
                                 .interval = every > 0 ? every : s.interval});
}

void VelocityDistribution::sample(const std::vector<Disk>& d) {
  if (d.size() != p_.n)
    throw std::logic_error("velocity_distribution: " + std::to_string(d.size()) +
                           " disks, built for " + std::to_string(p_.n));
  const double n = static_cast<double>(d.size());
  double ux = 0, uy = 0;
  for (const auto& a : d) {
    ux += a.vx;
    uy += a.vy;
  }
  ux /= n;
  uy /= n;
  double s2 = 0;
  for (const auto& a : d) s2 += (a.vx - ux) * (a.vx - ux) + (a.vy - uy) * (a.vy - uy);
  const double temperature = 0.5 * s2 / n;  // T = <|u|^2>/2, unit mass
  if (!(temperature > 0)) return;           // a gas at rest has no distribution
  const double inv_vt = 1.0 / std::sqrt(2.0 * temperature);
  const double inv_w = 1.0 / p_.bin_width;
  const auto bins_c = static_cast<std::int64_t>(counts_c_.size());
  double c4 = 0;  // this sample's sum, in disk order (deterministic), then added exactly
  for (const auto& a : d) {
    const double cx = (a.vx - ux) * inv_vt, cy = (a.vy - uy) * inv_vt;
    const double c2 = cx * cx + cy * cy;
    c4 += c2 * c2;
    const auto bx = static_cast<std::int64_t>(std::floor((cx + p_.c_max) * inv_w));
    if (bx >= 0 && bx < 2 * bins_c)
      ++counts_x_[static_cast<std::size_t>(bx)];
    else
      ++over_x_;
    const auto bc = static_cast<std::int64_t>(std::sqrt(c2) * inv_w);
    if (bc < bins_c)
      ++counts_c_[static_cast<std::size_t>(bc)];
    else
      ++over_c_;
  }
  sum_c4_.add(c4);
  velocities_ += static_cast<std::int64_t>(d.size());
  ++samples_;
}

void VelocityDistribution::end_realization() {
  if (samples_ == 0) return;
  add_squares(sum_fx_, sum_fx2_, component_density());
  add_squares(sum_fc_, sum_fc2_, speed_density());
  ++realizations_;
}

std::vector<double> VelocityDistribution::density(const std::vector<std::int64_t>& counts) const {
  std::vector<double> f(counts.size(), kNaN);
  if (velocities_ == 0) return f;
  const double norm = 1.0 / (static_cast<double>(velocities_) * p_.bin_width);
  for (std::size_t b = 0; b < counts.size(); ++b) f[b] = static_cast<double>(counts[b]) * norm;
  return f;
}

std::vector<double> VelocityDistribution::component_centres() const {
  std::vector<double> c(counts_x_.size());
  for (std::size_t b = 0; b < c.size(); ++b)
    c[b] = -p_.c_max + (static_cast<double>(b) + 0.5) * p_.bin_width;
  return c;
}

std::vector<double> VelocityDistribution::speed_centres() const {
  std::vector<double> c(counts_c_.size());
  for (std::size_t b = 0; b < c.size(); ++b) c[b] = (static_cast<double>(b) + 0.5) * p_.bin_width;
  return c;
}

std::vector<double> VelocityDistribution::component_density() const {
  return density(counts_x_);
}
std::vector<double> VelocityDistribution::speed_density() const {
  return density(counts_c_);
}
std::vector<double> VelocityDistribution::component_density_stderr() const {
  return spread_stderr(sum_fx_, sum_fx2_, realizations_);
}
std::vector<double> VelocityDistribution::speed_density_stderr() const {
  return spread_stderr(sum_fc_, sum_fc2_, realizations_);
}

double VelocityDistribution::c4_mean() const {
  return velocities_ ? sum_c4_.value() / static_cast<double>(velocities_) : kNaN;
}

double VelocityDistribution::a2() const {
  return theory::sonine_a2(c4_mean());
}

void VelocityDistribution::scalars(ObservableScalars& out) const {
  out["velocity_distribution_a2"] = a2();
}

void VelocityDistribution::check_loaded() const {
  // The constructor's bins (p_.bin_width = c_max / bins since).
  const auto bc = static_cast<std::size_t>(std::llround(p_.c_max / p_.bin_width)), bx = 2 * bc;
  if (counts_x_.size() != bx || counts_c_.size() != bc || sum_fx_.size() != bx ||
      sum_fc_.size() != bc)
    throw io::ArchiveError("velocity_distribution: saved with other bins");
}

void VelocityDistribution::check_same(const VelocityDistribution& o) const {
  if (o.p_.n != p_.n || o.p_.c_max != p_.c_max || o.p_.bin_width != p_.bin_width)
    throw std::logic_error("velocity_distribution: merge of another configuration");
}

void VelocityDistribution::merge_same(const VelocityDistribution& o) {
  check_same(o);
  for (std::size_t b = 0; b < counts_x_.size(); ++b) counts_x_[b] += o.counts_x_[b];
  for (std::size_t b = 0; b < counts_c_.size(); ++b) counts_c_[b] += o.counts_c_[b];
  over_x_ += o.over_x_;
  over_c_ += o.over_c_;
  velocities_ += o.velocities_;
  samples_ += o.samples_;
  sum_c4_.merge(o.sum_c4_);
  realizations_ += o.realizations_;
  merge_into(sum_fx_, o.sum_fx_);
  merge_into(sum_fx2_, o.sum_fx2_);
  merge_into(sum_fc_, o.sum_fc_);
  merge_into(sum_fc2_, o.sum_fc2_);
}

void VelocityDistribution::write(io::h5::Group& grp) const {
  namespace oio = observable_io;
  grp.set_attr("description",
               "distribution of the peculiar velocity u = v - <v> in units of the instantaneous "
               "thermal speed v_T = sqrt(2 T), T = <|u|^2>/2 of each sample: one component c_x "
               "and the speed c, densities normalised over all velocities (those beyond c_max "
               "included), with the 2D Maxwell-Boltzmann references");
  grp.set_attr("n", static_cast<std::int64_t>(p_.n));
  grp.set_attr("c_max", p_.c_max);
  grp.set_attr("bin_width", p_.bin_width);
  grp.set_attr("velocity_units", "v_T = sqrt(2 T)");
  grp.set_attr("samples", samples_);
  grp.set_attr("velocities", velocities_);
  grp.set_attr("realizations", realizations_);
  grp.set_attr("overflow_component", over_x_);
  grp.set_attr("overflow_speed", over_c_);
  grp.set_attr("c4_mean", c4_mean());
  grp.set_attr("a2", a2());
  grp.set_attr("a2_definition", "<c^4>/<c^4>_MB - 1, <c^4>_MB = 2 in 2D");
  grp.set_attr("sum_c4_hi", sum_c4_.high());
  grp.set_attr("sum_c4_lo", sum_c4_.low());
  auto put_hist = [&](const std::string& axis, const std::string& what,
                      const std::vector<double>& centres, const std::vector<double>& f,
                      const std::vector<double>& f_se, const std::vector<std::int64_t>& counts,
                      double (*point)(double), double (*bin)(double, double),
                      const std::vector<ExactSum>& s1, const std::vector<ExactSum>& s2,
                      const char* formula) {
    auto g = grp.create_group(axis);
    auto scale = oio::put(g, "c", centres, "v_T", "bin centre: " + what);
    scale.make_scale("c");
    std::vector<double> mb(centres.size()), mb_bin(centres.size());
    const double h = 0.5 * p_.bin_width;
    for (std::size_t b = 0; b < centres.size(); ++b) {
      mb[b] = point(centres[b]);
      mb_bin[b] = bin(centres[b] - h, centres[b] + h);
    }
    oio::put(g, "density", f, "1/v_T", "probability density of " + what, &scale);
    oio::put(g, "density_stderr", f_se, "1/v_T",
             "standard error of density from the spread of the realizations (NaN for one)", &scale);
    oio::put(g, "maxwell", mb, "1/v_T", std::string("Maxwell-Boltzmann ") + formula, &scale);
    oio::put(g, "maxwell_bin_mean", mb_bin, "1/v_T",
             std::string("Maxwell-Boltzmann ") + formula + " averaged over the bin", &scale);
    oio::put(g, "counts", counts, "velocities", "velocities per bin, all samples", &scale);
    oio::put_exact(g, "realization_sum_density", s1, "1/v_T",
                   "sum over realizations of their density");
    oio::put_exact(g, "realization_sum_density2", s2, "1/v_T^2",
                   "sum over realizations of their density squared");
  };
  put_hist("component", "one component c_x = u_x / v_T", component_centres(), component_density(),
           component_density_stderr(), counts_x_, theory::maxwell_component_density,
           theory::maxwell_component_bin, sum_fx_, sum_fx2_, "exp(-c^2)/sqrt(pi)");
  put_hist("speed", "the speed c = |u| / v_T", speed_centres(), speed_density(),
           speed_density_stderr(), counts_c_, theory::maxwell_speed_density,
           theory::maxwell_speed_bin, sum_fc_, sum_fc2_, "2 c exp(-c^2)");
}

void VelocityDistribution::read(const io::h5::Group& grp) {
  namespace oio = observable_io;
  if (grp.attr<std::int64_t>("n").at(0) != static_cast<std::int64_t>(p_.n) ||
      grp.attr<double>("c_max").at(0) != p_.c_max ||
      grp.attr<double>("bin_width").at(0) != p_.bin_width)
    throw std::runtime_error(grp.name() + ": another configuration");
  const auto component = grp.open_group("component"), speed = grp.open_group("speed");
  counts_x_ = oio::get<std::int64_t>(component, "counts", counts_x_.size());
  counts_c_ = oio::get<std::int64_t>(speed, "counts", counts_c_.size());
  over_x_ = grp.attr<std::int64_t>("overflow_component").at(0);
  over_c_ = grp.attr<std::int64_t>("overflow_speed").at(0);
  velocities_ = grp.attr<std::int64_t>("velocities").at(0);
  samples_ = grp.attr<std::int64_t>("samples").at(0);
  sum_c4_ = ExactSum::from_parts(grp.attr<std::int64_t>("sum_c4_hi").at(0),
                                 grp.attr<std::uint64_t>("sum_c4_lo").at(0));
  realizations_ = grp.attr<std::int64_t>("realizations").at(0);
  sum_fx_ = oio::get_exact(component, "realization_sum_density");
  sum_fx2_ = oio::get_exact(component, "realization_sum_density2");
  sum_fc_ = oio::get_exact(speed, "realization_sum_density");
  sum_fc2_ = oio::get_exact(speed, "realization_sum_density2");
  if (sum_fx_.size() != counts_x_.size() || sum_fc_.size() != counts_c_.size())
    throw std::runtime_error(grp.name() + ": another configuration");
}

void VelocityDistribution::summarize(nlohmann::json& summary) const {
  summary["velocity_distribution_samples"] = samples_;
}

}  // namespace hardshock
