#pragma once
// Neighbour search: a cell grid made of slabs along x, each with its own square-ish cell size.
// Why slabs: the shock workload has eta = 0.012 ahead of the shock and ~0.5 behind it in one
// box. One cell size is wrong for one of the two (too many cell crossings per collision in the
// dilute gas if small, too many pair checks in the dense gas if large). Each slab's cell size is
// chosen from its own density (`choose_layout`) and the grid is rebuilt as the gas compresses.
//
// Invariant: two disks can touch only if their cells are neighbours (rectangles closer than
// one diameter, periodic images included).
//
// Storage is compact, for the engine's hot path: cells that see the same pattern of neighbours
// (relative cell ids and periodic images) share one CellClass, so a uniform grid has about nine
// classes however many cells it has, and a cell costs a class id, a column id and its member
// slots. The engine scans `images(c)`: (relative cell, periodic image) entries, so no minimum
// image is needed per pair. The id-based views (`neighbours`, `new_neighbours`) are built on
// demand for tests and tools.
// Slab interfaces: where two slabs' rows do not line up, a cell's neighbours across the
// interface are not at fixed id offsets from it, row by row. Those images count from the cell's
// anchor in that slab instead (`origins`): the cell of the slab's nearest column at the height
// where the cell begins. Relative to it the pattern repeats in a few variants, so an interface
// costs a few dozen classes, not one per cell. (Without anchors a 120,000-disk shock had 16,000
// classes and 3 MB of images, and every scan at an interface read its own; now ~300 and 60 KB.)
// Lengths in lambda1.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/huge_pages.hpp"

namespace hardshock {

struct Slab {
  double x0, x1;  ///< extent along x
  std::int32_t nx, ny;
  double wx, hy;  ///< cell width and height
  std::int32_t first_cell;
};

struct GridGeometry {
  double lx, ly;  ///< box (lambda1), spanning [0, lx] x [0, ly]
  bool periodic_x, periodic_y;
  double diameter;  ///< disk diameter d (lambda1)
};

class CellGrid {
 public:
  static constexpr std::int32_t kNone = -1;

  /// Uniform grid: cells as close as possible to `cell_size` but never below the diameter.
  void build_uniform(const GridGeometry& g, double cell_size);
  /// Slabs: boundaries along x (ascending, first 0, last lx) and a target cell size for each
  /// (the side of a square cell of that area); `aspects` (empty: all 1) stretches a slab's
  /// cells to width / height = aspect at the same area, the height never below a diameter.
  void build_slabs(const GridGeometry& g, std::span<const double> x_edges,
                   std::span<const double> cell_sizes, std::span<const double> aspects = {});

  /// Slab layout for a density profile: counts per bin of width lx/bins, target disks per cell
  /// (<= 0: auto_occupancy of each bin's own packing fraction).
  /// A bin's cell size is the smallest level dmin * sqrt(2)^k at least its target size (at
  /// most the bin width and the box height); adjacent bins of one level merge into one slab.
  static void choose_layout(const GridGeometry& g, std::span<const std::int64_t> counts,
                            double target_occupancy, std::vector<double>& x_edges,
                            std::vector<double>& cell_sizes);
  /// The same with the gas's motion through the grid: per bin, the mean |v_x| over the mean
  /// |v_y| of its disks in the grid frame (empty: 1 everywhere). A disk crosses cells of width
  /// w and height h at |v_x|/w + |v_y|/h, least at w / h = <|v_x|>/<|v_y|> for a given area
  /// (the occupancy, hence the pair tests, unchanged): gas streaming through the grid (ahead of
  /// a shock, in the piston frame) gets cells stretched along x by that ratio, quantised to
  /// powers of 2 up to kMaxAspect (aspects, one per slab).
  static constexpr double kMaxAspect = 32.0;
  static void choose_layout(const GridGeometry& g, std::span<const std::int64_t> counts,
                            std::span<const double> stream_ratio, double target_occupancy,
                            std::vector<double>& x_edges, std::vector<double>& cell_sizes,
                            std::vector<double>& aspects);

  /// The target disks per cell that balances cell crossings against pair tests at packing
  /// fraction eta (fastest on bench_engine): ~3 at eta = 0.012, 1.1 at 0.1, below one (cells
  /// of a diameter, the smallest allowed) from eta ~ 0.3.
  static double auto_occupancy(double eta);

