#include "engine/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string_view>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define HARDSHOCK_X86 1
#endif

namespace hardshock {
namespace {
// Rebase the engine clock once it passes this many tau1. Positions are stored as x0 + vx t, so
// the clock must stay small for |vx t| to stay small next to the box: round-off in positions is
// then at the level of a few free flights.
constexpr double kRebaseAfter = 16.0;
// Spatial re-sort of the internal disk order every this many events per disk. (The interval
// changes no output. Measured on the wide channel, N = 120,000, whole process, pinned,
// 2026-12-25: every 8 events per disk 1.16x slower (4 pairs), every 128 1.02x (0.96-1.18,
// 4 pairs): a disk crosses ~0.6 cells per event, so its record leaves its cell's neighbours in
// memory within a few events per disk whatever the interval.)
constexpr std::uint64_t kResortEventsPerDisk = 32;

// On x86 an asm statement, the instruction GCC emits for __builtin_prefetch(p, 1, 3): GCC 12
// -O3 deletes calls of a function (or lambda) whose only effect is __builtin_prefetch, and
// prefetch_members lost its whole body that way (N = 10^6 ran 20% slower).
inline void prefetch(const void* p) {
#if defined(__x86_64__)
  asm volatile("prefetcht0 %0" : : "m"(*static_cast<const char*>(p)));
#else
  __builtin_prefetch(p, 1, 3);
#endif
}

// Seconds on the steady clock (any origin), for the prefetch tuner.
double clock_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

Simulation::Simulation(std::vector<Disk> disks, double diameter, const Boundaries& box,
                       CollisionRule rule, double cell_occupancy)
    : disks_(std::move(disks)),
      diameter_(diameter),
      sigma2_(diameter * diameter),
      box_(box),
      rule_(rule),
      occupancy_(cell_occupancy) {
  const std::size_t n = disks_.size();
  kin_.resize(n);
  ev_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    Disk& d = disks_[k];
    d.t = 0.0;
    d.count = 0;
    kin_[k] = Kin{d.x, d.y, d.vx, d.vy};  // engine clock 0: x0 is the position
    ev_[k] = Ev{kNever, -1, 0, 0, -1, kNone, static_cast<std::int32_t>(k)};
  }
  kernel_ = default_pair_kernel();
  set_prefetch(default_prefetch());
  wall_faces_ = (box_.periodic_x ? 0u : 3u) | (box_.periodic_y ? 0u : 12u);
  if (std::holds_alternative<TcRestitution>(rule_)) last_collision_.assign(n, -kNever);
  regrid_uniform();
}

PairKernel Simulation::widest_pair_kernel() {
#if HARDSHOCK_X86
  if (__builtin_cpu_supports("avx512f")) return PairKernel::kAvx512;
  if (__builtin_cpu_supports("avx2")) return PairKernel::kAvx2;
#endif
  return PairKernel::kBaseline;
}

PairKernel Simulation::default_pair_kernel() {
  PairKernel k = widest_pair_kernel();
  if (const char* cap = std::getenv("HARDSHOCK_PAIR_KERNEL")) {
    const std::string_view v(cap);
    k = std::min(k, v == "avx512" ? PairKernel::kAvx512
                    : v == "avx2" ? PairKernel::kAvx2
                                  : PairKernel::kBaseline);
  }
  return k;
}

PairKernel Simulation::set_pair_kernel(PairKernel k) {
  kernel_ = std::min(k, widest_pair_kernel());
  return kernel_;
}

Prefetch Simulation::default_prefetch() {
  if (const char* env = std::getenv("HARDSHOCK_PREFETCH")) {
    const std::string_view v(env);
    if (v == "near") return Prefetch::kNear;
    if (v == "light") return Prefetch::kLight;
    if (v == "deep") return Prefetch::kDeep;
  }
  return Prefetch::kAuto;
}

void Simulation::set_prefetch(Prefetch p, const PrefetchTuner::Spans& spans) {
  prefetch_ = p;
  tuner_ = PrefetchTuner(spans);
  depth_ = p == Prefetch::kAuto ? tuner_.depth() : p;
  tune_mark_ = p == Prefetch::kAuto ? events_total_ + tuner_.span_events() : ~std::uint64_t{0};
}

void Simulation::tune_prefetch() {
  tuner_.end_span(clock_seconds());
  const Prefetch next = tuner_.depth();
  if (next != depth_) {
    // A fresh pipeline for the new depth: the walk and the ids it left behind may be far from
    // the coming events after an epoch at another depth.
    ahead_ = ahead2_ = ahead3_ = -1;
    queue_.restart_walk();
  }
  depth_ = next;
  tune_mark_ = events_total_ + tuner_.span_events();
}

// ---------------------------------------------------------------- neighbour grid ----------

void Simulation::place_in_grid() {
  grid_.reset_membership(kin_.size());
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(kin_.size()); ++i) {
    const Kin& a = kin_[i];
    ev_[i].cell = grid_.locate(grid_x_at(a), y_at(a));
    grid_.insert(i, ev_[i].cell);
  }
  resort();
  refresh_stamps();  // every prediction afresh, the stamps restarted with them
  rebuilt_events_ = events_total_;
  rebuilt_now_ = now_;
  rebuilt_origin_ = origin_;
  rebuild_pending_ = false;
}

void Simulation::regrid_uniform() {
  grid_x_ = grid_u_ = 0.0;
  const GridGeometry g{box_.lx, box_.ly, box_.periodic_x, box_.periodic_y, diameter_};
  const double n = static_cast<double>(kin_.size()) / (box_.lx * box_.ly);
  const double occ =
      occupancy_ > 0 ? occupancy_ : CellGrid::auto_occupancy(0.25 * std::numbers::pi * n * sigma2_);
  grid_.build_uniform(g, n > 0 ? std::sqrt(occ / n) : box_.lx);
  rebuilt_bin_ = 0.0;
  set_wall_reach();
  place_in_grid();
}

void Simulation::regrid_profile(double bin) {
  // In the piston frame (a periodic x axis has no piston: the grid stays at rest). The grid
  // spans [piston now, lx]; afterwards the far wall only comes closer in this frame.
  double lx = box_.lx;
  if (box_.periodic_x) {
    grid_x_ = grid_u_ = 0.0;
  } else {
    grid_u_ = box_.piston_u;
    grid_x_ = box_.piston_position(0.0);
    lx = box_.lx - box_.piston_position(now_);
  }
  const GridGeometry g{lx, box_.ly, box_.periodic_x, box_.periodic_y, diameter_};
  const auto nbins = std::max<std::size_t>(1, static_cast<std::size_t>(lx / bin));
  std::vector<std::int64_t> counts(nbins, 0);
  // The gas's motion through the grid per bin: sum |v_x| and sum |v_y| in the grid frame.
  std::vector<double> sum_vx(nbins, 0.0), sum_vy(nbins, 0.0);
  for (const Kin& a : kin_) {
    const auto b = std::clamp<std::int64_t>(static_cast<std::int64_t>(grid_x_at(a) / lx * nbins), 0,
                                            static_cast<std::int64_t>(nbins) - 1);
    ++counts[b];
    sum_vx[b] += std::abs(a.vx - grid_u_);
    sum_vy[b] += std::abs(a.vy);
  }
  std::vector<double> ratio(nbins, 1.0);
  for (std::size_t b = 0; b < nbins; ++b)
    if (sum_vy[b] > 0) ratio[b] = sum_vx[b] / sum_vy[b];
  std::vector<double> edges, sizes, aspects;
  CellGrid::choose_layout(g, counts, ratio, occupancy_, edges, sizes, aspects);
  grid_.build_slabs(g, edges, sizes, aspects);
  rebuilt_bin_ = bin;
  set_wall_reach();
  place_in_grid();
}

