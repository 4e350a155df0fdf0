#include "observe/pair_correlation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "observe/observable_io.hpp"

namespace hardshock {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Cells along one axis of side >= r_max / reach, searched `reach` cells either way; a
// periodic axis needs 2 reach + 1 distinct cells (else a pair would be seen twice), so a short
// one (L < 2.5 r_max) takes a single cell, its pairs at their minimum image.
template <class Axis>
Axis make_axis(double length, double r_max, bool periodic) {
  Axis a;
  a.length = length;
  a.periodic = periodic;
  for (int k = 2; k >= 1; --k) {
    const auto m = static_cast<std::size_t>(std::floor(k * length / r_max));
    if (m >= 1 && (!periodic || m >= static_cast<std::size_t>(2 * k + 1))) {
      a.cells = m;
      a.reach = m > 1 ? k : 0;
      break;
    }
  }
  a.side = length / static_cast<double>(a.cells);
  return a;
}
}  // namespace

double contact_extrapolation(const std::vector<double>& r, const std::vector<double>& g,
                             double sigma, std::size_t bins) {
  if (bins < 3 || r.size() < bins || g.size() < bins)
    throw std::logic_error("contact_extrapolation: needs at least 3 bins");
  // Normal equations of g = c0 + c1 x + c2 x^2, x = r - sigma: A c = y, A_jk = sum x^(j+k).
  std::array<std::array<double, 4>, 3> m{};  // [A | y]
  for (std::size_t b = 0; b < bins; ++b) {
    const double x = r[b] - sigma;
    const double pw[5] = {1, x, x * x, x * x * x, x * x * x * x};
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) m[j][k] += pw[j + k];
      m[j][3] += pw[j] * g[b];
    }
  }
  // Gaussian elimination with partial pivoting; c0 is the value at x = 0.
  for (int col = 0; col < 3; ++col) {
    int piv = col;
    for (int row = col + 1; row < 3; ++row)
      if (std::abs(m[row][col]) > std::abs(m[piv][col])) piv = row;
    std::swap(m[col], m[piv]);
    for (int row = col + 1; row < 3; ++row) {
      const double f = m[row][col] / m[col][col];
      for (int k = col; k < 4; ++k) m[row][k] -= f * m[col][k];
    }
  }
  std::array<double, 3> c{};
  for (int row = 2; row >= 0; --row) {
    double s = m[row][3];
    for (int k = row + 1; k < 3; ++k) s -= m[row][k] * c[k];
    c[row] = s / m[row][row];
  }
  return c[0];
}

PairCorrelation::PairCorrelation(const PairCorrelationParams& p)
    : ObservableOf(p.t_first, p.interval),
      p_(p),
      counts_(p.bins, 0),
      sum_g_(p.bins),
      sum_g2_(p.bins) {
  const double r_max = p_.sigma + static_cast<double>(p_.bins) * p_.bin_width;
  ax_ = make_axis<Axis>(p_.lx, r_max, p_.periodic_x);
  ay_ = make_axis<Axis>(p_.ly, r_max, p_.periodic_y);
  for (int dy = 0; dy <= ay_.reach; ++dy)
    for (int dx = -ax_.reach; dx <= ax_.reach; ++dx)
      if (dy > 0 || dx > 0) shell_.emplace_back(dx, dy);
  start_.assign(ax_.cells * ay_.cells + 1, 0);
  // Bin b holds edge2[b] <= r^2 < edge2[b + 1], edge2[b] = (sigma + b w)^2. Table cells of
  // r^2 half the narrowest bin (in r^2) wide hold at most one edge: a cell gives the bin of its
  // lower end and the next edge above it (or +inf). Cells below sigma^2 and above r_max^2 give
  // the spare bin `bins`.
  std::vector<double> edge2(p_.bins + 1);
  for (std::size_t b = 0; b <= p_.bins; ++b) {
    const double e = p_.sigma + static_cast<double>(b) * p_.bin_width;
    edge2[b] = e * e;
  }
  const double step = 0.5 * (edge2[1] - edge2[0]);
  const auto cells = static_cast<std::size_t>(std::ceil((edge2[p_.bins] - edge2[0]) / step));
  lookup_.r2_first = edge2[0] - step;  // table cell 0: everything below sigma^2
  lookup_.inv_step = 1.0 / step;
  const double kInf = std::numeric_limits<double>::infinity();
  const auto spare = static_cast<std::uint32_t>(p_.bins);
  lookup_.first_bin.assign(cells + 2, spare);
  lookup_.next_edge.assign(cells + 2, kInf);
  for (std::size_t k = 1; k <= cells; ++k) {
    const double lo = edge2[0] + static_cast<double>(k - 1) * step, hi = lo + step;
    std::size_t b = 0;
    while (b < p_.bins && edge2[b + 1] <= lo) ++b;  // the bin holding lo (spare above r_max)
    lookup_.first_bin[k] = static_cast<std::uint32_t>(b);
    if (b < p_.bins && edge2[b + 1] < hi) lookup_.next_edge[k] = edge2[b + 1];
  }
}