  std::int32_t num_cells() const { return static_cast<std::int32_t>(cell_.size()); }
  std::int32_t locate(double x, double y) const;

  // ---- the engine's view ----------------------------------------------------------------
  /// A periodic image's shift: a disk b seen through it is at (b.x + sx, b.y + sy) in the
  /// scanning cell's frame (lambda1; each a whole number of box lengths, mostly 0).
  struct Offset {
    double sx, sy;
  };
  /// One neighbour of a cell: the cell at id c + delta (anchor + delta if anchored), seen
  /// through the periodic image that puts it next to c, whose shift is offset(image). Eight
  /// bytes, not the 24 the two shifts would take inline: a scan reads ~20 of them.
  struct Image {
    std::int32_t delta;      ///< cell id offset from the cell (or from its anchor, if anchored)
    std::uint16_t shift;     ///< index into the grid's offsets (0: no shift)
    std::uint16_t anchored;  ///< a > 0: in anchor a's slab, counted from that anchor
  };
  static_assert(sizeof(Image) == 8);
  const Offset& offset(const Image& im) const { return offsets_[im.shift]; }
  /// The most slabs a cell's images are anchored in (a cell next to slabs one column wide sees
  /// up to four other slabs).
  static constexpr int kMaxAnchors = 4;
  struct CellClass {
    std::uint32_t img_begin, img_end;  ///< images_: every neighbour image (c itself included)
    std::uint32_t fresh_begin[4], fresh_end[4];  ///< images_ new after leaving through a face
    std::int32_t step[4];  ///< cell id delta across face f (when !(general & 1 << f))
    std::uint8_t outer;    ///< bit f: face f is on the box boundary
    std::uint8_t wrap;     ///< bit f: crossing face f wraps periodically
    std::uint8_t general;  ///< bit f: the cell across face f depends on where (slab interface)
    std::uint8_t blocked;  ///< bit f: face f is an outer face of a non-periodic axis
    std::uint8_t shifted;  ///< bit 0: some image has a periodic shift; bit 1 + f: some fresh one
    std::uint8_t anchors;  ///< how many anchors the cell has (Origins; 0 for most cells)
  };
  static_assert(sizeof(CellClass) == 64, "a class in one cache line's worth of bytes");
  /// Where the images of a cell count from: the cell, then its anchors (the cell itself in the
  /// unused places), indexed by Image::anchored. Only cells with anchors need it: for the
  /// others (k.anchors == 0) every image counts from the cell, image_cell(c, im).
  struct Origins {
    std::int32_t from[kMaxAnchors + 1];
  };
  /// k: the class of c, cell_class(c).
  Origins origins(std::int32_t c, const CellClass& k) const {
    static_assert(kMaxAnchors + 1 == 5, "one initializer per place of Origins::from");
    Origins o{{c, c, c, c, c}};
    const AnchorColumns& a = anchor_columns_[static_cast<std::size_t>(&k - classes_.data())];
    for (int q = 0; q < k.anchors; ++q) o.from[1 + q] = anchor_of(c, a.dcol[q]);
    return o;
  }
  Origins origins(std::int32_t c) const { return origins(c, cell_class(c)); }
  /// The cell an image of a cell with these origins names.
  static std::int32_t image_cell(const Origins& o, const Image& im) {
    return o.from[im.anchored] + im.delta;
  }
  /// The same for a cell without anchors.
  static std::int32_t image_cell(std::int32_t c, const Image& im) { return c + im.delta; }
  const CellClass& cell_class(std::int32_t c) const { return classes_[cell_[c].cls]; }
  std::span<const Image> images(const CellClass& k) const {
    return {images_.data() + k.img_begin, images_.data() + k.img_end};
  }
  std::span<const Image> fresh_images(const CellClass& k, int face) const {
    return {images_.data() + k.fresh_begin[face], images_.data() + k.fresh_end[face]};
  }
  /// Cell entered through `face` (hot path; kNone at a non-periodic outer face).
  std::int32_t step_across(std::int32_t c, int face, double y, bool& wrapped) const {
    const CellClass& k = cell_class(c);
    if (!((k.general >> face) & 1u)) {
      wrapped = (k.wrap >> face) & 1u;
      return ((k.blocked >> face) & 1u) ? kNone : c + k.step[face];
    }
    return across(c, face, 0.0, y, wrapped);
  }
  /// The two faces a disk moving with (vx, vy) may leave through: x bound, y bound.
  void exit_bounds(std::int32_t c, bool right, bool up, double& xb, double& yb) const {
    const CellInfo& ci = cell_[c];
    const Column& col = columns_[ci.col];
    const double xs[2] = {col.x0, col.x1};  // indexed, not branched: the direction is random
    xb = xs[right];
    const std::int32_t row = c - col.first + static_cast<std::int32_t>(up);
    yb = row == col.ny ? geom_.ly : row * col.hy;
  }