// Renumbers the disks in cell order, so that disks near in space are near in memory. Only
// internal indices change: the caller's view (disks_, in the caller's order) is untouched.
namespace {
// Moves element i of v to new_of_old[i], in place (following the permutation's cycles).
template <class V>
void permute_in_place(V& v, const std::vector<std::int32_t>& new_of_old, std::vector<bool>& done) {
  done.assign(v.size(), false);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (done[i]) continue;
    auto cur = v[i];
    for (auto j = static_cast<std::size_t>(new_of_old[i]); j != i;
         j = static_cast<std::size_t>(new_of_old[j])) {
      std::swap(cur, v[j]);
      done[j] = true;
    }
    v[i] = cur;
    done[i] = true;
  }
}
}  // namespace

void Simulation::resort() {
  const auto n = static_cast<std::int32_t>(kin_.size());
  next_resort_ = events_total_ + kResortEventsPerDisk * static_cast<std::uint64_t>(std::max(n, 1));
  std::vector<std::int32_t> new_of_old(n);
  std::vector<std::int32_t> ids;
  std::int32_t k = 0;
  bool identity = true;
  for (std::int32_t c = 0; c < grid_.num_cells(); ++c) {
    // Within a cell keep the previous relative order (deterministic, and mostly a no-op).
    ids.clear();
    grid_.for_each_member(c, [&](std::int32_t j) { ids.push_back(j); });
    std::sort(ids.begin(), ids.end());
    for (const std::int32_t i : ids) {
      identity = identity && i == k;
      new_of_old[i] = k++;
    }
  }
  if (k != n) throw std::logic_error("Simulation::resort: a disk is in no cell");
  if (identity) return;
  // In place (no second copy of the state), then every stored index is renamed.
  std::vector<bool> done;
  permute_in_place(kin_, new_of_old, done);
  permute_in_place(ev_, new_of_old, done);
  if (!last_collision_.empty()) permute_in_place(last_collision_, new_of_old, done);
  for (Ev& e : ev_)
    if (e.partner >= 0) e.partner = new_of_old[e.partner];
  grid_.relabel(new_of_old);
  queue_.permute(new_of_old);
  ahead_ = ahead2_ = ahead3_ = -1;
}

// ---------------------------------------------------------------- predictions ----------

void Simulation::wall_time(const Kin& a, unsigned faces, double& t, int& face) const {
  const double r = 0.5 * diameter_;
  const double x = x_at(a), y = y_at(a);
  t = kNever;
  face = -1;
  if (faces & 1u) {
    const double w = a.vx - box_.piston_u;  // velocity relative to the piston
    if (w < 0.0) {
      const double gap = x - r - box_.piston_position(now_);
      const double tt = now_ + std::max(0.0, gap) / -w;
      if (tt < t) {
        t = tt;
        face = 0;
      }
    }
  }
  if ((faces & 2u) && a.vx > 0.0) {
    const double tt = now_ + std::max(0.0, box_.lx - r - x) / a.vx;
    if (tt < t) {
      t = tt;
      face = 1;
    }
  }
  if ((faces & 4u) && a.vy < 0.0) {
    const double tt = now_ + std::max(0.0, y - r) / -a.vy;
    if (tt < t) {
      t = tt;
      face = 2;
    }
  } else if ((faces & 8u) && a.vy > 0.0) {
    const double tt = now_ + std::max(0.0, box_.ly - r - y) / a.vy;
    if (tt < t) {
      t = tt;
      face = 3;
    }
  }
}

// A wall a cell's faces do not touch is beyond one of them, at least a cell width (>= d) from
// the disk's centre, which meets it only r from it: the disk crosses that face first, so that
// wall's time is later than the crossing and can never be the event (round-off is 14 orders
// below that margin). That holds for the y walls (every grid spans [0, ly]) and for an x wall
// at the grid's edge: the piston in a piston-frame grid, both walls in a grid at rest over
// [0, lx]. A wall moving through the grid (the far wall in the piston frame, the piston in a
// grid at rest) may be met from any cell.
void Simulation::set_wall_reach() {
  open_walls_ = 3u;
  if (box_.periodic_x) return;
  const double tol = 1e-9 * box_.lx;
  const double left = grid_origin(), right = left + grid_.geometry().lx;
  if (grid_u_ == box_.piston_u && std::abs(box_.piston_position(now_) - left) <= tol)
    open_walls_ &= ~1u;
  if (grid_u_ == 0.0 && std::abs(right - box_.lx) <= tol) open_walls_ &= ~2u;
}

// Scans the given neighbour images of a cell (of class k) for the earliest collision of disk i
// (at now_), improving its cached pair. Branch-free: the candidates are gathered first (whole
// slot blocks are copied and the write position advanced by the count, so no per-cell branch),
// then every candidate's collision time is computed and masked, so the outcome of one pair test
// never stalls the pipeline and the loads of all candidates can be in flight at once.
void Simulation::scan(std::int32_t i, std::int32_t cell, const CellGrid::CellClass& k,
                      std::span<const CellGrid::Image> images, bool shifted) {
  const int lc = grid_.log_capacity();
  // (A crowded cell adds its spilled members, once per image: in a small periodic box one cell
  // can be several of the images.)
  const std::size_t need = ((images.size() + 1) << lc) + 8 + (images.size() + 1) * grid_.spilled();
  if (cand_.size() < need) {
    cand_.resize(need);
    cand_img_.resize(need);
  }
  // Only kernels that apply periodic shifts read the image tags (the vector ones without shifts
  // do not).
  const bool tags = shifted || kernel_ == PairKernel::kBaseline;
  // Images count from the cell, or (cells next to a slab interface) some from its anchors.
  auto gather_from = [&](const auto base) -> std::size_t {
    switch (lc * 2 + (tags ? 1 : 0)) {
      case 2:
        return gather<2, false>(base, images);
      case 3:
        return gather<2, true>(base, images);
      case 4:
        return gather<4, false>(base, images);
      case 5:
        return gather<4, true>(base, images);
      case 6:
        return gather<8, false>(base, images);
      case 7:
        return gather<8, true>(base, images);
      case 8:
        return gather<16, false>(base, images);
      case 9:
        return gather<16, true>(base, images);
      default:
        return gather_any(base, images);
    }
  };
  const std::size_t n = k.anchors == 0 ? gather_from(cell) : gather_from(grid_.origins(cell, k));
  // Pad to a whole number of vector lanes with the disk itself. The disk never hits itself
  // (nor any image of itself): zero relative velocity makes b = r.g exactly 0, and only b < 0
  // approaches, so no lane needs a self mask.
  for (std::size_t k = 0; k < 8; ++k) {
    cand_[n + k] = i;
    cand_img_[n + k] = 0;
  }
  profile_.pair_tests += n;
  Ev& e = ev_[i];
  double best = e.pair_time;
  // (Off x86 the kernel is always the baseline. Images without a periodic shift are the common
  // case: those kernels skip the shifts; the eight-lane one exists only for them, the few
  // shifted scans at periodic edges take four.)
  // The tagged kernels read each candidate's shift through its image's tag: the images' shifts,
  // laid out by tag.
  if (tags) {
    if (shifts_.size() < images.size()) shifts_.resize(images.size());
    for (std::size_t m = 0; m < images.size(); ++m) shifts_[m] = grid_.offset(images[m]);
  }
  const std::size_t found = kernel_ == PairKernel::kAvx512 && !shifted ? earliest_avx512(i, n, best)
                            : kernel_ != PairKernel::kBaseline
                                ? earliest_avx2(i, n, shifts_.data(), shifted, best)
                                : earliest(i, n, shifts_.data(), best);
  if (found < n) {
    const std::int32_t partner = cand_[found];
    e.pair_time = best;
    e.partner = partner;
    e.predicted = stamp_;
  }
}