std::unique_ptr<Observable> PairCorrelation::make(const Config& cfg, const ObservableSetup& s) {
  const double r_max_d = cfg.real("observe.pair_correlation.r_max");
  const double width_d = cfg.real("observe.pair_correlation.bin_width");
  const auto bins = static_cast<std::size_t>(std::llround((r_max_d - 1.0) / width_d));
  if (bins < kContactBins)
    throw ConfigError(
        "config key 'observe.pair_correlation.bin_width' = " + std::to_string(width_d) +
        " is out of range with r_max = " + std::to_string(r_max_d) +
        ": allowed at most (r_max - 1)/" + std::to_string(kContactBins) +
        " (the contact fit needs " + std::to_string(kContactBins) + " bins)");
  PairCorrelationParams p{.n = s.n,
                          .lx = s.lx,
                          .ly = s.ly,
                          .periodic_x = s.periodic_x,
                          .periodic_y = s.periodic_y,
                          .sigma = s.diameter,
                          .bin_width = width_d * s.diameter,
                          .bins = bins,
                          .t_first = s.t_start,
                          .interval = cfg.real("observe.pair_correlation.interval") > 0
                                          ? cfg.real("observe.pair_correlation.interval")
                                          : s.interval};
  // Minimum image is exact only out to half a periodic side.
  const double r_max = p.sigma + static_cast<double>(bins) * p.bin_width;
  double half = std::numeric_limits<double>::infinity();
  if (s.periodic_x) half = std::min(half, 0.5 * s.lx);
  if (s.periodic_y) half = std::min(half, 0.5 * s.ly);
  if (r_max > half)
    throw ConfigError("config key 'observe.pair_correlation.r_max' = " + std::to_string(r_max_d) +
                      " is out of range for this box: allowed (1, " +
                      std::to_string(half / s.diameter) + "] (half the periodic side, in d)");
  return std::make_unique<PairCorrelation>(p);
}

