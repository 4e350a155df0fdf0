#include "engine/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

namespace hardshock {
namespace {

// Cells are kept a hair wider than a diameter so that cells two apart can never hold touching
// disks, even with round-off in positions.
constexpr double kMinCellOverDiameter = 1.0001;

double interval_gap(double a0, double a1, double b0, double b1) {
  return std::max(0.0, std::max(a0, b0) - std::min(a1, b1));
}

// The target cell of a slab: the area of a square of side cs, stretched to width / height =
// aspect (>= 1), the height at least dmin (build_slabs builds it, choose_layout plans with it).
struct CellShape {
  double w, h;
};
CellShape cell_shape(double cs, double aspect, double dmin) {
  const double h = aspect > 1.0 ? std::max(cs / std::sqrt(aspect), dmin) : cs;
  return {cs * cs / h, h};
}

}  // namespace

void CellGrid::build_uniform(const GridGeometry& g, double cell_size) {
  const double e[2] = {0.0, g.lx};
  build_slabs(g, e, std::span<const double>(&cell_size, 1));
}

void CellGrid::build_slabs(const GridGeometry& g, std::span<const double> x_edges,
                           std::span<const double> cell_sizes, std::span<const double> aspects) {
  if (x_edges.size() != cell_sizes.size() + 1 || cell_sizes.empty())
    throw std::invalid_argument("CellGrid: need one cell size per slab");
  if (!aspects.empty() && aspects.size() != cell_sizes.size())
    throw std::invalid_argument("CellGrid: need one aspect per slab");
  geom_ = g;
  slabs_.clear();
  const double dmin = kMinCellOverDiameter * g.diameter;
  std::int32_t first = 0;
  for (std::size_t k = 0; k < cell_sizes.size(); ++k) {
    Slab s{};
    s.x0 = x_edges[k];
    s.x1 = x_edges[k + 1];
    const double cs = std::max(cell_sizes[k], dmin);
    const CellShape c =
        cell_shape(cs, aspects.empty() ? 1.0 : std::clamp(aspects[k], 1.0, kMaxAspect), dmin);
    s.nx = std::max<std::int32_t>(1, static_cast<std::int32_t>(std::floor((s.x1 - s.x0) / c.w)));
    s.ny = std::max<std::int32_t>(1, static_cast<std::int32_t>(std::floor(g.ly / c.h)));
    s.wx = (s.x1 - s.x0) / s.nx;
    s.hy = g.ly / s.ny;
    if (s.wx < g.diameter * (kMinCellOverDiameter - 1e-9) && cell_sizes.size() > 1)
      throw std::invalid_argument("CellGrid: slab narrower than a disk diameter");
    s.first_cell = first;
    first += s.nx * s.ny;
    slabs_.push_back(s);
  }
  finish_build();
}

namespace {

// A neighbour image during the build: absolute cell id and periodic image (-1, 0, +1 boxes).
struct Img {
  std::int32_t cell;
  std::int32_t sx, sy;
  bool operator<(const Img& o) const {
    return cell != o.cell ? cell < o.cell : sx != o.sx ? sx < o.sx : sy < o.sy;
  }
  bool operator==(const Img& o) const { return cell == o.cell && sx == o.sx && sy == o.sy; }
};

std::int32_t floor_div(std::int32_t a, std::int32_t b) {
  std::int32_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

struct BuildScratch {
  std::vector<std::uint8_t> repeats;
  std::vector<std::int32_t> img_off;
  std::vector<Img> imgs;
};

struct KeyHash {
  std::size_t operator()(const std::vector<std::int64_t>& v) const {
    std::uint64_t h = 1469598103934665603ULL;
    for (const std::int64_t x : v) h = (h ^ static_cast<std::uint64_t>(x)) * 1099511628211ULL;
    return static_cast<std::size_t>(h);
  }
};

}  // namespace

void CellGrid::finish_build() {
  const std::int32_t nc = slabs_.back().first_cell + slabs_.back().nx * slabs_.back().ny;
  // Global column list: every slab's columns in x order.
  columns_.clear();
  for (std::int32_t s = 0; s < static_cast<std::int32_t>(slabs_.size()); ++s) {
    const Slab& sl = slabs_[s];
    for (std::int32_t c = 0; c < sl.nx; ++c)
      columns_.push_back({sl.x0 + c * sl.wx, c + 1 == sl.nx ? sl.x1 : sl.x0 + (c + 1) * sl.wx,
                          sl.hy, cell_in_slab(sl, c, 0), sl.ny, s, c});
  }
  cell_.assign(nc, CellInfo{0, 0});
  for (std::int32_t g = 0; g < static_cast<std::int32_t>(columns_.size()); ++g)
    for (std::int32_t r = 0; r < columns_[g].ny; ++r) cell_[columns_[g].first + r].col = g;
  const auto ncols = static_cast<std::int32_t>(columns_.size());
  const double d = geom_.diameter;

  // Scratch kept from build to build (per thread: realizations build grids side by side), so a
  // regrid does not fault in megabytes of fresh pages each time.
  thread_local BuildScratch sc;
  // A cell far from the top and bottom rows, in a column whose neighbour columns (two either
  // side) have the same rows, sees exactly what the cell below it sees, one row up: its images are
  // those shifted by one cell and its class is the same. Most cells are such (shock runs regrid
  // often, and this is most of the cost of a regrid). Such a repeat cell stores no images of its
  // own: they are those of row 3 of its column (the last row below it that is not a repeat),
  // shifted by the rows between.
  std::vector<std::uint8_t>& repeats = sc.repeats;
  repeats.assign(nc, 0);
  for (std::int32_t g = 0; g < ncols; ++g) {
    const Column& col = columns_[g];
    auto same_rows = [&](std::int32_t h) {
      if (h < 0 || h >= ncols) {
        if (!geom_.periodic_x) return true;  // a wall: nothing there, the same for every row
        h = (h + ncols) % ncols;
      }
      return columns_[h].ny == col.ny && columns_[h].hy == col.hy;
    };
    // Two columns either side: a face crossing into the next column meets the images of that
    // column's cells, which reach one column further.
    if (!same_rows(g - 2) || !same_rows(g - 1) || !same_rows(g + 1) || !same_rows(g + 2)) continue;
    for (std::int32_t r = 4; r + 4 < col.ny; ++r) repeats[col.first + r] = 1;
  }

  // Every neighbour image of every cell that is not a repeat: rectangles closer than d in that
  // image.
  std::vector<std::int32_t>& img_off = sc.img_off;
  std::vector<Img>& imgs = sc.imgs;
  img_off.assign(nc + 1, 0);
  imgs.clear();
  for (std::int32_t cell = 0; cell < nc; ++cell) {
    const std::size_t begin = imgs.size();
    if (repeats[cell]) {
      img_off[cell + 1] = static_cast<std::int32_t>(begin);
      continue;
    }
    const Rect a = rect(cell);
    const std::int32_t gcol = cell_[cell].col;
    for (std::int32_t dg = -1; dg <= 1; ++dg) {
      std::int32_t g2 = gcol + dg, sx = 0;
      if (g2 < 0 || g2 >= ncols) {
        if (!geom_.periodic_x) continue;
        sx = g2 < 0 ? -1 : 1;
        g2 -= sx * ncols;
      }
      const Column& col = columns_[g2];
      const double gx = interval_gap(a.x0, a.x1, col.x0 + sx * geom_.lx, col.x1 + sx * geom_.lx);
      if (gx >= d) continue;
      const auto rlo = static_cast<std::int32_t>(std::floor((a.y0 - d) / col.hy)) - 1;
      const auto rhi = static_cast<std::int32_t>(std::floor((a.y1 + d) / col.hy)) + 1;
      for (std::int32_t r2 = rlo; r2 <= rhi; ++r2) {
        std::int32_t rr = r2, sy = 0;
        if (rr < 0 || rr >= col.ny) {
          if (!geom_.periodic_y) continue;
          sy = floor_div(rr, col.ny);
          rr -= sy * col.ny;
        }
        const double by0 = rr * col.hy + sy * geom_.ly;
        const double by1 = (rr + 1 == col.ny ? geom_.ly : (rr + 1) * col.hy) + sy * geom_.ly;
        const double gy = interval_gap(a.y0, a.y1, by0, by1);
        if (gx * gx + gy * gy < d * d) imgs.push_back({col.first + rr, sx, sy});
      }
    }
    std::sort(imgs.begin() + static_cast<std::ptrdiff_t>(begin), imgs.end());
    imgs.erase(std::unique(imgs.begin() + static_cast<std::ptrdiff_t>(begin), imgs.end()),
               imgs.end());
    img_off[cell + 1] = static_cast<std::int32_t>(imgs.size());
  }
  // The images of any cell, repeat or not, in order.
  auto for_images = [&](std::int32_t c, auto&& f) {
    const std::int32_t b = repeats[c] ? columns_[cell_[c].col].first + 3 : c, shift = c - b;
    for (std::int32_t m = img_off[b]; m < img_off[b + 1]; ++m)
      f(Img{imgs[m].cell + shift, imgs[m].sx, imgs[m].sy});
  };

  // Per cell: images, per-face fresh images, steps; identical patterns share one class.
  classes_.clear();
  anchor_columns_.clear();
  images_.clear();
  offsets_.assign(1, Offset{0.0, 0.0});
  auto shift_of = [&](const Img& m) {
    const Offset o{m.sx * geom_.lx, m.sy * geom_.ly};
    for (std::size_t q = 0; q < offsets_.size(); ++q)
      if (offsets_[q].sx == o.sx && offsets_[q].sy == o.sy) return static_cast<std::uint16_t>(q);
    offsets_.push_back(o);
    return static_cast<std::uint16_t>(offsets_.size() - 1);
  };
  max_images_ = 0;
  std::unordered_map<std::vector<std::int64_t>, std::int32_t, KeyHash> known;
  std::vector<std::int64_t> key;
  std::vector<Img> fresh[4], mapped;
  std::vector<std::int32_t> targets;
  for (std::int32_t cell = 0; cell < nc; ++cell) {
    if (repeats[cell]) {
      cell_[cell].cls = cell_[cell - 1].cls;
      continue;
    }
    CellClass k{};
    AnchorColumns anchor_column{};
    const Rect r = rect(cell);
    for (int f = 0; f < 4; ++f) {
      if (outer_face(cell, f)) {
        k.outer |= static_cast<std::uint8_t>(1u << f);
        if (!(f < 2 ? geom_.periodic_x : geom_.periodic_y))
          k.blocked |= static_cast<std::uint8_t>(1u << f);
      }
      fresh[f].clear();
      if ((k.blocked >> f) & 1u) continue;
      targets.clear();
      bool wrapped = false;
      if (f >= 2) {
        targets.push_back(across(cell, f, 0.0, 0.0, wrapped));
      } else {
        // Every cell of the next column whose rows overlap this cell's rows.
        const std::int32_t lo = across(cell, f, 0.0, r.y0, wrapped);
        const std::int32_t hi = across(cell, f, 0.0, std::nextafter(r.y1, r.y0), wrapped);
        for (std::int32_t t = lo; t <= hi; ++t) targets.push_back(t);
      }
      if (wrapped) k.wrap |= static_cast<std::uint8_t>(1u << f);
      // The entered cell depends on where the face is crossed only between slabs whose rows
      // do not line up.
      const bool general =
          f < 2 && columns_[cell_[targets.front()].col].ny != columns_[cell_[cell].col].ny;
      if (general) k.general |= static_cast<std::uint8_t>(1u << f);
      k.step[f] = general ? 0 : targets.front() - cell;
      // A wrap moves the disk by -w boxes: an old image (X, s) is (X, s - w) in the new frame.
      const std::int32_t wx = wrapped && f < 2 ? (f == 1 ? 1 : -1) : 0;
      const std::int32_t wy = wrapped && f >= 2 ? (f == 3 ? 1 : -1) : 0;
      mapped.clear();
      for (std::int32_t m = img_off[cell]; m < img_off[cell + 1]; ++m)
        mapped.push_back({imgs[m].cell, imgs[m].sx - wx, imgs[m].sy - wy});
      std::sort(mapped.begin(), mapped.end());
      for (const std::int32_t t : targets)
        for_images(t, [&](const Img& m) {
          if (!std::binary_search(mapped.begin(), mapped.end(), m)) fresh[f].push_back(m);
        });
      std::sort(fresh[f].begin(), fresh[f].end());
      fresh[f].erase(std::unique(fresh[f].begin(), fresh[f].end()), fresh[f].end());
    }
    // Anchors: one for each other slab (up to kMaxAnchors, nearest first) whose rows do not
    // line up with the cell's and that holds some of its images, at the column of that slab
    // nearest to the cell. An image there counts from that anchor; any other image from the
    // cell. The columns an image list reaches are the same for every row of a column, so the
    // anchors are too, and rows of a column share classes.
    const std::int32_t gcol = cell_[cell].col;
    std::int32_t anchor[kMaxAnchors + 1], anchor_slab[kMaxAnchors + 1];
    anchor[0] = cell;
    anchor_slab[0] = columns_[gcol].slab;
    {
      std::int32_t near[kMaxAnchors + 1];  // per anchor: |column offset| (then the offset)
      auto consider = [&](const Img& m) {
        const std::int32_t h = cell_[m.cell].col, slab = columns_[h].slab;
        if (columns_[h].ny == columns_[gcol].ny) return;  // rows line up: fixed id offsets
        const std::int32_t dcol = h - gcol, dist = std::abs(dcol);
        for (int a = 1; a <= k.anchors; ++a)
          if (anchor_slab[a] == slab) {
            if (dist < near[a] || (dist == near[a] && dcol < anchor_column.dcol[a - 1])) {
              near[a] = dist;
              anchor_column.dcol[a - 1] = dcol;
            }
            return;
          }
        if (k.anchors == kMaxAnchors) return;
        ++k.anchors;
        anchor_slab[k.anchors] = slab;
        near[k.anchors] = dist;
        anchor_column.dcol[k.anchors - 1] = dcol;
      };
      for (std::int32_t m = img_off[cell]; m < img_off[cell + 1]; ++m) consider(imgs[m]);
      for (int f = 0; f < 4; ++f)
        for (const Img& m : fresh[f]) consider(m);
      for (int a = 1; a <= k.anchors; ++a) anchor[a] = anchor_of(cell, anchor_column.dcol[a - 1]);
    }
    auto anchored = [&](const Img& m) -> std::uint16_t {
      const std::int32_t slab = columns_[cell_[m.cell].col].slab;
      for (int a = 1; a <= k.anchors; ++a)
        if (anchor_slab[a] == slab) return static_cast<std::uint16_t>(a);
      return 0;
    };
    auto rel = [&](const Img& m) { return m.cell - anchor[anchored(m)]; };
    // The class key: everything relative to the cell (and its anchors).
    key.clear();
    key.push_back(img_off[cell + 1] - img_off[cell]);
    auto push_key = [&](const Img& m) {
      key.push_back(rel(m));
      key.push_back((m.sx * 3 + m.sy) * (kMaxAnchors + 1) + anchored(m));
    };
    for (std::int32_t m = img_off[cell]; m < img_off[cell + 1]; ++m) push_key(imgs[m]);
    for (int f = 0; f < 4; ++f) {
      key.push_back(static_cast<std::int64_t>(fresh[f].size()));
      for (const Img& m : fresh[f]) push_key(m);
      key.push_back(k.step[f]);
    }
    key.push_back(k.outer | (k.wrap << 4));
    key.push_back(k.general | (k.blocked << 4));
    key.push_back(k.anchors);
    for (int a = 0; a < k.anchors; ++a) key.push_back(anchor_column.dcol[a]);
    auto [it, added] = known.try_emplace(key, static_cast<std::int32_t>(classes_.size()));
    if (added) {
      auto push = [&](const Img& m) { images_.push_back({rel(m), shift_of(m), anchored(m)}); };
      k.img_begin = static_cast<std::uint32_t>(images_.size());
      for (std::int32_t m = img_off[cell]; m < img_off[cell + 1]; ++m) push(imgs[m]);
      k.img_end = static_cast<std::uint32_t>(images_.size());
      for (std::int32_t m = img_off[cell]; m < img_off[cell + 1]; ++m)
        if (imgs[m].sx != 0 || imgs[m].sy != 0) k.shifted |= 1u;
      for (int f = 0; f < 4; ++f) {
        k.fresh_begin[f] = static_cast<std::uint32_t>(images_.size());
        for (const Img& m : fresh[f]) {
          push(m);
          if (m.sx != 0 || m.sy != 0) k.shifted |= static_cast<std::uint8_t>(2u << f);
        }
        k.fresh_end[f] = static_cast<std::uint32_t>(images_.size());
      }
      classes_.push_back(k);
      anchor_columns_.push_back(anchor_column);
      max_images_ = std::max<std::size_t>(max_images_, k.img_end - k.img_begin);
      for (int f = 0; f < 4; ++f)
        max_images_ = std::max<std::size_t>(max_images_, k.fresh_end[f] - k.fresh_begin[f]);
    }
    cell_[cell].cls = it->second;
  }
  nbr_offset_.clear();
  nbr_.clear();
  fresh_offset_.clear();
  fresh_.clear();
  count_.assign(nc, 0);
  slots_.assign(static_cast<std::size_t>(nc) << log_cap_, kNone);
  slot_of_.clear();
  spill_.clear();
}

void CellGrid::build_id_views() const {
  const std::int32_t nc = num_cells();
  nbr_offset_.assign(nc + 1, 0);
  nbr_.clear();
  fresh_offset_.assign(4 * static_cast<std::size_t>(nc) + 1, 0);
  fresh_.clear();
  std::vector<std::int32_t> ids;
  for (std::int32_t c = 0; c < nc; ++c) {
    const CellClass& k = cell_class(c);
    const Origins o = origins(c, k);
    ids.clear();
    for (const Image& m : images(k)) ids.push_back(image_cell(o, m));
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    nbr_.insert(nbr_.end(), ids.begin(), ids.end());
    nbr_offset_[c + 1] = static_cast<std::int32_t>(nbr_.size());
  }
  for (std::int32_t c = 0; c < nc; ++c) {
    const CellClass& k = cell_class(c);
    const auto old = std::span<const std::int32_t>(nbr_.data() + nbr_offset_[c],
                                                   nbr_.data() + nbr_offset_[c + 1]);
    const Origins o = origins(c, k);
    for (int f = 0; f < 4; ++f) {
      ids.clear();
      for (const Image& m : fresh_images(k, f))
        if (!std::binary_search(old.begin(), old.end(), image_cell(o, m)))
          ids.push_back(image_cell(o, m));
      std::sort(ids.begin(), ids.end());
      ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
      fresh_.insert(fresh_.end(), ids.begin(), ids.end());
      fresh_offset_[4 * static_cast<std::size_t>(c) + f + 1] =
          static_cast<std::int32_t>(fresh_.size());
    }
  }
}

std::span<const std::int32_t> CellGrid::neighbours(std::int32_t c) const {
  if (nbr_offset_.empty()) build_id_views();
  return {nbr_.data() + nbr_offset_[c], nbr_.data() + nbr_offset_[c + 1]};
}

std::span<const std::int32_t> CellGrid::new_neighbours(std::int32_t c, int face) const {
  if (nbr_offset_.empty()) build_id_views();
  const std::size_t k = 4 * static_cast<std::size_t>(c) + face;
  return {fresh_.data() + fresh_offset_[k], fresh_.data() + fresh_offset_[k + 1]};
}

std::int32_t CellGrid::slab_of_x(double x) const {
  auto it = std::upper_bound(slabs_.begin(), slabs_.end(), x,
                             [](double v, const Slab& s) { return v < s.x0; });
  if (it == slabs_.begin()) return 0;
  return static_cast<std::int32_t>(it - slabs_.begin()) - 1;
}

std::int32_t CellGrid::locate(double x, double y) const {
  const Slab& s = slabs_[slab_of_x(x)];
  const auto col = std::clamp<std::int32_t>(
      static_cast<std::int32_t>(std::floor((x - s.x0) / s.wx)), 0, s.nx - 1);
  const auto row =
      std::clamp<std::int32_t>(static_cast<std::int32_t>(std::floor(y / s.hy)), 0, s.ny - 1);
  return cell_in_slab(s, col, row);
}

bool CellGrid::outer_face(std::int32_t c, int face) const {
  const Column& col = columns_[cell_[c].col];
  const std::int32_t row = c - col.first;
  switch (face) {
    case 0:
      return col.local == 0 && col.slab == 0;
    case 1:
      return col.local + 1 == slabs_[col.slab].nx &&
             col.slab + 1 == static_cast<std::int32_t>(slabs_.size());
    case 2:
      return row == 0;
    default:
      return row + 1 == col.ny;
  }
}

std::int32_t CellGrid::across(std::int32_t c, int face, double, double y, bool& wrapped) const {
  wrapped = false;
  const Column& colr = columns_[cell_[c].col];
  const std::int32_t si = colr.slab;
  const Slab& s = slabs_[si];
  const std::int32_t col = colr.local, row = c - colr.first;
  const auto nslabs = static_cast<std::int32_t>(slabs_.size());
  if (face >= 2) {
    std::int32_t r = row + (face == 3 ? 1 : -1);
    if (r < 0 || r >= s.ny) {
      if (!geom_.periodic_y) return kNone;
      wrapped = true;
      r = (r + s.ny) % s.ny;
    }
    return cell_in_slab(s, col, r);
  }
  const std::int32_t step = face == 1 ? 1 : -1;
  const std::int32_t cn = col + step;
  if (cn >= 0 && cn < s.nx) return cell_in_slab(s, cn, row);
  std::int32_t sn = si + step;
  if (sn < 0 || sn >= nslabs) {
    if (!geom_.periodic_x) return kNone;
    wrapped = true;
    sn = (sn + nslabs) % nslabs;
  }
  const Slab& t = slabs_[sn];
  const std::int32_t c2 = step > 0 ? 0 : t.nx - 1;
  if (t.ny == s.ny) return cell_in_slab(t, c2, row);  // rows line up exactly
  const auto r2 =
      std::clamp<std::int32_t>(static_cast<std::int32_t>(std::floor(y / t.hy)), 0, t.ny - 1);
  return cell_in_slab(t, c2, r2);
}

// ---------------------------------------------------------------- membership ----------

void CellGrid::reset_membership(std::size_t n) {
  // Slot capacity: a generous bound on the occupancy (mean + 3 sigma of a Poisson count), but
  // never more than the most disks that fit in a cell without overlapping; grown on demand.
  const std::int32_t nc = num_cells();
  const double mean = nc > 0 ? static_cast<double>(n) / nc : 0.0;
  double fit = 1.0;
  const double tile = geom_.diameter * (1.0 - 1e-6) / std::sqrt(2.0);
  for (const Slab& s : slabs_) fit = std::max(fit, std::ceil(s.wx / tile) * std::ceil(s.hy / tile));
  const double want = std::min(fit, std::ceil(mean + 3.0 * std::sqrt(mean) + 2.0));
  int lc = 1;
  while ((1 << lc) < want && lc < 15) ++lc;
  log_cap_ = lc;
  count_.assign(nc, 0);
  slots_.assign(static_cast<std::size_t>(nc) << log_cap_, kNone);
  slot_of_.assign(n, -1);
  spill_.clear();
}

void CellGrid::grow(std::size_t needed) {
  int lc = log_cap_;
  while ((std::size_t{1} << lc) < needed) ++lc;
  if (lc > 15) throw std::length_error("CellGrid: too many disks in one cell");
  if ((static_cast<std::size_t>(num_cells()) << lc) > static_cast<std::size_t>(INT32_MAX))
    throw std::length_error("CellGrid: slot table too large");
  HugeVector<std::int32_t> slots(static_cast<std::size_t>(num_cells()) << lc, kNone);
  std::vector<std::int32_t> list;
  for (std::int32_t c = 0; c < num_cells(); ++c) {
    const std::size_t to = static_cast<std::size_t>(c) << lc;
    if (count_[c] > (1u << lc)) throw std::logic_error("CellGrid::grow: a cell does not fit");
    list = members(c);
    for (std::size_t k = 0; k < list.size(); ++k) {
      slots[to + k] = list[k];
      slot_of_[list[k]] = static_cast<std::int32_t>(to + k);
    }
  }
  slots_.swap(slots);
  spill_.clear();
  log_cap_ = lc;
}

void CellGrid::insert(std::int32_t disk, std::int32_t cell) {
  const std::uint32_t cap = 1u << log_cap_;
  if (count_[cell] == UINT16_MAX) throw std::length_error("CellGrid: too many disks in one cell");
  if (count_[cell] < cap) {
    const auto s =
        static_cast<std::int32_t>((static_cast<std::size_t>(cell) << log_cap_) + count_[cell]++);
    slots_[s] = disk;
    slot_of_[disk] = s;
    return;
  }
  // The block is full: spill (rare), or grow every block once crowding lasts.
  spill_.push_back({cell, disk});
  slot_of_[disk] = kSpilled;
  ++count_[cell];
  if (spill_.size() > kMaxSpill) {
    std::uint32_t most = 0;
    for (std::int32_t c = 0; c < num_cells(); ++c) most = std::max<std::uint32_t>(most, count_[c]);
    grow(most);
  }
}

void CellGrid::erase(std::int32_t disk, std::int32_t cell) {
  // The last member of the list moves into the hole.
  const std::uint32_t cap = 1u << log_cap_;
  const std::int32_t s = slot_of_[disk];
  if (count_[cell] > cap) {
    // The last member is the cell's last spilled one.
    auto last = spill_.end();
    for (auto it = spill_.begin(); it != spill_.end(); ++it)
      if (it->cell == cell) last = it;
    const std::int32_t moved = last->disk;
    if (s == kSpilled) {
      if (moved != disk) {
        for (Spilled& e : spill_)
          if (e.disk == disk) e.disk = moved;
      }
    } else {
      slots_[s] = moved;
      slot_of_[moved] = s;
    }
    spill_.erase(last);
    --count_[cell];
    slot_of_[disk] = -1;
    return;
  }
  const auto last =
      static_cast<std::int32_t>((static_cast<std::size_t>(cell) << log_cap_) + --count_[cell]);
  const std::int32_t moved = slots_[last];
  slots_[s] = moved;
  slot_of_[moved] = s;
  slots_[last] = kNone;
  slot_of_[disk] = -1;
}

void CellGrid::relabel(const std::vector<std::int32_t>& new_of_old) {
  HugeVector<std::int32_t> slot_of(slot_of_.size(), -1);
  for (std::size_t i = 0; i < slot_of_.size(); ++i) {
    const std::int32_t s = slot_of_[i];
    if (s == kSpilled) slot_of[new_of_old[i]] = kSpilled;
    if (s < 0) continue;
    slots_[s] = new_of_old[i];
    slot_of[new_of_old[i]] = s;
  }
  for (Spilled& e : spill_) e.disk = new_of_old[e.disk];
  slot_of_.swap(slot_of);
}

std::int32_t CellGrid::cell_of(std::int32_t disk) const {
  const std::int32_t s = slot_of_[disk];
  if (s == kSpilled) {
    for (const Spilled& e : spill_)
      if (e.disk == disk) return e.cell;
  }
  return s < 0 ? kNone : (s >> log_cap_);
}

std::int32_t CellGrid::next(std::int32_t disk) const {
  const std::int32_t s = slot_of_[disk];
  if (s == kSpilled) {
    const std::int32_t cell = cell_of(disk);
    bool after = false;
    for (const Spilled& e : spill_) {
      if (e.cell != cell) continue;
      if (after) return e.disk;
      after = e.disk == disk;
    }
    return kNone;
  }
  if (s < 0) return kNone;
  const std::int32_t cell = s >> log_cap_;
  const std::int32_t pos = s & ((1 << log_cap_) - 1);
  if (pos + 1 < std::min<std::int32_t>(count_[cell], 1 << log_cap_)) return slots_[s + 1];
  if (count_[cell] > (1u << log_cap_))
    for (const Spilled& e : spill_)
      if (e.cell == cell) return e.disk;
  return kNone;
}

double CellGrid::auto_occupancy(double eta) {
  // Measured optimum (bench_engine, elastic gas): about 3 disks per cell at eta = 0.012, 2 at
  // 0.03, 1.1 at 0.1, 0.8 at 0.2; denser gases get the smallest cells allowed (a diameter).
  if (!(eta > 0)) return 1.0;
  return std::clamp(0.4 * std::pow(eta, -0.45), 0.25, 3.5);
}

void CellGrid::choose_layout(const GridGeometry& g, std::span<const std::int64_t> counts,
                             double target_occupancy, std::vector<double>& x_edges,
                             std::vector<double>& cell_sizes) {
  std::vector<double> aspects;
  choose_layout(g, counts, {}, target_occupancy, x_edges, cell_sizes, aspects);
}

void CellGrid::choose_layout(const GridGeometry& g, std::span<const std::int64_t> counts,
                             std::span<const double> stream_ratio, double target_occupancy,
                             std::vector<double>& x_edges, std::vector<double>& cell_sizes,
                             std::vector<double>& aspects) {
  if (!stream_ratio.empty() && stream_ratio.size() != counts.size())
    throw std::invalid_argument("CellGrid: need one stream ratio per bin");
  const double dmin = kMinCellOverDiameter * g.diameter;
  const double bin = g.lx / static_cast<double>(counts.size());
  const double smax = std::max(dmin, std::min(g.ly, bin));
  // Cell size levels dmin * sqrt(2)^k, so that slabs merge instead of every bin differing: the
  // smallest level at least the target size (a bin's cells hold from one to two times the
  // target occupancy; the largest level not above it, the rule until 2026-12-24, ran the headline
  // realization 4-7% and the wide channel 3-5% slower: more crossings), at most smax.
  // (The level of size s, not rounded: size_of below is its inverse.)
  auto exact_level = [&](double s) { return 2.0 * std::log2(s / dmin); };
  const int top = static_cast<int>(std::floor(exact_level(smax)));
  auto level_of = [&](std::int64_t count) {
    const double n = static_cast<double>(count) / (bin * g.ly);
    const double occ = target_occupancy > 0
                           ? target_occupancy
                           : auto_occupancy(0.25 * std::numbers::pi * n * g.diameter * g.diameter);
    const double s = n > 0 ? std::sqrt(occ / n) : smax;
    const double clamped = std::clamp(s, dmin, smax);
    return std::min(top, static_cast<int>(std::ceil(exact_level(clamped))));
  };
  // Aspect levels: w / h = 2^k, k = 0 .. log2(kMaxAspect).
  auto stretch_of = [&](std::size_t b) {
    const double r = stream_ratio.empty() ? 1.0 : stream_ratio[b];
    if (!(r > 1.0)) return 0;
    return static_cast<int>(std::lround(std::log2(std::min(r, kMaxAspect))));
  };
  struct Run {
    double x0, x1;
    int level, stretch;
  };
  std::vector<Run> runs;
  for (std::size_t b = 0; b < counts.size(); ++b) {
    const int lv = level_of(counts[b]), st = stretch_of(b);
    const double x0 = b * bin, x1 = b + 1 == counts.size() ? g.lx : (b + 1) * bin;
    if (!runs.empty() && runs.back().level == lv && runs.back().stretch == st)
      runs.back().x1 = x1;
    else
      runs.push_back({x0, x1, lv, st});
  }
  auto size_of = [&](int lv) { return dmin * std::pow(2.0, 0.5 * lv); };
  auto width_of = [&](const Run& r) {
    return cell_shape(size_of(r.level), std::ldexp(1.0, r.stretch), dmin).w;
  };
  // A slab must hold at least one column of its own cell width: merge narrow runs into the
  // neighbour with the finer cells (finer is always correct, coarser only faster), the less
  // stretched of the two.
  for (bool merged = true; merged && runs.size() > 1;) {
    merged = false;
    for (std::size_t k = 0; k < runs.size(); ++k) {
      if (runs[k].x1 - runs[k].x0 >= width_of(runs[k])) continue;
      std::size_t into;
      if (k == 0)
        into = 1;
      else if (k + 1 == runs.size())
        into = k - 1;
      else
        into = runs[k - 1].level <= runs[k + 1].level ? k - 1 : k + 1;
      runs[into].x0 = std::min(runs[into].x0, runs[k].x0);
      runs[into].x1 = std::max(runs[into].x1, runs[k].x1);
      runs[into].level = std::min(runs[into].level, runs[k].level);
      runs[into].stretch = std::min(runs[into].stretch, runs[k].stretch);
      runs.erase(runs.begin() + static_cast<std::ptrdiff_t>(k));
      merged = true;
      break;
    }
  }
  x_edges.clear();
  cell_sizes.clear();
  aspects.clear();
  x_edges.push_back(0.0);
  for (const Run& r : runs) {
    x_edges.push_back(r.x1);
    cell_sizes.push_back(size_of(r.level));
    aspects.push_back(std::ldexp(1.0, r.stretch));
  }
  x_edges.back() = g.lx;
}

std::size_t CellGrid::bytes() const {
  return sizeof(Slab) * slabs_.size() + sizeof(Column) * columns_.size() +
         sizeof(CellInfo) * cell_.size() +
         (sizeof(CellClass) + sizeof(AnchorColumns)) * classes_.size() +
         sizeof(Image) * images_.size() + sizeof(Offset) * offsets_.size() +
         sizeof(std::int32_t) * (slots_.size() + slot_of_.size()) +
         sizeof(std::uint16_t) * count_.size() + sizeof(Spilled) * spill_.capacity() +
         sizeof(std::int32_t) *
             (nbr_offset_.size() + nbr_.size() + fresh_offset_.size() + fresh_.size());
}

}  // namespace hardshock