template <std::size_t K, bool kTags, class Base>
std::size_t Simulation::gather(const Base base, std::span<const CellGrid::Image> images) {
  std::int32_t* const cand = cand_.data();
  std::uint16_t* const cimg = cand_img_.data();
  const std::int32_t* const slots = grid_.slot_data();
  const std::uint16_t* const count = grid_.count_data();
  // Whole blocks of up to 8 slots are copied unconditionally; bigger blocks only as far as
  // they are used (rarely more than 8).
  constexpr std::size_t kCopy = K < 8 ? K : 8;
  std::size_t n = 0;
  for (std::size_t m = 0; m < images.size(); ++m) {
    const std::int32_t c = CellGrid::image_cell(base, images[m]);
    const std::int32_t* blk = slots + static_cast<std::size_t>(c) * K;
    const std::size_t cnt = count[c];
    std::memcpy(cand + n, blk, kCopy * sizeof(std::int32_t));
    const auto tag = static_cast<std::uint16_t>(m);
    if (kTags)
      for (std::size_t k = 0; k < kCopy; ++k) cimg[n + k] = tag;
    if (K > kCopy && cnt > kCopy) {
      std::memcpy(cand + n + kCopy, blk + kCopy, (K - kCopy) * sizeof(std::int32_t));
      if (kTags)
        for (std::size_t k = kCopy; k < K; ++k) cimg[n + k] = tag;
    }
    if (cnt > K) [[unlikely]] {  // a crowded cell: its members beyond the block
      grid_.copy_spilled(c, cand + n + K);
      if (kTags)
        for (std::size_t k = K; k < cnt; ++k) cimg[n + k] = tag;
    }
    n += cnt;
  }
  return n;
}

template <class Base>
std::size_t Simulation::gather_any(const Base base, std::span<const CellGrid::Image> images) {
  std::size_t n = 0;
  for (std::size_t m = 0; m < images.size(); ++m) {
    grid_.for_each_member(CellGrid::image_cell(base, images[m]), [&](std::int32_t j) {
      cand_[n] = j;
      cand_img_[n++] = static_cast<std::uint16_t>(m);
    });
  }
  return n;
}

// The earliest collision of disk i (at now_) among the n gathered candidates: returns the index
// of the first candidate reaching it if that is strictly earlier than `best` (then updated),
// else n. Candidates are tested in vector groups; a group with no approaching hit skips the
// root. The vector paths do the same IEEE operations in the same order on every lane, so the
// result is bit-identical whatever the vector width (no FMA anywhere).
//
// For a pair at relative position r = r0 + g t (r0 = x0_i - x0_j - image shift, g = v_i - v_j):
// r(now) = r0 + g now, b = r.g, c = r.r - d^2, disc = b^2 - g^2 c. Bannerman et al. (2014): an
// approaching pair found (slightly) overlapped collides now, so round-off can never let disks
// pass through each other; otherwise the stable root now + c / (sqrt(disc) - b). Receding pairs
// (b >= 0) and misses (disc <= 0) never collide.
std::size_t Simulation::earliest(std::int32_t i, std::size_t n, const CellGrid::Offset* img,
                                 double& best) const {
  const Kin& a = kin_[i];
  const std::int32_t* const cand = cand_.data();
  const std::uint16_t* const cimg = cand_img_.data();
  const Kin* const kin = kin_.data();
#if HARDSHOCK_X86
  const __m128d now = _mm_set1_pd(now_), s2 = _mm_set1_pd(sigma2_), zero = _mm_setzero_pd();
  const __m128d never = _mm_set1_pd(kNever);
  const __m128d ax0 = _mm_set1_pd(a.x0), ay0 = _mm_set1_pd(a.y0);
  const __m128d avx = _mm_set1_pd(a.vx), avy = _mm_set1_pd(a.vy);
  __m128d lane_best = never;
  __m128i lane_k = _mm_set1_epi64x(-1);
  for (std::size_t k = 0; k < n; k += 2) {
    const std::int32_t j0 = cand[k], j1 = cand[k + 1];
    const Kin& b0 = kin[j0];
    const Kin& b1 = kin[j1];
    const CellGrid::Offset& m0 = img[cimg[k]];
    const CellGrid::Offset& m1 = img[cimg[k + 1]];
    const __m128d p0 = _mm_load_pd(&b0.x0), p1 = _mm_load_pd(&b1.x0);    // x0, y0
    const __m128d v0 = _mm_load_pd(&b0.vx), v1 = _mm_load_pd(&b1.vx);    // vx, vy
    const __m128d s0 = _mm_loadu_pd(&m0.sx), s1 = _mm_loadu_pd(&m1.sx);  // sx, sy
    const __m128d bx = _mm_unpacklo_pd(p0, p1), by = _mm_unpackhi_pd(p0, p1);
    const __m128d bvx = _mm_unpacklo_pd(v0, v1), bvy = _mm_unpackhi_pd(v0, v1);
    const __m128d sx = _mm_unpacklo_pd(s0, s1), sy = _mm_unpackhi_pd(s0, s1);
    const __m128d dvx = _mm_sub_pd(avx, bvx), dvy = _mm_sub_pd(avy, bvy);
    const __m128d dx = _mm_add_pd(_mm_sub_pd(_mm_sub_pd(ax0, sx), bx), _mm_mul_pd(dvx, now));
    const __m128d dy = _mm_add_pd(_mm_sub_pd(_mm_sub_pd(ay0, sy), by), _mm_mul_pd(dvy, now));
    const __m128d bdot = _mm_add_pd(_mm_mul_pd(dx, dvx), _mm_mul_pd(dy, dvy));
    const __m128d c = _mm_sub_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), s2);
    const __m128d v2 = _mm_add_pd(_mm_mul_pd(dvx, dvx), _mm_mul_pd(dvy, dvy));
    const __m128d disc = _mm_sub_pd(_mm_mul_pd(bdot, bdot), _mm_mul_pd(v2, c));
    const __m128d hit = _mm_and_pd(_mm_cmplt_pd(bdot, zero), _mm_cmpgt_pd(disc, zero));
    // No approaching hit in either lane: both would be +inf, skip the root (exact).
    if (_mm_movemask_pd(hit) == 0) continue;
    const __m128d root =
        _mm_add_pd(now, _mm_div_pd(c, _mm_sub_pd(_mm_sqrt_pd(_mm_max_pd(disc, zero)), bdot)));
    const __m128d overlapped = _mm_cmple_pd(c, zero);
    const __m128d t = _mm_or_pd(_mm_and_pd(overlapped, now), _mm_andnot_pd(overlapped, root));
    const __m128d tt = _mm_or_pd(_mm_and_pd(hit, t), _mm_andnot_pd(hit, never));
    const __m128d better = _mm_cmplt_pd(tt, lane_best);
    lane_best = _mm_or_pd(_mm_and_pd(better, tt), _mm_andnot_pd(better, lane_best));
    const __m128i kk = _mm_set_epi64x(static_cast<long long>(k + 1), static_cast<long long>(k));
    const __m128i bm = _mm_castpd_si128(better);
    lane_k = _mm_or_si128(_mm_and_si128(bm, kk), _mm_andnot_si128(bm, lane_k));
  }
  double tb2[2];
  long long kb2[2];
  _mm_storeu_pd(tb2, lane_best);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(kb2), lane_k);
  // The first candidate (lowest index; an empty lane, k = -1, compares as the largest) with the
  // smallest time, as a sequential scan finds it.
  const auto k0 = static_cast<std::uint64_t>(kb2[0]), k1 = static_cast<std::uint64_t>(kb2[1]);
  const int lane = (tb2[1] < tb2[0]) | ((tb2[1] == tb2[0]) & (k1 < k0));
  const bool take = tb2[lane] < best;  // an empty lane holds +inf, never better
  best = take ? tb2[lane] : best;
  return take ? static_cast<std::size_t>(kb2[lane]) : n;