  /// Cell rectangle.
  struct Rect {
    double x0, x1, y0, y1;
  };
  Rect rect(std::int32_t c) const {
    const CellInfo& ci = cell_[c];
    const Column& col = columns_[ci.col];
    const std::int32_t row = c - col.first;
    return {col.x0, col.x1, row * col.hy, row + 1 == col.ny ? geom_.ly : (row + 1) * col.hy};
  }
  void bounds(std::int32_t c, double& x0, double& x1, double& y0, double& y1) const {
    const Rect r = rect(c);
    x0 = r.x0;
    x1 = r.x1;
    y0 = r.y0;
    y1 = r.y1;
  }
  /// Bit f set when face f of cell c is on the box boundary.
  std::uint8_t outer_faces(std::int32_t c) const { return cell_class(c).outer; }

  // ---- id views (tests, tools): built on first use, valid until the grid is rebuilt -------
  /// Neighbour cells of c, c itself included, sorted, each once.
  std::span<const std::int32_t> neighbours(std::int32_t c) const;
  /// Neighbours of the cell(s) across `face` that are not neighbours of c: the only cells a
  /// disk crossing that face must newly check (a third of them on a uniform grid). Sorted.
  std::span<const std::int32_t> new_neighbours(std::int32_t c, int face) const;
  /// Cell entered when leaving c through a face (face: 0 = -x, 1 = +x, 2 = -y, 3 = +y) at the
  /// point (x, y); kNone at a non-periodic outer face. `wrapped` reports a periodic wrap.
  std::int32_t across(std::int32_t c, int face, double x, double y, bool& wrapped) const;
  bool outer_face(std::int32_t c, int face) const;

  // ---- membership: each cell holds its disks in a fixed-capacity slot block -------------
  // A cell's members are one logical list: its slot block (capacity_per_cell() slots), then,
  // only while it holds more disks than that, its spilled members in a short side list. One
  // crowded cell therefore never doubles every cell's block (it did: a single Poisson outlier
  // at eta 0.012 made every block 32 slots, 13% more memory and a slower gather for the rest
  // of the run, seed by seed); the blocks grow only when crowding lasts (kMaxSpill). The list
  // order is what an unbounded block would hold: insert appends, erase moves the last member
  // into the hole.
  static constexpr std::size_t kMaxSpill = 64;
  void reset_membership(std::size_t n_disks);
  void insert(std::int32_t disk, std::int32_t cell);
  void erase(std::int32_t disk, std::int32_t cell);
  /// Renames every disk: disk i becomes new_of_old[i] (membership and order kept).
  void relabel(const std::vector<std::int32_t>& new_of_old);
  /// Calls f(disk) for the disks of a cell, in list order.
  template <class F>
  void for_each_member(std::int32_t cell, F&& f) const {
    const std::size_t cnt = count_[cell], cap = capacity_per_cell();
    const std::int32_t* blk = slots_.data() + (static_cast<std::size_t>(cell) << log_cap_);
    for (std::size_t k = 0; k < std::min(cnt, cap); ++k) f(blk[k]);
    if (cnt > cap)
      for (const Spilled& s : spill_)
        if (s.cell == cell) f(s.disk);
  }
  std::vector<std::int32_t> members(std::int32_t cell) const {
    std::vector<std::int32_t> m;
    for_each_member(cell, [&](std::int32_t j) { m.push_back(j); });
    return m;
  }
  /// Writes a crowded cell's spilled members (those beyond its block) to out, in list order;
  /// returns how many.
  std::size_t copy_spilled(std::int32_t cell, std::int32_t* out) const {
    std::size_t n = 0;
    for (const Spilled& s : spill_)
      if (s.cell == cell) out[n++] = s.disk;
    return n;
  }
  /// Disks held beyond their cell's block, over all cells.
  std::size_t spilled() const { return spill_.size(); }
  /// Cell of a disk (kNone if not inserted).
  std::int32_t cell_of(std::int32_t disk) const;
  std::int32_t first(std::int32_t cell) const {
    return count_[cell] ? slots_[static_cast<std::size_t>(cell) << log_cap_] : kNone;
  }
  std::int32_t next(std::int32_t disk) const;
  /// Hint for where the members of `cell` live (for prefetching).
  const std::int32_t* member_block(std::int32_t cell) const {
    return slots_.data() + (static_cast<std::size_t>(cell) << log_cap_);
  }
  std::size_t capacity_per_cell() const { return std::size_t{1} << log_cap_; }
  int log_capacity() const { return log_cap_; }
  const std::int32_t* slot_data() const { return slots_.data(); }
  const void* slot_address(std::int32_t disk) const { return &slot_of_[disk]; }
  const void* info_address(std::int32_t cell) const { return &cell_[cell]; }
  const std::uint16_t* count_data() const { return count_.data(); }
  std::uint32_t member_count(std::int32_t cell) const { return count_[cell]; }
  /// The longest image list (neighbours or fresh) of any class.
  std::size_t max_images() const { return max_images_; }

