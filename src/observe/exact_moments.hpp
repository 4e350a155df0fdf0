#pragma once
// Ensemble moments of an array of quantities (one per cell and time, say): per entry the exact
// sums of f and f^2 (observe/exact_sum.hpp) and the number of realizations in which f was
// defined. Merging adds the integers, so an ensemble summed in any order, on any number of
// threads, ranks or job-array parts is bit-identical.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "io/hdf5.hpp"
#include "observe/exact_sum.hpp"
#include "stats/mean_stderr.hpp"

namespace hardshock {

class ExactMoments {
 public:
  ExactMoments() = default;
  explicit ExactMoments(std::size_t size) : sum_(size), sum2_(size), n_(size, 0) {}
  std::size_t size() const { return n_.size(); }
  /// Adds one realization's value at entry i (NaN: undefined there, not counted).
  void add(std::size_t i, double v) {
    if (std::isnan(v)) return;
    sum_[i].add(v);
    sum2_[i].add(v * v);
    n_[i] += 1;
  }
  /// Adds another accumulator of the same size.
  void merge(const ExactMoments& o) {
    for (std::size_t i = 0; i < o.n_.size(); ++i) {
      sum_[i].merge(o.sum_[i]);
      sum2_[i].merge(o.sum2_[i]);
      n_[i] += o.n_[i];
    }
  }
  std::int64_t count(std::size_t i) const { return n_[i]; }
  /// Mean over the realizations that defined entry i (NaN if none).
  double mean(std::size_t i) const {
    return n_[i] > 0 ? sum_[i].value() / static_cast<double>(n_[i])
                     : std::numeric_limits<double>::quiet_NaN();
  }
  /// Standard error of that mean (NaN below two realizations).
  double stderr_of(std::size_t i) const {
    const auto n = static_cast<double>(n_[i]);
    if (n < 2) return std::numeric_limits<double>::quiet_NaN();
    return stats::stderr_from_sums(n, sum_[i].value(), sum2_[i].value());
  }

  /// The raw state as 64-bit words (files, checkpoints): sum and sum2 as (high, low) words of
  /// the 128-bit fixed-point totals, and the counts.
  struct Raw {
    std::vector<std::int64_t> sum_hi, sum2_hi, n;
    std::vector<std::uint64_t> sum_lo, sum2_lo;
    template <class Ar>
    void serialize(Ar& ar) {
      ar(sum_hi, sum_lo, sum2_hi, sum2_lo, n);
    }
  };
  Raw raw() const {
    Raw r;
    for (std::size_t i = 0; i < n_.size(); ++i) {
      r.sum_hi.push_back(sum_[i].high());
      r.sum_lo.push_back(sum_[i].low());
      r.sum2_hi.push_back(sum2_[i].high());
      r.sum2_lo.push_back(sum2_[i].low());
      r.n.push_back(n_[i]);
    }
    return r;
  }
  static ExactMoments from_raw(const Raw& r) {
    ExactMoments m(r.n.size());
    for (std::size_t i = 0; i < r.n.size(); ++i) {
      m.sum_[i] = ExactSum::from_parts(r.sum_hi[i], r.sum_lo[i]);
      m.sum2_[i] = ExactSum::from_parts(r.sum2_hi[i], r.sum2_lo[i]);
      m.n_[i] = r.n[i];
    }
    return m;
  }
  template <class Ar>
  void serialize(Ar& ar) {  // checkpoints (io/archive.hpp)
    Raw r;
    if constexpr (!Ar::loading) r = raw();
    ar(r);
    if constexpr (Ar::loading) *this = from_raw(r);
  }

 private:
  std::vector<ExactSum> sum_, sum2_;
  std::vector<std::int64_t> n_;
};

/// The raw sums that a writer stored under `prefix` of `g` as the datasets sum_hi, sum_lo,
/// sum2_hi, sum2_lo and n (fields.h5 ensemble_state: the strip fields, the vorticity grid).
inline ExactMoments::Raw read_raw_moments(const io::h5::Group& g, const std::string& prefix) {
  ExactMoments::Raw raw;
  raw.sum_hi = g.open_dataset(prefix + "sum_hi").read<std::int64_t>().data;
  raw.sum_lo = g.open_dataset(prefix + "sum_lo").read<std::uint64_t>().data;
  raw.sum2_hi = g.open_dataset(prefix + "sum2_hi").read<std::int64_t>().data;
  raw.sum2_lo = g.open_dataset(prefix + "sum2_lo").read<std::uint64_t>().data;
  raw.n = g.open_dataset(prefix + "n").read<std::int64_t>().data;
  return raw;
}

/// Writes the raw sums of `m` under `prefix` as read_raw_moments reads them, each dataset of
/// `shape` (the entries' layout), with `units` of one value ("fixed point, 2^-60 <units>");
/// `entry` names what an entry is in the counts' units ("1 (realizations with this <entry>
/// defined)").
inline void write_raw_moments(io::h5::Group& g, const std::string& prefix,
                              const io::h5::Shape& shape, const ExactMoments& m,
                              const std::string& units, const io::h5::DatasetOptions& opt,
                              const std::string& entry) {
  const ExactMoments::Raw raw = m.raw();
  const std::string u = "fixed point, 2^-60 " + units;
  g.create_dataset<std::int64_t>(prefix + "sum_hi", shape, raw.sum_hi, opt)
      .set_attr("units", u + ", high word");
  g.create_dataset<std::uint64_t>(prefix + "sum_lo", shape, raw.sum_lo, opt)
      .set_attr("units", u + ", low word");
  g.create_dataset<std::int64_t>(prefix + "sum2_hi", shape, raw.sum2_hi, opt)
      .set_attr("units", u + " squared, high word");
  g.create_dataset<std::uint64_t>(prefix + "sum2_lo", shape, raw.sum2_lo, opt)
      .set_attr("units", u + " squared, low word");
  g.create_dataset<std::int64_t>(prefix + "n", shape, raw.n, opt)
      .set_attr("units", "1 (realizations with this " + entry + " defined)");
}

/// The ensemble mean and standard error of every entry of `m` as datasets `name` and
/// `name`_stderr of `shape` with `units`.
inline void write_mean_stderr(io::h5::Group& g, const std::string& name, const io::h5::Shape& shape,
                              const ExactMoments& m, const std::string& units,
                              const io::h5::DatasetOptions& opt = {}) {
  std::vector<double> mean(m.size()), se(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    mean[i] = m.mean(i);
    se[i] = m.stderr_of(i);
  }
  g.create_dataset<double>(name, shape, mean, opt).set_attr("units", units);
  g.create_dataset<double>(name + "_stderr", shape, se, opt).set_attr("units", units);
}

}  // namespace hardshock