#else
  std::size_t found = n;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t j = cand[k];
    const CellGrid::Offset& im = img[cimg[k]];
    const Kin& b = kin[j];
    const double dvx = a.vx - b.vx, dvy = a.vy - b.vy;
    const double dx = ((a.x0 - im.sx) - b.x0) + dvx * now_;
    const double dy = ((a.y0 - im.sy) - b.y0) + dvy * now_;
    const double bdot = dx * dvx + dy * dvy;
    if (bdot >= 0.0) continue;
    const double c = dx * dx + dy * dy - sigma2_;
    const double v2 = dvx * dvx + dvy * dvy;
    const double disc = bdot * bdot - v2 * c;
    if (disc <= 0.0) continue;
    const double t = c <= 0.0 ? now_ : now_ + c / (std::sqrt(disc) - bdot);
    if (t < best) {
      best = t;
      found = k;
    }
  }
  return found;
#endif
}

#if HARDSHOCK_X86
#define HARDSHOCK_AVX2_PAIR_LOOP(SHIFT)                                                         \
  for (std::size_t k = 0; k < n; k += 4) {                                                      \
    const std::int32_t j0 = cand[k], j1 = cand[k + 1], j2 = cand[k + 2], j3 = cand[k + 3];      \
    const __m256d r0 = _mm256_load_pd(&kin[j0].x0), r1 = _mm256_load_pd(&kin[j1].x0);           \
    const __m256d r2 = _mm256_load_pd(&kin[j2].x0), r3 = _mm256_load_pd(&kin[j3].x0);           \
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);             \
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);             \
    const __m256d bx = _mm256_permute2f128_pd(t0, t2, 0x20),                                    \
                  bvx = _mm256_permute2f128_pd(t0, t2, 0x31);                                   \
    const __m256d by = _mm256_permute2f128_pd(t1, t3, 0x20),                                    \
                  bvy = _mm256_permute2f128_pd(t1, t3, 0x31);                                   \
    __m256d ax = ax0, ay = ay0;                                                                 \
    if (SHIFT) {                                                                                \
      const CellGrid::Offset& m0 = img[cimg[k]];                                                \
      const CellGrid::Offset& m1 = img[cimg[k + 1]];                                            \
      const CellGrid::Offset& m2 = img[cimg[k + 2]];                                            \
      const CellGrid::Offset& m3 = img[cimg[k + 3]];                                            \
      const __m256d s01 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&m0.sx)),    \
                                               _mm_loadu_pd(&m1.sx), 1);                        \
      const __m256d s23 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(&m2.sx)),    \
                                               _mm_loadu_pd(&m3.sx), 1);                        \
      ax = _mm256_sub_pd(ax0, _mm256_permute4x64_pd(_mm256_unpacklo_pd(s01, s23), 0xD8));       \
      ay = _mm256_sub_pd(ay0, _mm256_permute4x64_pd(_mm256_unpackhi_pd(s01, s23), 0xD8));       \
    }                                                                                           \
    const __m256d dvx = _mm256_sub_pd(avx, bvx), dvy = _mm256_sub_pd(avy, bvy);                 \
    const __m256d dx = _mm256_add_pd(_mm256_sub_pd(ax, bx), _mm256_mul_pd(dvx, now));           \
    const __m256d dy = _mm256_add_pd(_mm256_sub_pd(ay, by), _mm256_mul_pd(dvy, now));           \
    const __m256d bdot = _mm256_add_pd(_mm256_mul_pd(dx, dvx), _mm256_mul_pd(dy, dvy));         \
    const __m256d c =                                                                           \
        _mm256_sub_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), s2);         \
    const __m256d v2 = _mm256_add_pd(_mm256_mul_pd(dvx, dvx), _mm256_mul_pd(dvy, dvy));         \
    const __m256d disc = _mm256_sub_pd(_mm256_mul_pd(bdot, bdot), _mm256_mul_pd(v2, c));        \
    const __m256d hit = _mm256_and_pd(_mm256_cmp_pd(bdot, zero, _CMP_LT_OQ),                    \
                                      _mm256_cmp_pd(disc, zero, _CMP_GT_OQ));                   \
    const __m256i kcur = kk;                                                                    \
    kk = _mm256_add_epi64(kk, four);                                                            \
    /* Most groups of four hold no approaching hit: their lanes would all be +inf, so skipping  \
       the square root and division changes nothing (exact, not an approximation). */           \
    if (_mm256_movemask_pd(hit) == 0) continue;                                                 \
    const __m256d root = _mm256_add_pd(                                                         \
        now, _mm256_div_pd(c, _mm256_sub_pd(_mm256_sqrt_pd(_mm256_max_pd(disc, zero)), bdot))); \
    const __m256d t = _mm256_blendv_pd(root, now, _mm256_cmp_pd(c, zero, _CMP_LE_OQ));          \
    const __m256d tt = _mm256_blendv_pd(never, t, hit);                                         \
    const __m256d better = _mm256_cmp_pd(tt, lane_best, _CMP_LT_OQ);                            \
    lane_best = _mm256_blendv_pd(lane_best, tt, better);                                        \
    lane_k = _mm256_castpd_si256(                                                               \
        _mm256_blendv_pd(_mm256_castsi256_pd(lane_k), _mm256_castsi256_pd(kcur), better));      \
  }

// The same computation four lanes wide, for CPUs with AVX2 (chosen at run time). Without
// periodic shifts (shifted false) ax0 - 0 is ax0 exactly, so both variants agree bit for bit.
__attribute__((target("avx2"))) std::size_t Simulation::earliest_avx2(std::int32_t i, std::size_t n,
                                                                      const CellGrid::Offset* img,
                                                                      bool shifted,
                                                                      double& best) const {
  const Kin& a = kin_[i];
  const std::int32_t* const cand = cand_.data();
  const std::uint16_t* const cimg = cand_img_.data();
  const Kin* const kin = kin_.data();
  const __m256d now = _mm256_set1_pd(now_), s2 = _mm256_set1_pd(sigma2_),
                zero = _mm256_setzero_pd();
  const __m256d never = _mm256_set1_pd(kNever);
  const __m256d ax0 = _mm256_set1_pd(a.x0), ay0 = _mm256_set1_pd(a.y0);
  const __m256d avx = _mm256_set1_pd(a.vx), avy = _mm256_set1_pd(a.vy);
  __m256d lane_best = never;
  __m256i lane_k = _mm256_set1_epi64x(-1);
  __m256i kk = _mm256_set_epi64x(3, 2, 1, 0);
  const __m256i four = _mm256_set1_epi64x(4);
  // The loop twice, with and without the shift loads (a macro: the target attribute does not
  // reach into lambdas or templates).
  if (shifted) {
    HARDSHOCK_AVX2_PAIR_LOOP(true)
  } else {
    HARDSHOCK_AVX2_PAIR_LOOP(false)
  }
  // Nothing to take unless some lane beats `best` (t_min < best exactly when one does): the
  // common case, and the reduction below is the kernel's longest chain.
  if (_mm256_movemask_pd(_mm256_cmp_pd(lane_best, _mm256_set1_pd(best), _CMP_LT_OQ)) == 0) return n;
  // The first candidate (lowest index) with the smallest time: the minimum over the lanes, then
  // the smallest index among the lanes holding it (an empty lane, +inf and k = -1, only wins
  // when every lane is empty, and then nothing is taken).
  __m256d mn = _mm256_min_pd(lane_best, _mm256_permute2f128_pd(lane_best, lane_best, 1));
  mn = _mm256_min_pd(mn, _mm256_permute_pd(mn, 5));
  const __m256i at_min = _mm256_castpd_si256(_mm256_cmp_pd(lane_best, mn, _CMP_EQ_OQ));
  __m256i km = _mm256_blendv_epi8(_mm256_set1_epi64x(INT64_MAX), lane_k, at_min);
  __m256i sw = _mm256_permute4x64_epi64(km, 0x4E);
  km = _mm256_blendv_epi8(km, sw, _mm256_cmpgt_epi64(km, sw));
  sw = _mm256_shuffle_epi32(km, 0x4E);
  km = _mm256_blendv_epi8(km, sw, _mm256_cmpgt_epi64(km, sw));
  const double t_min = _mm256_cvtsd_f64(mn);
  const auto k_min = static_cast<std::size_t>(_mm_cvtsi128_si64(_mm256_castsi256_si128(km)));
  const bool take = t_min < best;
  best = take ? t_min : best;
  return take ? k_min : n;
}
#undef HARDSHOCK_AVX2_PAIR_LOOP