void PairCorrelation::sample(const std::vector<Disk>& d) {
  if (d.size() != p_.n)
    throw std::logic_error("pair_correlation: " + std::to_string(d.size()) + " disks, built for " +
                           std::to_string(p_.n));
  // Counting sort of the disks by cell (a disk a round-off outside the box joins the edge cell).
  const std::size_t mx = ax_.cells, my = ay_.cells;
  auto cell_of = [](double x, const Axis& a) {
    const auto c = static_cast<std::int64_t>(std::floor(x / a.side));
    return static_cast<std::size_t>(
        std::clamp<std::int64_t>(c, 0, static_cast<std::int64_t>(a.cells) - 1));
  };
  std::vector<std::size_t> cell(d.size());
  std::fill(start_.begin(), start_.end(), 0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    cell[i] = cell_of(d[i].y, ay_) * mx + cell_of(d[i].x, ax_);
    ++start_[cell[i] + 1];
  }
  for (std::size_t c = 0; c < mx * my; ++c) start_[c + 1] += start_[c];
  xs_.resize(d.size());
  ys_.resize(d.size());
  {
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < d.size(); ++i) {
      const std::size_t at = fill[cell[i]]++;
      xs_[at] = d[i].x;
      ys_[at] = d[i].y;
    }
  }
  // The neighbour `delta` cells along an axis from cell c: its index and the image shift, or
  // none beyond a wall.
  auto along = [](const Axis& a, std::size_t c, int delta, std::size_t& out, double& shift) {
    const auto j = static_cast<std::int64_t>(c) + delta;
    const auto m = static_cast<std::int64_t>(a.cells);
    shift = 0;
    if (j >= 0 && j < m) {
      out = static_cast<std::size_t>(j);
      return true;
    }
    if (!a.periodic) return false;
    out = static_cast<std::size_t>(j < 0 ? j + m : j - m);
    shift = j < 0 ? -a.length : a.length;
    return true;
  };
  // Per cell: its own disks, then those of its half shell (shifted to their periodic image),
  // in one buffer; each own disk pairs with everything after it. Branch-free binning by r^2
  // (the table of bin_of), a miss (r < d or r >= r_max) going to the spare last bin.
  const std::size_t bins = p_.bins;
  tally_.assign(bins + 1, 0);
  std::int64_t* const tally = tally_.data();
  const double q_lo = lookup_.r2_first, inv_q = lookup_.inv_step;
  const std::size_t k_top = lookup_.first_bin.size() - 1;
  const double r_max = p_.sigma + static_cast<double>(bins) * p_.bin_width;
  const double r2_max = r_max * r_max;
  // A periodic axis of one cell has no neighbour cells: its images come from the minimum image.
  const double wrap_x = ax_.periodic && ax_.cells == 1 ? ax_.length : 0.0;
  const double wrap_y = ay_.periodic && ay_.cells == 1 ? ay_.length : 0.0;
  const std::uint32_t* const first_bin = lookup_.first_bin.data();
  const double* const next_edge = lookup_.next_edge.data();
  for (std::size_t cy = 0; cy < my; ++cy)
    for (std::size_t cx = 0; cx < mx; ++cx) {
      const std::size_t c = cy * mx + cx;
      bx_.clear();
      by_.clear();
      for (std::size_t i = start_[c]; i < start_[c + 1]; ++i) {
        bx_.push_back(xs_[i]);
        by_.push_back(ys_[i]);
      }
      const std::size_t own = bx_.size();
      if (own == 0) continue;
      for (const auto& [ddx, ddy] : shell_) {
        std::size_t nx = 0, ny = 0;
        double sx = 0, sy = 0;
        if (!along(ax_, cx, ddx, nx, sx) || !along(ay_, cy, ddy, ny, sy)) continue;
        const std::size_t o = ny * mx + nx;
        for (std::size_t j = start_[o]; j < start_[o + 1]; ++j) {
          bx_.push_back(xs_[j] + sx);
          by_.push_back(ys_[j] + sy);
        }
      }
      const std::size_t total = bx_.size();
      r2_.resize(total);
      for (std::size_t a = 0; a < own; ++a) {
        // The candidates within r_max, compacted without a branch, then binned.
        const double xi = bx_[a], yi = by_[a];
        std::size_t hits = 0;
        if (wrap_x == 0 && wrap_y == 0) {
          for (std::size_t j = a + 1; j < total; ++j) {
            const double dx = bx_[j] - xi, dy = by_[j] - yi;
            const double r2 = dx * dx + dy * dy;
            r2_[hits] = r2;
            hits += static_cast<std::size_t>(r2 < r2_max);
          }
        } else {  // a periodic axis of one cell: minimum image pair by pair
          for (std::size_t j = a + 1; j < total; ++j) {
            double dx = bx_[j] - xi, dy = by_[j] - yi;
            if (wrap_x > 0) dx -= wrap_x * std::round(dx / wrap_x);
            if (wrap_y > 0) dy -= wrap_y * std::round(dy / wrap_y);
            const double r2 = dx * dx + dy * dy;
            r2_[hits] = r2;
            hits += static_cast<std::size_t>(r2 < r2_max);
          }
        }
        for (std::size_t h = 0; h < hits; ++h) {
          const double r2 = r2_[h];
          const double q = std::max((r2 - q_lo) * inv_q, 0.0);
          const auto k = std::min(static_cast<std::size_t>(q), k_top);
          ++tally[first_bin[k] + static_cast<std::uint32_t>(r2 >= next_edge[k])];
        }
      }
    }
  for (std::size_t b = 0; b < bins; ++b) counts_[b] += tally_[b];
  ++samples_;
}

void PairCorrelation::end_realization() {
  if (samples_ == 0) return;
  const std::vector<double> mine = g();
  for (std::size_t b = 0; b < p_.bins; ++b) {
    sum_g_[b].add(mine[b]);
    sum_g2_[b].add(mine[b] * mine[b]);
  }
  ++realizations_;
}

std::vector<double> PairCorrelation::r() const {
  std::vector<double> out(p_.bins);
  for (std::size_t b = 0; b < p_.bins; ++b)
    out[b] = p_.sigma + (static_cast<double>(b) + 0.5) * p_.bin_width;
  return out;
}

double PairCorrelation::ideal_pairs(std::size_t b) const {
  const double r1 = p_.sigma + static_cast<double>(b) * p_.bin_width;
  const double r2 = r1 + p_.bin_width;
  const double n = static_cast<double>(p_.n);
  const double ring = std::numbers::pi * (r2 * r2 - r1 * r1);
  return 0.5 * n * ((n - 1.0) / (p_.lx * p_.ly)) * ring;
}

std::vector<double> PairCorrelation::g() const {
  std::vector<double> out(p_.bins, kNaN);
  if (samples_ == 0) return out;
  for (std::size_t b = 0; b < p_.bins; ++b)
    out[b] = static_cast<double>(counts_[b]) / (static_cast<double>(samples_) * ideal_pairs(b));
  return out;
}

std::vector<double> PairCorrelation::g_stderr() const {
  std::vector<double> out(p_.bins, kNaN);
  if (realizations_ < 2) return out;
  const double r = static_cast<double>(realizations_);
  for (std::size_t b = 0; b < p_.bins; ++b) {
    const double s1 = sum_g_[b].value(), s2 = sum_g2_[b].value();
    out[b] = std::sqrt(std::max(0.0, (s2 - s1 * s1 / r) / (r - 1.0)) / r);
  }
  return out;
}