  const GridGeometry& geometry() const { return geom_; }
  const std::vector<Slab>& slabs() const { return slabs_; }
  std::size_t num_classes() const { return classes_.size(); }
  std::size_t bytes() const;

 private:
  struct CellInfo {
    std::int32_t cls;
    std::int32_t col;  ///< global column
  };
  struct Column {
    double x0, x1, hy;
    std::int32_t first;  ///< id of the cell in row 0
    std::int32_t ny;
    std::int32_t slab, local;  ///< slab and column within it
  };
  // The anchor of cell c in the column `dcol` columns away: that column's cell holding the
  // height where c begins.
  std::int32_t anchor_of(std::int32_t c, std::int32_t dcol) const {
    const std::int32_t g = cell_[c].col;
    const Column& own = columns_[g];
    const Column& other = columns_[g + dcol];
    const auto row = static_cast<std::int32_t>((c - own.first) * own.hy / other.hy);
    return other.first + std::min(row, other.ny - 1);
  }
  void finish_build();
  void grow(std::size_t needed);
  std::int32_t slab_of_x(double x) const;
  std::int32_t cell_in_slab(const Slab& s, std::int32_t col, std::int32_t row) const {
    return s.first_cell + col * s.ny + row;
  }

  GridGeometry geom_{};
  std::vector<Slab> slabs_;
  std::vector<Column> columns_;
  HugeVector<CellInfo> cell_;
  std::vector<CellClass> classes_;
  struct AnchorColumns {
    std::int32_t dcol[kMaxAnchors];  ///< per anchor: its global column minus the cell's own
  };
  std::vector<AnchorColumns> anchor_columns_;  // by class (apart: most classes have none)
  std::vector<Image> images_;
  std::vector<Offset> offsets_;  // the distinct shifts of images_, offsets_[0] = {0, 0}
  void build_id_views() const;
  mutable std::vector<std::int32_t> nbr_offset_, nbr_, fresh_offset_, fresh_;  // lazy id views
  // Membership.
  HugeVector<std::int32_t> slots_;  // cell c: slots_[c << log_cap_ ...], count_[c] used
  HugeVector<std::uint16_t> count_;
  HugeVector<std::int32_t> slot_of_;  // disk -> global slot index, -1 not inserted, kSpilled
  static constexpr std::int32_t kSpilled = -2;
  struct Spilled {
    std::int32_t cell, disk;
  };
  std::vector<Spilled> spill_;  // members beyond their block, each cell's in list order
  int log_cap_ = 2;
  std::size_t max_images_ = 0;
};

}  // namespace hardshock