// Eight lanes (AVX-512F), for scans without periodic shifts. Same arithmetic as above, lane for
// lane (the project builds with -ffp-contract=off: AVX-512 brings FMA, and a fused multiply-add
// would round differently from the other kernels). Eight records are loaded as four pairs and
// transposed by two shuffle levels, which leaves the candidates in lanes in the order
// k + (0 2 1 3 4 6 5 7); the lane indices kk follow that order, and the final reduction (the
// smallest time, then the smallest candidate index) does not depend on it.
// (GCC 12's AVX-512 intrinsics pass an undefined vector as the unused masked source, which
// its -Wmaybe-uninitialized misreads.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
__attribute__((target("avx512f"))) std::size_t Simulation::earliest_avx512(std::int32_t i,
                                                                           std::size_t n,
                                                                           double& best) const {
  const Kin& a = kin_[i];
  const std::int32_t* const cand = cand_.data();
  const Kin* const kin = kin_.data();
  const __m512d now = _mm512_set1_pd(now_), s2 = _mm512_set1_pd(sigma2_),
                zero = _mm512_setzero_pd();
  const __m512d never = _mm512_set1_pd(kNever);
  const __m512d ax = _mm512_set1_pd(a.x0), ay = _mm512_set1_pd(a.y0);
  const __m512d avx = _mm512_set1_pd(a.vx), avy = _mm512_set1_pd(a.vy);
  __m512d lane_best = never;
  __m512i lane_k = _mm512_set1_epi64(-1);
  __m512i kk = _mm512_set_epi64(7, 5, 6, 4, 3, 1, 2, 0);
  const __m512i eight = _mm512_set1_epi64(8);
  // (A macro, not a lambda: the target attribute does not reach into lambdas.)
#define HARDSHOCK_AVX512_PAIR(p, q) \
  _mm512_insertf64x4(_mm512_zextpd256_pd512(_mm256_load_pd(&(p).x0)), _mm256_load_pd(&(q).x0), 1)
  for (std::size_t k = 0; k < n; k += 8) {
    // z01 = [x0 y0 vx vy] of k, then of k + 1 (128-bit lanes: xy_k, v_k, xy_k+1, v_k+1).
    const __m512d z01 = HARDSHOCK_AVX512_PAIR(kin[cand[k]], kin[cand[k + 1]]);
    const __m512d z23 = HARDSHOCK_AVX512_PAIR(kin[cand[k + 2]], kin[cand[k + 3]]);
    const __m512d z45 = HARDSHOCK_AVX512_PAIR(kin[cand[k + 4]], kin[cand[k + 5]]);
    const __m512d z67 = HARDSHOCK_AVX512_PAIR(kin[cand[k + 6]], kin[cand[k + 7]]);
    const __m512d lo0 = _mm512_unpacklo_pd(z01, z23), hi0 = _mm512_unpackhi_pd(z01, z23);
    const __m512d lo1 = _mm512_unpacklo_pd(z45, z67), hi1 = _mm512_unpackhi_pd(z45, z67);
    // Even 128-bit lanes hold positions, odd ones velocities.
    const __m512d bx = _mm512_shuffle_f64x2(lo0, lo1, 0x88),
                  bvx = _mm512_shuffle_f64x2(lo0, lo1, 0xDD);
    const __m512d by = _mm512_shuffle_f64x2(hi0, hi1, 0x88),
                  bvy = _mm512_shuffle_f64x2(hi0, hi1, 0xDD);
    const __m512d dvx = _mm512_sub_pd(avx, bvx), dvy = _mm512_sub_pd(avy, bvy);
    const __m512d dx = _mm512_add_pd(_mm512_sub_pd(ax, bx), _mm512_mul_pd(dvx, now));
    const __m512d dy = _mm512_add_pd(_mm512_sub_pd(ay, by), _mm512_mul_pd(dvy, now));
    const __m512d bdot = _mm512_add_pd(_mm512_mul_pd(dx, dvx), _mm512_mul_pd(dy, dvy));
    const __m512d c =
        _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), s2);
    const __m512d v2 = _mm512_add_pd(_mm512_mul_pd(dvx, dvx), _mm512_mul_pd(dvy, dvy));
    const __m512d disc = _mm512_sub_pd(_mm512_mul_pd(bdot, bdot), _mm512_mul_pd(v2, c));
    const __mmask8 hit =
        _mm512_cmp_pd_mask(bdot, zero, _CMP_LT_OQ) & _mm512_cmp_pd_mask(disc, zero, _CMP_GT_OQ);
    const __m512i kcur = kk;
    kk = _mm512_add_epi64(kk, eight);
    if (hit == 0) continue;  // every lane +inf: the root changes nothing (exact)
    const __m512d root = _mm512_add_pd(
        now, _mm512_div_pd(c, _mm512_sub_pd(_mm512_sqrt_pd(_mm512_max_pd(disc, zero)), bdot)));
    const __m512d t = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(c, zero, _CMP_LE_OQ), root, now);
    const __m512d tt = _mm512_mask_blend_pd(hit, never, t);
    const __mmask8 better = _mm512_cmp_pd_mask(tt, lane_best, _CMP_LT_OQ);
    lane_best = _mm512_mask_blend_pd(better, lane_best, tt);
    lane_k = _mm512_mask_blend_epi64(better, lane_k, kcur);
  }
#undef HARDSHOCK_AVX512_PAIR
  // Nothing to take unless some lane beats `best` (as in the four-lane kernel).
  if (_mm512_cmp_pd_mask(lane_best, _mm512_set1_pd(best), _CMP_LT_OQ) == 0) return n;
  const double t_min = _mm512_reduce_min_pd(lane_best);
  const __mmask8 at_min = _mm512_cmp_pd_mask(lane_best, _mm512_set1_pd(t_min), _CMP_EQ_OQ);
  const bool take = t_min < best;  // all lanes +inf (nothing found) is never better
  if (!take) return n;
  best = t_min;
  return static_cast<std::size_t>(_mm512_mask_reduce_min_epi64(at_min, lane_k));
}
#pragma GCC diagnostic pop
#else
std::size_t Simulation::earliest_avx2(std::int32_t i, std::size_t n, const CellGrid::Offset* img,
                                      bool, double& best) const {
  return earliest(i, n, img, best);
}
// Never called off x86 (widest_pair_kernel() is the baseline there).
std::size_t Simulation::earliest_avx512(std::int32_t, std::size_t, double&) const {
  throw std::logic_error("Simulation: the AVX-512 pair kernel exists only on x86-64");
}
#endif

// A cell's member count and slot block.
void Simulation::prefetch_cell(std::int32_t c) const {
  prefetch(grid_.count_data() + c);
  prefetch(grid_.slot_data() + (static_cast<std::size_t>(c) << grid_.log_capacity()));
}

void Simulation::prefetch_cells(std::int32_t cell, const CellGrid::CellClass& k,
                                std::span<const CellGrid::Image> images) const {
  if (k.anchors == 0) {
    for (const CellGrid::Image& im : images) prefetch_cell(CellGrid::image_cell(cell, im));
  } else {
    const CellGrid::Origins o = grid_.origins(cell, k);
    for (const CellGrid::Image& im : images) prefetch_cell(CellGrid::image_cell(o, im));
  }
}