double PairCorrelation::contact() const {
  if (samples_ == 0) return kNaN;
  return contact_extrapolation(r(), g(), p_.sigma, kContactBins);
}

void PairCorrelation::scalars(ObservableScalars& out) const {
  out["pair_correlation_contact"] = contact();
}

void PairCorrelation::check_loaded() const {
  if (counts_.size() != p_.bins || sum_g_.size() != p_.bins || sum_g2_.size() != p_.bins)
    throw io::ArchiveError("pair_correlation: " + std::to_string(counts_.size()) +
                           " bins saved, configured " + std::to_string(p_.bins));
}

void PairCorrelation::check_same(const PairCorrelation& o) const {
  if (o.p_.bins != p_.bins || o.p_.n != p_.n || o.p_.sigma != p_.sigma ||
      o.p_.bin_width != p_.bin_width || o.p_.lx != p_.lx || o.p_.ly != p_.ly)
    throw std::logic_error("pair_correlation: merge of another configuration");
}

void PairCorrelation::merge_same(const PairCorrelation& o) {
  check_same(o);
  for (std::size_t b = 0; b < p_.bins; ++b) {
    counts_[b] += o.counts_[b];
    sum_g_[b].merge(o.sum_g_[b]);
    sum_g2_[b].merge(o.sum_g2_[b]);
  }
  samples_ += o.samples_;
  realizations_ += o.realizations_;
}

void PairCorrelation::write(io::h5::Group& grp) const {
  namespace oio = observable_io;
  grp.set_attr("description",
               "radial distribution function g(r) from contact r = d: pair counts per bin over "
               "samples N (N - 1)/2 pi (r2^2 - r1^2)/A (ideal gas at density (N - 1)/A in the "
               "exact ring area; minimum image along periodic axes)");
  grp.set_attr("diameter", p_.sigma);
  grp.set_attr("diameter_units", "lambda1");
  grp.set_attr("bin_width", p_.bin_width / p_.sigma);
  grp.set_attr("bin_width_units", "d");
  grp.set_attr("n", static_cast<std::int64_t>(p_.n));
  grp.set_attr("lx", p_.lx);
  grp.set_attr("ly", p_.ly);
  grp.set_attr("box_units", "lambda1");
  grp.set_attr("samples", samples_);
  grp.set_attr("realizations", realizations_);
  grp.set_attr("contact", contact());
  grp.set_attr("contact_method", "least-squares quadratic in r through the first " +
                                     std::to_string(kContactBins) +
                                     " bin centres, evaluated at r = d");
  std::vector<double> r_d(p_.bins), ideal(p_.bins);
  const std::vector<double> rl = r();
  for (std::size_t b = 0; b < p_.bins; ++b) {
    r_d[b] = rl[b] / p_.sigma;
    ideal[b] = ideal_pairs(b);
  }
  auto scale = oio::put(grp, "r", r_d, "d", "bin centre (disk diameters)");
  scale.make_scale("r");
  oio::put(grp, "r_lambda1", rl, "lambda1", "bin centre", &scale);
  oio::put(grp, "g", g(), "-", "g(r), pooled over every sample of every realization", &scale);
  oio::put(grp, "g_stderr", g_stderr(), "-",
           "standard error of g from the spread of the realizations' g (NaN for one)", &scale);
  oio::put(grp, "counts", counts_, "pairs", "unordered pairs counted per bin, all samples", &scale);
  oio::put(grp, "ideal_pairs_per_sample", ideal, "pairs",
           "ideal-gas pairs per sample in the bin, N (N - 1)/2 pi (r2^2 - r1^2)/A", &scale);
  oio::put_exact(grp, "realization_sum_g", sum_g_, "-", "sum over realizations of their g");
  oio::put_exact(grp, "realization_sum_g2", sum_g2_, "-",
                 "sum over realizations of their g squared");
}

void PairCorrelation::read(const io::h5::Group& grp) {
  namespace oio = observable_io;
  counts_ = oio::get<std::int64_t>(grp, "counts", p_.bins);
  samples_ = grp.attr<std::int64_t>("samples").at(0);
  realizations_ = grp.attr<std::int64_t>("realizations").at(0);
  sum_g_ = oio::get_exact(grp, "realization_sum_g");
  sum_g2_ = oio::get_exact(grp, "realization_sum_g2");
  if (sum_g_.size() != p_.bins || sum_g2_.size() != p_.bins ||
      grp.attr<std::int64_t>("n").at(0) != static_cast<std::int64_t>(p_.n))
    throw std::runtime_error(grp.name() + ": another configuration");
}

void PairCorrelation::summarize(nlohmann::json& summary) const {
  summary["pair_correlation_samples"] = samples_;
}

}  // namespace hardshock