// The records of the members of those cells (their slot blocks must be in cache already).
void Simulation::prefetch_members(std::int32_t cell, const CellGrid::CellClass& k,
                                  std::span<const CellGrid::Image> images) const {
  if (k.anchors == 0)
    prefetch_members_from(cell, images);
  else
    prefetch_members_from(grid_.origins(cell, k), images);
}

template <class Base>
void Simulation::prefetch_members_from(const Base base,
                                       std::span<const CellGrid::Image> images) const {
  const std::int32_t* const slots = grid_.slot_data();
  const std::uint16_t* const count = grid_.count_data();
  const int lc = grid_.log_capacity();
  for (const CellGrid::Image& im : images) {
    const std::int32_t c = CellGrid::image_cell(base, im);
    const std::int32_t* blk = slots + (static_cast<std::size_t>(c) << lc);
    const std::size_t n = std::min<std::size_t>(count[c], std::size_t{1} << lc);
    for (std::size_t q = 0; q < n; ++q) prefetch(&kin_[blk[q]]);
  }
}

// The images the pending event of a disk (its record e) will scan: the fresh ones of a crossing
// (relative to the cell being left, as in scan), all of them otherwise.
std::span<const CellGrid::Image> Simulation::pending_images(const Ev& e,
                                                            const CellGrid::CellClass& k) const {
  return (e.pending & 3u) == kCross ? grid_.fresh_images(k, e.pending >> 2) : grid_.images(k);
}

// The prefetch pipeline for an event of disk j a few pops away, one stage per event:
//   1 (loop)          j's records and queue node
//   2 cell record     the record of j's cell (its class and column: what stage 3 reads to
//                     find the neighbour cells) and, for a pair or a crossing, the partner's
//                     bookkeeping (the stale test reads it; without it a crossing at N = 10^6
//                     spent most of its time waiting for that line)
//   3 neighbourhood   the cells j will scan (for a crossing also the cell entered and j's slot);
//                     for a pair the partner's position record and the observer's per-disk
//                     records of the two disks (CollisionObserver::per_disk)
//   4 candidates      the records of the disks in j's cells
// Each stage reads only what an earlier stage fetched, so none of them stalls. (Fetching the
// partner's cells, candidates and queue neighbours as well measured no faster at N = 10^6.)
// The walk's event pops 1-25 events after it is reached (the mode 11, in the headline and the
// wide channel alike; 7-8% within 3 events), so for all but those the stages, 1, 2 and 3
// events after the walk, finish before it pops. Spacing them out does not pay: neighbourhood
// and candidates 2 and 4 events after the walk 1.035x slower, 4 and 7 1.074x (the wide channel
// to 6 tau1, deep, 4 pairs each, 2026-12-25).
void Simulation::prefetch_cell_record(std::int32_t j) const {
  const Ev& e = ev_[j];
  prefetch(grid_.info_address(e.cell));
  if (e.partner >= 0 && (e.pending & 3u) != kWall) prefetch(&ev_[e.partner]);
}

void Simulation::prefetch_neighbourhood(std::int32_t j) const {
  const Ev& e = ev_[j];
  const int kind = e.pending & 3u;
  if (kind == kCross) {
    const CellGrid::CellClass& k = grid_.cell_class(e.cell);
    const std::int32_t next = e.cell + k.step[e.pending >> 2];
    prefetch_cell(e.cell);
    prefetch_cell(next);
    prefetch(grid_.slot_address(j));
    prefetch(grid_.info_address(next));
  } else if (kind == kPair) {
    prefetch(&kin_[e.partner]);
    prefetch(&ev_[e.partner]);  // (again: the next event, peek(1), comes here directly)
    if (observed_.base != nullptr) {
      prefetch(observed_.base + static_cast<std::size_t>(e.orig) * observed_.stride);
      prefetch(observed_.base + static_cast<std::size_t>(ev_[e.partner].orig) * observed_.stride);
    }
  }
  const CellGrid::CellClass& k = grid_.cell_class(e.cell);
  prefetch_cells(e.cell, k, pending_images(e, k));
}

void Simulation::prefetch_candidates(std::int32_t j) const {
  const Ev& e = ev_[j];
  const CellGrid::CellClass& k = grid_.cell_class(e.cell);
  prefetch_members(e.cell, k, pending_images(e, k));
}

void Simulation::predict(std::int32_t i) {
  Ev& e = ev_[i];
  e.pair_time = kNever;
  e.partner = -1;
  e.predicted = 0;
  const std::int32_t cell = e.cell;
  const CellGrid::CellClass& k = grid_.cell_class(cell);
  ++profile_.full_scans;
  scan(i, cell, k, grid_.images(k), k.shifted & 1u);
  schedule(i);
}

void Simulation::schedule(std::int32_t i) {
  const Kin& a = kin_[i];
  Ev& e = ev_[i];
  double t = e.pair_time;
  std::uint8_t p = e.partner >= 0 ? kPair : kNone;
  const CellGrid::CellClass& k = grid_.cell_class(e.cell);
  // Only the walls this disk may meet before it leaves its cell (set_wall_reach): the others
  // are later than the crossing, so leaving them out changes no event.
  if (const unsigned faces = wall_faces_ & (k.blocked | open_walls_)) {
    double tw;
    int fw;
    wall_time(a, faces, tw, fw);
    if (tw < t) {
      t = tw;
      p = static_cast<std::uint8_t>(kWall | (fw << 2));
    }
  }
  // Cell crossing, at the absolute time x0 + vx t = bound; outer faces of walled axes are
  // handled by the wall events.
  // (x in the grid frame: x0 - grid_x_ + (vx - grid_u_) t.)
  const double gvx = a.vx - grid_u_;
  const bool right = gvx > 0.0, up = a.vy > 0.0;
  double xb, yb;
  grid_.exit_bounds(e.cell, right, up, xb, yb);
  double tc = kNever;
  int fc = 0;
  const int fx = right ? 1 : 0, fy = up ? 3 : 2;
  if (gvx != 0.0 && !((k.blocked >> fx) & 1u)) {
    tc = std::max(now_, (xb - (a.x0 - grid_x_)) / gvx);
    fc = fx;
  }
  if (a.vy != 0.0 && !((k.blocked >> fy) & 1u)) {
    const double tt = std::max(now_, (yb - a.y0) / a.vy);
    if (tt < tc) {
      tc = tt;
      fc = fy;
    }
  }
  if (tc < t) {
    t = tc;
    p = static_cast<std::uint8_t>(kCross | (fc << 2));
  }
  e.pending = p;
  queue_.update(i, p == kNone ? kNever : t);
}

void Simulation::predict_all() {
  const auto n = static_cast<std::int32_t>(kin_.size());
  ++stamp_;  // after every change so far, before every later one
  // First pass on a provisional queue to learn the event times, then size the calendar. The
  // provisional width is tiny: every event lands in the overflow list, O(1) each.
  queue_.reset(kin_.size(), now_, 1e-300, queue_spans_);
  // The event rate is sum 1/dt over the disks (harmonic, not n / mean dt: in a shock the dense
  // gas by the piston sets the rate while the dilute gas ahead dominates the mean dt, and a
  // width from the mean would put thousands of events in a bucket until the window re-tunes).
  double rate = 0.0;
  for (std::int32_t i = 0; i < n; ++i) {
    predict(i);
    const double dt = queue_.time(i) - now_;
    if (dt > 0 && dt < kNever) rate += 1.0 / dt;
  }
  const double width = rate > 0 ? std::max(1e-300, CalendarQueue::kEventsPerBucket / rate) : 1.0;
  std::vector<double> times(n);
  for (std::int32_t i = 0; i < n; ++i) times[i] = queue_.time(i);
  queue_.reset(kin_.size(), now_, width, queue_spans_);
  for (std::int32_t i = 0; i < n; ++i)
    if (times[i] < kNever) queue_.update(i, times[i]);
}

// ---------------------------------------------------------------- executions ----------

template <class Rule>
void Simulation::execute_pair(const Rule& rule, std::int32_t i) {
  Ev& ea = ev_[i];
  const std::int32_t j = ea.partner;
  Ev& eb = ev_[j];
  if (eb.changed > ea.predicted) {  // the partner changed course since: stale
    ++counters_.stale_events;
    predict(i);
    return;
  }
  Kin& a = kin_[i];
  Kin& b = kin_[j];
  const double xa = x_at(a), ya = y_at(a), xb = x_at(b), yb = y_at(b);
  double dx = xa - xb, dy = ya - yb;
  min_image(dx, dy);
  // The periodic image shift, and the approach test in exactly the predictor's arithmetic
  // (scan): predict and execute must agree on "approaching", or a pair predicted at `now`
  // would be re-predicted at `now` forever without an impact (a livelock).
  const double sx = (xa - xb) - dx, sy = (ya - yb) - dy;
  auto approach = [&](const Kin& p, const Kin& q) {
    const double dvx = p.vx - q.vx, dvy = p.vy - q.vy;
    const double ex = ((p.x0 - sx) - q.x0) + dvx * now_;
    const double ey = ((p.y0 - sy) - q.y0) + dvy * now_;
    return ex * dvx + ey * dvy;
  };
  const double inv = 1.0 / std::sqrt(dx * dx + dy * dy);
  const double nx = dx * inv, ny = dy * inv;
  const double bdot = approach(a, b);
  const double gn = std::min((a.vx - b.vx) * nx + (a.vy - b.vy) * ny, bdot < 0.0 ? -0.0 : 0.0);
  if (bdot < 0.0) {
    ImpactContext ctx{now_, 0.0, 0.0};
    if (!last_collision_.empty()) {
      ctx.last_i = last_collision_[i];
      ctx.last_j = last_collision_[j];
      last_collision_[i] = last_collision_[j] = now_;
    }
    const Impact im = rule(-gn, ctx);
    double vxa = a.vx, vya = a.vy, vxb = b.vx, vyb = b.vy;
    const double lost = apply_impact(vxa, vya, vxb, vyb, nx, ny, gn, im.restitution);
    set_velocity(a, xa, ya, vxa, vya);
    set_velocity(b, xb, yb, vxb, vyb);
    // An elastic impulse below the velocities' round-off leaves the pair approaching in the
    // predictor's arithmetic; kick it apart by the smallest representable amount instead (the
    // energy change, ~1e-16 u_rms1^2, is counted in roundoff_kicks). Inelastic impacts are left
    // alone: their endless repetition is inelastic collapse, which the cooling guard reports.
    for (double kick = 4.0 * std::numeric_limits<double>::epsilon() *
                       std::max({1.0, std::abs(vxa), std::abs(vya), std::abs(vxb), std::abs(vyb)});
         im.restitution == 1.0 && approach(a, b) < 0.0; kick *= 2.0) {
      vxa += kick * nx;
      vya += kick * ny;
      vxb -= kick * nx;
      vyb -= kick * ny;
      set_velocity(a, xa, ya, vxa, vya);
      set_velocity(b, xb, yb, vxb, vyb);
      ++counters_.roundoff_kicks;
    }
    const double impulse = 0.5 * (1.0 + im.restitution) * -gn;
    ++counters_.collisions;
    counters_.activated_collisions += im.activated ? 1 : 0;
    counters_.energy_dissipated += lost;
    counters_.virial += diameter_ * impulse;
    if (observer_) {
      const double half = 0.5 * diameter_;
      observer_->on_pair({origin_ + now_, xb + nx * half, yb + ny * half, -gn, im.restitution,
                          im.activated, lost, impulse, ea.orig, eb.orig});
    }
  } else {
    ++profile_.receding;
  }
  ea.changed = eb.changed = stamp_;
  predict(i);
  predict(j);
}

void Simulation::execute_wall(std::int32_t i, int face) {
  Kin& a = kin_[i];
  const double x = x_at(a), y = y_at(a);
  double vx = a.vx, vy = a.vy;
  if (face == 0) {
    // Elastic in the piston frame: u' = 2 u_p - u.
    const double before = vx;
    vx = 2.0 * box_.piston_u - vx;
    counters_.piston_work += 0.5 * (vx * vx - before * before);
    ++counters_.piston_collisions;
  } else {
    if (face == 1)
      vx = -vx;
    else
      vy = -vy;
    ++counters_.wall_collisions;
  }
  set_velocity(a, x, y, vx, vy);
  ev_[i].changed = stamp_;
  predict(i);
}

void Simulation::execute_crossing(std::int32_t i, int face) {
  Kin& a = kin_[i];
  Ev& e = ev_[i];
  bool wrapped = false;
  const std::int32_t old_cell = e.cell;
  const std::int32_t next = grid_.step_across(old_cell, face, y_at(a), wrapped);
  if (next == CellGrid::kNone) {  // cannot happen: outer faces are never scheduled
    predict(i);
    return;
  }
  if (wrapped) {
    if (face == 0)
      a.x0 += box_.lx;
    else if (face == 1)
      a.x0 -= box_.lx;
    else if (face == 2)
      a.y0 += box_.ly;
    else
      a.y0 -= box_.ly;
  }
  grid_.erase(i, old_cell);
  grid_.insert(i, next);
  e.cell = next;
  ++counters_.cell_crossings;
  if (e.partner >= 0 && ev_[e.partner].changed > e.predicted) {
    ++profile_.crossing_repredictions;
    predict(i);  // the cached pair is stale: start over
    return;
  }
  // Only the images that were not neighbours before can hold new partners.
  const CellGrid::CellClass& k = grid_.cell_class(old_cell);
  ++profile_.fresh_scans;
  scan(i, old_cell, k, grid_.fresh_images(k, face), (k.shifted >> (1 + face)) & 1u);
  schedule(i);
}

// ---------------------------------------------------------------- the loop ----------

template <class Rule>
void Simulation::loop(const Rule& rule, double t_end, std::span<SystemEvent* const> sys) {
  // The prefetch tuner counts the time of particle events only: not the caller's time between
  // runs, not system events, not the O(N) upkeep (re-sorts, rebases, stamp refreshes). Whether
  // it tunes is read afresh each time (a system event may call set_prefetch).
  auto untimed = [this](auto&& work) {
    if (prefetch_ == Prefetch::kAuto) tuner_.pause(clock_seconds());
    work();
    if (prefetch_ == Prefetch::kAuto) tuner_.resume(clock_seconds());
  };
  if (prefetch_ == Prefetch::kAuto) tuner_.resume(clock_seconds());
  for (;;) {
    double t_sys = kNever;
    SystemEvent* next_sys = nullptr;
    for (SystemEvent* s : sys) {
      const double ts = s->next_time();
      if (ts < t_sys) {
        t_sys = ts;
        next_sys = s;
      }
    }
    const double t_stop = std::min(t_end, t_sys);
    // Particle events up to the next system event or the end; the clock is rebased on the way
    // whenever it has run far from zero.
    for (;;) {
      const double t_stop_local = t_stop - origin_;
      const double t_rebase = std::min(t_stop_local, kRebaseAfter);
      for (;;) {
        const std::int32_t i = queue_.top();
        if (i < 0) break;
        const double t = queue_.time(i);
        if (t > t_rebase) break;
        if (depth_ != Prefetch::kNear) {
          // Light and deep: fetch ahead what the coming events will touch. The walk through the
          // buckets ahead yields events a few pops away: their records now, their cell records
          // at the next event (once the records have arrived), and (deep only) their neighbour
          // cells and candidates at the two events after; and the next event's neighbour cells.
          const std::int32_t n2 = queue_.walk_ahead();
          if (n2 >= 0) {
            prefetch(&kin_[n2]);
            prefetch(&ev_[n2]);
            prefetch(queue_.node_address(n2));
          }
          if (depth_ == Prefetch::kDeep) {
            if (ahead3_ >= 0) prefetch_candidates(ahead3_);
            if (ahead2_ >= 0) prefetch_neighbourhood(ahead2_);
          }
          if (ahead_ >= 0) prefetch_cell_record(ahead_);
          ahead3_ = ahead2_;
          ahead2_ = ahead_;
          ahead_ = n2;
          const std::int32_t n1 = queue_.peek(1);
          if (n1 >= 0) prefetch_neighbourhood(n1);
        } else {
          // The next event's disk is most likely the runner-up of the current block.
          const std::int32_t nx = queue_.runner_up();
          prefetch(&kin_[nx < 0 ? i : nx]);
          prefetch(&ev_[nx < 0 ? i : nx]);
        }
        now_ = t;
        ++counters_.events;
        ++stamp_;
        const std::uint8_t p = ev_[i].pending;
        switch (p & 3u) {
          case kPair:
            execute_pair(rule, i);
            break;
          case kCross:
            execute_crossing(i, p >> 2);
            break;
          case kWall:
            execute_wall(i, p >> 2);
            break;
          default:
            ++profile_.idle;
            queue_.update(i, kNever);
            break;
        }
        if (++events_total_ >= next_resort_) untimed([this] { resort(); });
        if (stamp_ >= stamp_refresh_) untimed([this] { refresh_stamps(); });
        if (events_total_ >= tune_mark_) tune_prefetch();
      }
      if (t_rebase >= t_stop_local) break;
      const double t = queue_.top_time();
      if (t > t_stop_local) break;
      // Events remain before the stop, beyond the rebase mark: move the clock origin there.
      now_ = t_rebase;
      untimed([this] { rebase(); });
    }
    // No rebase here: where system events fall must never change the dynamics (a progress
    // line on a terminal, or --check, would otherwise change the run). Rebases happen only at
    // the kRebaseAfter marks above, which depend on the particle events alone.
    if (t_end <= t_sys) {
      if (prefetch_ == Prefetch::kAuto) tuner_.pause(clock_seconds());
      now_ = t_end - origin_;
      sync();
      return;
    }
    now_ = t_sys - origin_;
    const double sys_start = clock_seconds();
    if (prefetch_ == Prefetch::kAuto) tuner_.pause(sys_start);
    sync();
    next_sys->execute(*this);
    ++profile_.system_events;
    const double sys_end = clock_seconds();
    profile_.system_seconds += sys_end - sys_start;
    if (prefetch_ == Prefetch::kAuto) tuner_.resume(sys_end);
  }
}

void Simulation::run_until(double t_end, std::span<SystemEvent* const> sys) {
  if (rebuild_pending_)
    throw std::logic_error("Simulation::run_until: a restored state awaits its grid rebuild");
  std::visit([&](const auto& rule) { loop(rule, t_end, sys); }, rule_);
}

void Simulation::sync() {
  // The view is current when nothing it shows can have changed since the last sync: no event,
  // no rebuild or restore, the same clock (positions are extrapolated to now). Several system
  // events at one time (samplers of one run, or of every run sharing a trajectory) then copy the
  // disks once, not once each.
  const SyncMark mark{events_total_, view_version_, now_, origin_};
  if (mark == synced_) return;
  for (std::size_t k = 0; k < kin_.size(); ++k) {
    const Kin& a = kin_[k];
    const Ev& e = ev_[k];
    disks_[e.orig] = Disk{x_at(a), y_at(a), a.vx, a.vy, now_, e.changed, e.cell};
  }
  synced_ = mark;
}

void Simulation::rebase() {
  // Move the clock origin to now_: positions, cached times and queued keys shift with it.
  const double shift = now_;
  for (Kin& a : kin_) {
    a.x0 += a.vx * shift;
    a.y0 += a.vy * shift;
  }
  for (Ev& e : ev_)
    if (e.pair_time < kNever) e.pair_time -= shift;
  for (auto& d : disks_) d.t -= shift;
  for (auto& t : last_collision_) t -= shift;
  box_.piston_x = box_.piston_position(now_);
  box_.piston_t = 0.0;
  grid_x_ += grid_u_ * shift;
  queue_.shift(shift);
  origin_ += shift;
  now_ = 0.0;
  set_wall_reach();
}

// Every prediction afresh with the stamps restarted (a deterministic point: the stamp count
// alone decides when), so stamp differences never wrap.
void Simulation::refresh_stamps() {
  ++view_version_;  // every disk's stamp (Disk::count) changes
  for (Ev& e : ev_) e.changed = 0;
  stamp_ = 0;
  predict_all();
}

void Simulation::set_piston_speed(double u) {
  sync();
  box_.piston_x = box_.piston_position(now_);
  box_.piston_t = now_;
  box_.piston_u = u;
  // A grid in the piston frame follows the piston: rebuilt in the new frame (a grid left
  // behind by a slower piston would lose the disks between them).
  if (rebuild_pending_) {
    // load_state_for_rebuild(): the rebuild that must come next makes every prediction.
  } else if (rebuilt_bin_ > 0 && grid_u_ != u && !box_.periodic_x) {
    regrid_profile(rebuilt_bin_);
  } else {
    set_wall_reach();  // the piston may now move through a grid at rest
    predict_all();
  }
}

// ---------------------------------------------------------------- diagnostics ----------

std::size_t Simulation::audit(double tolerance) {
  sync();
  std::size_t problems = 0;
  const double r = 0.5 * diameter_;
  const double limit2 = sigma2_ * (1.0 - tolerance) * (1.0 - tolerance);
  const double slack = 1e-9 * std::max(box_.lx, box_.ly);
  for (std::int32_t i = 0; i < static_cast<std::int32_t>(kin_.size()); ++i) {
    const double x = x_at(kin_[i]), y = y_at(kin_[i]), gx = grid_x_at(kin_[i]);
    const std::int32_t cell = ev_[i].cell;
    if (!box_.periodic_x && (x < box_.piston_position(now_) + r * (1 - tolerance) - slack ||
                             x > box_.lx - r * (1 - tolerance) + slack))
      ++problems;
    if (!box_.periodic_y &&
        (y < r * (1 - tolerance) - slack || y > box_.ly - r * (1 - tolerance) + slack))
      ++problems;
    double x0, x1, y0, y1;
    grid_.bounds(cell, x0, x1, y0, y1);
    if (gx < x0 - slack || gx > x1 + slack || y < y0 - slack || y > y1 + slack) ++problems;
    if (grid_.cell_of(i) != cell) ++problems;
    const CellGrid::Origins from = grid_.origins(cell);
    for (const CellGrid::Image& im : grid_.images(grid_.cell_class(cell))) {
      for (const std::int32_t j : grid_.members(CellGrid::image_cell(from, im))) {
        if (j <= i) continue;
        const CellGrid::Offset& o = grid_.offset(im);
        const double dx = x - o.sx - x_at(kin_[j]), dy = y - o.sy - y_at(kin_[j]);
        if (dx * dx + dy * dy < limit2) ++problems;
      }
    }
  }
  return problems;
}

double Simulation::kinetic_energy() const {
  double e = 0.0;
  for (const Kin& a : kin_) e += 0.5 * (a.vx * a.vx + a.vy * a.vy);
  return e;
}

std::size_t Simulation::bytes_per_disk() const {
  const std::size_t n = std::max<std::size_t>(1, kin_.size());
  const std::size_t per = sizeof(Kin) + sizeof(Ev) + sizeof(Disk) + queue_.bytes_per_id() +
                          (last_collision_.empty() ? 0 : sizeof(double));
  return per + grid_.bytes() / n + queue_.bucket_bytes() / n;
}

}  // namespace hardshock
