// CellGrid (engine/cell_grid.hpp): the geometric invariants the engine relies on, checked
// independently of the grid's own bookkeeping.
//   - the cells tile the box and locate() returns the cell containing a point;
//   - the neighbour relation is symmetric, reflexive and exactly "rectangles closer than d"
//     (periodic images included), computed here from the rectangles alone;
//   - any two points closer than d (minimum image) fall in neighbouring cells;
//   - across() enters an adjacent cell, and new_neighbours(c, face) u neighbours(c) covers the
//     neighbours of every cell a disk can enter through that face.
// Uniform grids and multi-slab layouts from choose_layout, with walls and periodic boundaries.
// Lengths in lambda1.
#include "engine/cell_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "engine/rng.hpp"

using namespace hardshock;

namespace {

struct Case {
  std::string name;
  GridGeometry g;
  bool slabs;              // density-adapted layout from choose_layout
  std::size_t bins = 64;   // density bins for choose_layout
  bool streaming = false;  // the dilute gas streams through the grid: stretched cells there
  bool narrow = false;     // given slabs, some one or two columns wide (narrow_slabs)
};

// Slabs one and two columns wide between wider ones, every neighbour's rows different: a cell
// here has images in up to four other slabs (the most anchors a cell can have).
void narrow_slabs(const GridGeometry& g, std::vector<double>& edges, std::vector<double>& sizes) {
  const double d = g.diameter;
  edges = {0.0};
  sizes.clear();
  const double widths[] = {6 * d, 2.4 * d, 1.3 * d, 1.5 * d, 1.1 * d, 5 * d, 2.2 * d};
  const double cells[] = {1.0 * d, 1.2 * d, 1.3 * d, 1.5 * d, 1.1 * d, 1.7 * d, 1.05 * d};
  for (int k = 0; k < 7; ++k) {
    edges.push_back(edges.back() + widths[k]);
    sizes.push_back(cells[k]);
  }
  edges.back() = g.lx;
}

std::string describe(const Case& c) {
  return c.name + (c.g.periodic_x ? " px" : " wx") + (c.g.periodic_y ? " py" : " wy");
}

// A density profile with a sharp front and a ramp: dense on the left (eta ~ 0.5), dilute on the
// right, like a shock. Counts per bin of width lx / bins.
std::vector<std::int64_t> shock_profile(const GridGeometry& g, std::size_t bins) {
  std::vector<std::int64_t> counts(bins);
  const double bin = g.lx / static_cast<double>(bins);
  const double area1 = 3.14159265358979 * g.diameter * g.diameter / 4;
  for (std::size_t b = 0; b < bins; ++b) {
    const double x = (b + 0.5) * bin / g.lx;
    double eta = x < 0.3 ? 0.5 : x < 0.5 ? 0.5 - (x - 0.3) * 2.4 : 0.012;
    if (b % 11 == 5) eta *= 0.2;  // an isolated thin dip
    counts[b] = static_cast<std::int64_t>(eta * bin * g.ly / area1);
  }
  return counts;
}

// <|v_x|>/<|v_y|> per bin beside shock_profile: gas at rest in the dense part, streaming at
// about 40 thermal speeds through the dilute part, a ramp between (stretched cells there).
std::vector<double> stream_profile(std::size_t bins) {
  std::vector<double> r(bins);
  for (std::size_t b = 0; b < bins; ++b) {
    const double x = (b + 0.5) / static_cast<double>(bins);
    r[b] = x < 0.3 ? 1.0 : x < 0.5 ? 1.0 + (x - 0.3) * 200 : 40.0;
  }
  return r;
}

void build(CellGrid& grid, const Case& c) {
  if (c.narrow) {
    std::vector<double> edges, sizes;
    narrow_slabs(c.g, edges, sizes);
    grid.build_slabs(c.g, edges, sizes);
    return;
  }
  if (!c.slabs) {
    grid.build_uniform(c.g, 1.7 * c.g.diameter);
    return;
  }
  std::vector<double> edges, sizes, aspects;
  CellGrid::choose_layout(c.g, shock_profile(c.g, c.bins),
                          c.streaming ? stream_profile(c.bins) : std::vector<double>{}, 1.0, edges,
                          sizes, aspects);
  grid.build_slabs(c.g, edges, sizes, aspects);
  if (c.streaming) {
    const auto [lo, hi] = std::minmax_element(aspects.begin(), aspects.end());
    ASSERT_EQ(*lo, 1.0) << c.name << ": the gas at rest must keep square cells";
    ASSERT_GE(*hi, 16.0) << c.name << ": the streaming gas must get stretched cells";
  }
  // The point of the slab cases: interfaces between slabs of different cell heights.
  std::set<std::int32_t> rows;
  for (const Slab& s : grid.slabs()) rows.insert(s.ny);
  ASSERT_GE(rows.size(), 3u) << c.name << ": layout has too few distinct cell heights";
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (int px = 0; px < 2; ++px)
    for (int py = 0; py < 2; ++py) {
      out.push_back({"uniform", {12.0, 3.0, px == 1, py == 1, 0.3}, false});
      out.push_back({"uniform-small", {1.0, 0.7, px == 1, py == 1, 0.2}, false});  // 2-4 cells
      // Many rows: interior cells take their images and class from the row below (finish_build).
      out.push_back({"uniform-tall", {4.0, 6.0, px == 1, py == 1, 0.1}, false});
      out.push_back({"slabs", {30.0, 2.0, px == 1, py == 1, 0.05}, true});
      out.push_back({"slabs-coarse", {8.0, 1.3, px == 1, py == 1, 0.09}, true, 8});
      out.push_back({"slabs-streaming", {30.0, 2.0, px == 1, py == 1, 0.05}, true, 64, true});
      out.push_back({"slabs-narrow", {2.0, 1.7, px == 1, py == 1, 0.1}, true, 0, false, true});
    }
  return out;
}

double gap1(double a0, double a1, double b0, double b1, bool periodic, double L) {
  auto g = [](double p0, double p1, double q0, double q1) {
    return std::max(0.0, std::max(p0, q0) - std::min(p1, q1));
  };
  double r = g(a0, a1, b0, b1);
  if (periodic) r = std::min({r, g(a0, a1, b0 + L, b1 + L), g(a0, a1, b0 - L, b1 - L)});
  return r;
}

double rect_distance(const CellGrid::Rect& a, const CellGrid::Rect& b, const GridGeometry& g) {
  const double gx = gap1(a.x0, a.x1, b.x0, b.x1, g.periodic_x, g.lx);
  const double gy = gap1(a.y0, a.y1, b.y0, b.y1, g.periodic_y, g.ly);
  return std::hypot(gx, gy);
}

bool is_neighbour(const CellGrid& grid, std::int32_t a, std::int32_t b) {
  const auto n = grid.neighbours(a);
  return std::find(n.begin(), n.end(), b) != n.end();
}

void min_image(double& dx, double& dy, const GridGeometry& g) {
  if (g.periodic_x) dx -= g.lx * std::round(dx / g.lx);
  if (g.periodic_y) dy -= g.ly * std::round(dy / g.ly);
}

}  // namespace

TEST(CellGrid, ChooseLayoutGivesValidSlabsFollowingTheDensity) {
  const GridGeometry g{30.0, 2.0, false, false, 0.05};
  std::vector<double> edges, sizes;
  CellGrid::choose_layout(g, shock_profile(g, 64), 1.0, edges, sizes);
  ASSERT_EQ(edges.size(), sizes.size() + 1);
  ASSERT_GE(sizes.size(), 3u) << "the profile should need several slabs";
  EXPECT_EQ(edges.front(), 0.0);
  EXPECT_EQ(edges.back(), g.lx);
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    EXPECT_LT(edges[k], edges[k + 1]);
    EXPECT_GE(sizes[k], g.diameter) << "slab " << k;
    EXPECT_GE(edges[k + 1] - edges[k], sizes[k] * (1 - 1e-12))
        << "slab " << k << " narrower than its cell";
    if (k > 0) {
      EXPECT_NE(sizes[k], sizes[k - 1]) << "adjacent slabs with equal size were not merged";
    }
  }
  // Dense left end gets finer cells than the dilute right end; target one disk per cell there:
  // the smallest level (a power of sqrt(2) times the minimum) at least s = sqrt(1/n), so from
  // s up to sqrt(2) s (the minimum, a diameter, when s is below it).
  EXPECT_LT(sizes.front(), sizes.back());
  const double n_dense = 0.5 / (3.14159265358979 * g.diameter * g.diameter / 4);
  const double target = std::max(1.0001 * g.diameter, std::sqrt(1.0 / n_dense));
  EXPECT_GE(sizes.front(), target * (1 - 1e-9));
  EXPECT_LT(sizes.front(), std::sqrt(2.0) * target);
}

TEST(CellGrid, StreamingGasGetsCellsStretchedAlongTheStreamAtTheSameArea) {
  // A disk crosses w x h cells at |v_x|/w + |v_y|/h: least at w/h = <|v_x|>/<|v_y|>. The
  // layout stretches each slab by that ratio (powers of 2, at most kMaxAspect), keeps the area
  // (so the pair tests per scan) of the square cell it would have had, and never goes below a
  // diameter in height.
  const GridGeometry g{30.0, 2.0, false, false, 0.05};
  const auto counts = shock_profile(g, 64);
  const auto ratio = stream_profile(64);
  std::vector<double> edges, sizes, square_edges, square_sizes, aspects;
  CellGrid::choose_layout(g, counts, ratio, 1.0, edges, sizes, aspects);
  CellGrid::choose_layout(g, counts, 1.0, square_edges, square_sizes);
  ASSERT_EQ(aspects.size(), sizes.size());
  CellGrid grid;
  grid.build_slabs(g, edges, sizes, aspects);
  const auto& slabs = grid.slabs();
  ASSERT_EQ(slabs.size(), sizes.size());
  double stretched_area = 0;
  for (std::size_t k = 0; k < slabs.size(); ++k) {
    const Slab& s = slabs[k];
    // The slab's own stream ratio: its bins' (all equal within a run up to quantisation).
    const auto b = static_cast<std::size_t>(0.5 * (s.x0 + s.x1) / g.lx * 64);
    const double want = std::min(ratio[b], CellGrid::kMaxAspect);
    EXPECT_LE(aspects[k], want * std::sqrt(2.0) * (1 + 1e-12)) << "slab " << k;
    EXPECT_GE(aspects[k], want / std::sqrt(2.0) * (1 - 1e-12)) << "slab " << k;
    EXPECT_GE(s.hy, g.diameter) << "slab " << k;
    EXPECT_GE(s.wx, g.diameter) << "slab " << k;
    const double target_area = sizes[k] * sizes[k];
    if (s.hy > 1.0001 * g.diameter * 1.01 && s.nx > 1 && s.ny > 1) {
      // Integer cell counts round each side by less than one cell: area within the product.
      const double tol = (1.0 + s.wx / (s.x1 - s.x0)) * (1.0 + s.hy / g.ly);
      EXPECT_LE(s.wx * s.hy, target_area * tol) << "slab " << k;
      EXPECT_GE(s.wx * s.hy, target_area / tol) << "slab " << k;
    }
    if (aspects[k] > 1) stretched_area += (s.x1 - s.x0) * g.ly;
  }
  EXPECT_GT(stretched_area, 0.4 * g.lx * g.ly) << "the streaming half was not stretched";
  // Without a stream the layout is the square one, bit for bit.
  std::vector<double> e2, s2, a2;
  CellGrid::choose_layout(g, counts, std::vector<double>(64, 1.0), 1.0, e2, s2, a2);
  EXPECT_EQ(e2, square_edges);
  EXPECT_EQ(s2, square_sizes);
  EXPECT_TRUE(std::all_of(a2.begin(), a2.end(), [](double a) { return a == 1.0; }));
}

TEST(CellGrid, ChooseLayoutMergesBinsNarrowerThanACell) {
  // Bins narrower than a diameter: every run must be merged until it holds a column.
  const GridGeometry g{2.0, 1.0, false, false, 0.05};
  std::vector<std::int64_t> counts(64);
  for (std::size_t b = 0; b < counts.size(); ++b)
    counts[b] = b % 3 == 0 ? 40 : (b % 3 == 1 ? 1 : 0);
  std::vector<double> edges, sizes;
  CellGrid::choose_layout(g, counts, 1.0, edges, sizes);
  ASSERT_EQ(edges.size(), sizes.size() + 1);
  EXPECT_EQ(edges.front(), 0.0);
  EXPECT_EQ(edges.back(), g.lx);
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    EXPECT_GE(sizes[k], g.diameter);
    EXPECT_GE(edges[k + 1] - edges[k], sizes[k] * (1 - 1e-12))
        << "slab " << k << " narrower than its cell";
  }
  CellGrid grid;
  EXPECT_NO_THROW(grid.build_slabs(g, edges, sizes));
}

TEST(CellGrid, CellsTileTheBoxAndLocateFindsTheContainingCell) {
  std::mt19937_64 rng(1);
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    CellGrid grid;
    build(grid, c);
    double area = 0;
    for (std::int32_t k = 0; k < grid.num_cells(); ++k) {
      const auto& r = grid.rect(k);
      ASSERT_LT(r.x0, r.x1);
      ASSERT_LT(r.y0, r.y1);
      ASSERT_GE(r.x0, 0.0);
      ASSERT_LE(r.x1, c.g.lx);
      ASSERT_GE(r.y0, 0.0);
      ASSERT_LE(r.y1, c.g.ly);
      // Cells are never thinner than a diameter unless the box itself is (one cell).
      if (c.g.lx >= c.g.diameter) {
        ASSERT_GE(r.x1 - r.x0, c.g.diameter * (1 - 1e-12));
      }
      if (c.g.ly >= c.g.diameter) {
        ASSERT_GE(r.y1 - r.y0, c.g.diameter * (1 - 1e-12));
      }
      area += (r.x1 - r.x0) * (r.y1 - r.y0);
      // outer_faces bit f <=> the face lies on the box boundary.
      const unsigned of = grid.outer_faces(k);
      EXPECT_EQ((of & 1u) != 0, r.x0 == 0.0) << "cell " << k;
      EXPECT_EQ((of & 2u) != 0, r.x1 == c.g.lx) << "cell " << k;
      EXPECT_EQ((of & 4u) != 0, r.y0 == 0.0) << "cell " << k;
      EXPECT_EQ((of & 8u) != 0, r.y1 == c.g.ly) << "cell " << k;
    }
    EXPECT_NEAR(area, c.g.lx * c.g.ly, 1e-9 * c.g.lx * c.g.ly);
    std::uniform_real_distribution<double> ux(0, c.g.lx), uy(0, c.g.ly);
    for (int k = 0; k < 20000; ++k) {
      const double x = ux(rng), y = uy(rng);
      const std::int32_t cell = grid.locate(x, y);
      ASSERT_GE(cell, 0);
      ASSERT_LT(cell, grid.num_cells());
      const auto& r = grid.rect(cell);
      ASSERT_TRUE(x >= r.x0 && x <= r.x1 && y >= r.y0 && y <= r.y1)
          << "(" << x << ", " << y << ") located in [" << r.x0 << "," << r.x1 << "]x[" << r.y0
          << "," << r.y1 << "]";
    }
  }
}

TEST(CellGrid, NeighbourRelationIsSymmetricReflexiveAndExactlyRectanglesCloserThanD) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    CellGrid grid;
    build(grid, c);
    const std::int32_t nc = grid.num_cells();
    for (std::int32_t a = 0; a < nc; ++a) {
      const auto n = grid.neighbours(a);
      ASSERT_TRUE(std::is_sorted(n.begin(), n.end())) << "cell " << a;
      ASSERT_EQ(std::adjacent_find(n.begin(), n.end()), n.end()) << "duplicate neighbour of " << a;
      ASSERT_TRUE(is_neighbour(grid, a, a)) << "cell " << a << " is not its own neighbour";
      // Listed neighbours: symmetric, and closer than d (no wasted pair checks) up to the
      // round-off of the cell edges.
      for (const std::int32_t b : n) {
        ASSERT_TRUE(is_neighbour(grid, b, a)) << "asymmetric: " << b << " lists no " << a;
        const double dist = rect_distance(grid.rect(a), grid.rect(b), c.g);
        ASSERT_LT(dist, c.g.diameter * (1 + 1e-9))
            << "cells " << a << " and " << b << " listed as neighbours, " << dist << " apart";
      }
      // Every cell closer than d is listed (the invariant the engine needs).
      for (std::int32_t b = 0; b < nc; ++b) {
        const double dist = rect_distance(grid.rect(a), grid.rect(b), c.g);
        if (dist < c.g.diameter * (1 - 1e-9) && !std::binary_search(n.begin(), n.end(), b))
          FAIL() << "cells " << a << " and " << b << " are " << dist
                 << " apart, d = " << c.g.diameter << ", but not neighbours";
      }
    }
  }
}

TEST(CellGrid, PointsCloserThanDiameterAreInNeighbouringCells) {
  std::mt19937_64 rng(2);
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    CellGrid grid;
    build(grid, c);
    const double d = c.g.diameter;
    std::uniform_real_distribution<double> ux(0, c.g.lx), uy(0, c.g.ly), u(0, 1);
    int tested = 0;
    for (int k = 0; k < 200000; ++k) {
      double x = ux(rng), y = uy(rng);
      // A share of the first points sit exactly on cell edges, where round-off matters most.
      if (k % 4 == 0) {
        const auto& r = grid.rect(grid.locate(x, y));
        if (k % 8 == 0)
          x = r.x1 == c.g.lx ? r.x0 : r.x1;
        else
          y = r.y1 == c.g.ly ? r.y0 : r.y1;
      }
      // Partner at distance r < d: mostly at the brink of contact.
      const double rr = d * (k % 3 == 0 ? u(rng) : 1.0 - 1e-12 * (1 + u(rng)));
      const double phi = 6.283185307179586 * u(rng);
      double x2 = x + rr * std::cos(phi), y2 = y + rr * std::sin(phi);
      if (c.g.periodic_x)
        x2 -= c.g.lx * std::floor(x2 / c.g.lx);
      else if (x2 < 0 || x2 > c.g.lx)
        continue;
      if (c.g.periodic_y)
        y2 -= c.g.ly * std::floor(y2 / c.g.ly);
      else if (y2 < 0 || y2 > c.g.ly)
        continue;
      double dx = x2 - x, dy = y2 - y;
      min_image(dx, dy, c.g);
      if (dx * dx + dy * dy >= d * d) continue;
      const std::int32_t a = grid.locate(x, y), b = grid.locate(x2, y2);
      ++tested;
      ASSERT_TRUE(is_neighbour(grid, a, b))
          << "points (" << x << ", " << y << ") and (" << x2 << ", " << y2 << ") are "
          << std::sqrt(dx * dx + dy * dy) << " < d = " << d << " apart, in cells " << a << " and "
          << b;
    }
    EXPECT_GT(tested, 50000);
  }
}

TEST(CellGrid, AcrossEntersAnAdjacentCell) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    CellGrid grid;
    build(grid, c);
    for (std::int32_t cell = 0; cell < grid.num_cells(); ++cell) {
      const auto& r = grid.rect(cell);
      for (int f = 0; f < 4; ++f) {
        const bool periodic = f < 2 ? c.g.periodic_x : c.g.periodic_y;
        for (int s = 0; s <= 8; ++s) {
          // Exit points along the face, ends included.
          const double frac = s / 8.0;
          const double x = f == 0 ? r.x0 : f == 1 ? r.x1 : r.x0 + frac * (r.x1 - r.x0);
          double y = f == 2 ? r.y0 : f == 3 ? r.y1 : r.y0 + frac * (r.y1 - r.y0);
          if (f < 2 && s == 8) y = std::nextafter(r.y1, r.y0);
          bool wrapped = true;
          const std::int32_t next = grid.across(cell, f, x, y, wrapped);
          if (grid.outer_face(cell, f) && !periodic) {
            EXPECT_EQ(next, CellGrid::kNone) << "cell " << cell << " face " << f;
            continue;
          }
          ASSERT_NE(next, CellGrid::kNone) << "cell " << cell << " face " << f;
          EXPECT_EQ(wrapped, grid.outer_face(cell, f)) << "cell " << cell << " face " << f;
          const auto& q = grid.rect(next);
          // The entered cell shares the face and contains the exit point's tangential coordinate.
          double xe = x, ye = y;
          if (wrapped) {
            if (f == 0) xe += c.g.lx;
            if (f == 1) xe -= c.g.lx;
            if (f == 2) ye += c.g.ly;
            if (f == 3) ye -= c.g.ly;
          }
          const double tol = 1e-12 * (c.g.lx + c.g.ly);
          if (f < 2) {
            EXPECT_NEAR(f == 0 ? q.x1 : q.x0, xe, tol) << "cell " << cell << " face " << f;
            EXPECT_TRUE(ye >= q.y0 - tol && ye <= q.y1 + tol) << "cell " << cell << " face " << f;
          } else {
            EXPECT_NEAR(f == 2 ? q.y1 : q.y0, ye, tol) << "cell " << cell << " face " << f;
            EXPECT_NEAR(q.x0, r.x0, tol);
            EXPECT_NEAR(q.x1, r.x1, tol);
          }
        }
      }
    }
  }
}

TEST(CellGrid, NewNeighboursCoverEveryCellEnteredThroughAFace) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    CellGrid grid;
    build(grid, c);
    for (std::int32_t cell = 0; cell < grid.num_cells(); ++cell) {
      const auto& r = grid.rect(cell);
      const auto old = grid.neighbours(cell);
      for (int f = 0; f < 4; ++f) {
        const auto fresh = grid.new_neighbours(cell, f);
        std::set<std::int32_t> have(old.begin(), old.end());
        have.insert(fresh.begin(), fresh.end());
        // Fresh cells are new: none of them was a neighbour already.
        for (const std::int32_t k : fresh)
          EXPECT_FALSE(std::binary_search(old.begin(), old.end(), k))
              << "cell " << cell << " face " << f << " lists old neighbour " << k << " as new";
        // Every cell the disk may enter, over the whole face.
        std::set<std::int32_t> entered;
        for (int s = 0; s <= 64; ++s) {
          const double y =
              f < 2 ? (s == 64 ? std::nextafter(r.y1, r.y0) : r.y0 + s / 64.0 * (r.y1 - r.y0))
                    : (f == 2 ? r.y0 : r.y1);
          const double x = f == 0 ? r.x0 : f == 1 ? r.x1 : r.x0 + s / 64.0 * (r.x1 - r.x0);
          bool wrapped;
          const std::int32_t next = grid.across(cell, f, x, y, wrapped);
          if (next != CellGrid::kNone) entered.insert(next);
        }
        for (const std::int32_t next : entered)
          for (const std::int32_t k : grid.neighbours(next))
            ASSERT_TRUE(have.count(k)) << "cell " << cell << " face " << f << " -> " << next
                                       << ": neighbour " << k << " is neither old nor new";
      }
    }
  }
}

TEST(CellGrid, MembershipListsInsertAndErase) {
  const GridGeometry g{5.0, 5.0, true, true, 0.4};
  CellGrid grid;
  grid.build_uniform(g, 1.0);
  grid.reset_membership(10);
  for (std::int32_t i = 0; i < 10; ++i) grid.insert(i, i % 3);
  grid.erase(3, 0);
  grid.erase(4, 1);
  grid.erase(0, 0);
  for (std::int32_t cell = 0; cell < 3; ++cell) {
    std::set<std::int32_t> got;
    for (std::int32_t j = grid.first(cell); j != CellGrid::kNone; j = grid.next(j))
      ASSERT_TRUE(got.insert(j).second) << "disk " << j << " listed twice";
    std::set<std::int32_t> want;
    for (std::int32_t i = 0; i < 10; ++i)
      if (i % 3 == cell && i != 3 && i != 4 && i != 0) want.insert(i);
    EXPECT_EQ(got, want) << "cell " << cell;
  }
  EXPECT_EQ(grid.first(4), CellGrid::kNone);
}

TEST(CellGrid, SlabNarrowerThanADiameterIsRejected) {
  const GridGeometry g{4.0, 2.0, false, false, 0.5};
  const double edges[] = {0.0, 0.2, 4.0};
  const double sizes[] = {0.6, 0.6};
  CellGrid grid;
  EXPECT_THROW(grid.build_slabs(g, edges, sizes), std::invalid_argument);
  const double bad_sizes[] = {0.6};
  EXPECT_THROW(grid.build_slabs(g, edges, std::span<const double>(bad_sizes, 1)),
               std::invalid_argument);
}

// The engine's view: images(c) lists (cell c + delta, periodic shift s) so that a disk b of that
// cell is at b + s in c's frame, with no minimum-image search per pair. Every pair of points
// closer than d must be found through one of these images, at its true distance.
TEST(CellGrid, ImagesCarryTheRightPeriodicShift) {
  std::mt19937_64 rng(3);
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    CellGrid grid;
    build(grid, c);
    const double d = c.g.diameter;
    std::uniform_real_distribution<double> ux(0, c.g.lx), uy(0, c.g.ly), u(0, 1);
    int tested = 0;
    for (int k = 0; k < 100000; ++k) {
      const double x = ux(rng), y = uy(rng);
      const double rr = d * (k % 3 == 0 ? u(rng) : 1.0 - 1e-9 * (1 + u(rng)));
      const double phi = 6.283185307179586 * u(rng);
      double x2 = x + rr * std::cos(phi), y2 = y + rr * std::sin(phi);
      if (c.g.periodic_x)
        x2 -= c.g.lx * std::floor(x2 / c.g.lx);
      else if (x2 < 0 || x2 > c.g.lx)
        continue;
      if (c.g.periodic_y)
        y2 -= c.g.ly * std::floor(y2 / c.g.ly);
      else if (y2 < 0 || y2 > c.g.ly)
        continue;
      const std::int32_t a = grid.locate(x, y), b = grid.locate(x2, y2);
      ++tested;
      bool found = false;
      const CellGrid::Origins from = grid.origins(a);
      for (const auto& im : grid.images(grid.cell_class(a))) {
        const auto& o = grid.offset(im);
        if (CellGrid::image_cell(from, im) == b && std::hypot(x - (x2 + o.sx), y - (y2 + o.sy)) < d)
          found = true;
      }
      ASSERT_TRUE(found) << "points (" << x << ", " << y << ") in cell " << a << " and (" << x2
                         << ", " << y2 << ") in cell " << b << ", " << rr << " apart: no image of "
                         << b << " brings them within d";
    }
    EXPECT_GT(tested, 20000);
  }
}

// After a disk leaves c through `face` into t (shifted by one box when the face wraps), t's
// images must all be known: either an image of c re-expressed in the new frame (shift minus the
// wrap) or one of fresh_images(c, face).
TEST(CellGrid, FreshImagesCoverTheNewCellsImages) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(describe(c));
    CellGrid grid;
    build(grid, c);
    for (std::int32_t cell = 0; cell < grid.num_cells(); ++cell) {
      const auto& k = grid.cell_class(cell);
      const auto r = grid.rect(cell);
      for (int f = 0; f < 4; ++f) {
        for (int s = 0; s <= 16; ++s) {
          const double y =
              f < 2 ? (s == 16 ? std::nextafter(r.y1, r.y0) : r.y0 + s / 16.0 * (r.y1 - r.y0))
                    : (f == 2 ? r.y0 : r.y1);
          bool wrapped = false;
          const std::int32_t t = grid.across(cell, f, f == 0 ? r.x0 : r.x1, y, wrapped);
          if (t == CellGrid::kNone) continue;
          const double wx = wrapped && f < 2 ? (f == 1 ? c.g.lx : -c.g.lx) : 0.0;
          const double wy = wrapped && f >= 2 ? (f == 3 ? c.g.ly : -c.g.ly) : 0.0;
          const CellGrid::Origins from_t = grid.origins(t), from = grid.origins(cell);
          for (const auto& im_need : grid.images(grid.cell_class(t))) {
            const std::int32_t target = CellGrid::image_cell(from_t, im_need);
            const auto& need = grid.offset(im_need);
            bool ok = false;
            for (const auto& im_old : grid.images(k)) {
              const auto& old = grid.offset(im_old);
              ok = ok || (CellGrid::image_cell(from, im_old) == target &&
                          std::abs(old.sx - wx - need.sx) < 1e-9 * c.g.lx &&
                          std::abs(old.sy - wy - need.sy) < 1e-9 * c.g.ly);
            }
            for (const auto& im_fr : grid.fresh_images(k, f)) {
              const auto& fr = grid.offset(im_fr);
              ok = ok || (CellGrid::image_cell(from, im_fr) == target &&
                          std::abs(fr.sx - need.sx) < 1e-9 * c.g.lx &&
                          std::abs(fr.sy - need.sy) < 1e-9 * c.g.ly);
            }
            ASSERT_TRUE(ok) << "cell " << cell << " face " << f << " -> " << t << ": image (cell "
                            << target << ", " << need.sx << ", " << need.sy
                            << ") is neither old nor fresh";
          }
        }
      }
    }
  }
}

// Crowded cells spill beyond their slot block (and the blocks grow once more than kMaxSpill
// disks are spilled): the member lists must stay exactly those of unbounded lists where insert
// appends and erase moves the last member into the hole (the scan order, so the engine's
// results, depend on it).
TEST(CellGrid, SpilledMembersKeepTheListOrderOfUnboundedBlocks) {
  const GridGeometry g{6.0, 6.0, true, true, 0.1};
  CellGrid grid;
  grid.build_uniform(g, 1.0);
  const std::int32_t nc = grid.num_cells();
  const std::size_t n = 400;
  grid.reset_membership(n);  // about 11 per cell on average, if all were in: blocks of 32
  const std::size_t cap0 = grid.capacity_per_cell();
  std::vector<std::vector<std::int32_t>> want(nc);
  std::vector<std::int32_t> cell_of(n, CellGrid::kNone);
  Rng rng(7);
  std::size_t max_spill = 0;
  for (int step = 0; step < 20000; ++step) {
    const auto i = static_cast<std::int32_t>(rng.next() % n);
    // Crowd cells 0 and 1 (so they spill), spread the rest.
    const auto c =
        static_cast<std::int32_t>(rng.next() % 4 == 0 ? rng.next() % nc : rng.next() % 2);
    if (cell_of[i] != CellGrid::kNone) {
      auto& l = want[cell_of[i]];
      const auto it = std::find(l.begin(), l.end(), i);
      *it = l.back();
      l.pop_back();
      grid.erase(i, cell_of[i]);
      cell_of[i] = CellGrid::kNone;
    } else {
      want[c].push_back(i);
      grid.insert(i, c);
      cell_of[i] = c;
    }
    max_spill = std::max(max_spill, grid.spilled());
    if (step % 97 == 0 || step > 19900) {
      for (std::int32_t k = 0; k < nc; ++k) {
        ASSERT_EQ(grid.members(k), want[k]) << "cell " << k << " at step " << step;
        ASSERT_EQ(grid.member_count(k), want[k].size());
        std::vector<std::int32_t> walked;
        for (std::int32_t j = grid.first(k); j != CellGrid::kNone; j = grid.next(j))
          walked.push_back(j);
        ASSERT_EQ(walked, want[k]) << "first/next of cell " << k << " at step " << step;
      }
      for (std::size_t j = 0; j < n; ++j)
        ASSERT_EQ(grid.cell_of(static_cast<std::int32_t>(j)), cell_of[j]) << "disk " << j;
    }
  }
  EXPECT_GT(max_spill, 0u) << "the test never spilled (block " << cap0 << ")";
  EXPECT_GT(grid.capacity_per_cell(), cap0) << "lasting crowding should grow the blocks";
  EXPECT_LE(grid.spilled(), CellGrid::kMaxSpill);
  // Renaming keeps the lists (renamed).
  std::vector<std::int32_t> new_of_old(n);
  for (std::size_t j = 0; j < n; ++j) new_of_old[j] = static_cast<std::int32_t>(n - 1 - j);
  grid.relabel(new_of_old);
  for (std::int32_t k = 0; k < nc; ++k) {
    std::vector<std::int32_t> renamed;
    for (const std::int32_t j : want[k]) renamed.push_back(new_of_old[j]);
    EXPECT_EQ(grid.members(k), renamed) << "cell " << k << " after relabel";
  }
}

// A single crowded cell spills instead of growing every block.
TEST(CellGrid, OneCrowdedCellDoesNotGrowTheBlocks) {
  const GridGeometry g{6.0, 6.0, true, true, 0.1};
  CellGrid grid;
  grid.build_uniform(g, 1.0);
  grid.reset_membership(36);
  const std::size_t cap = grid.capacity_per_cell();
  const auto extra = static_cast<std::int32_t>(cap + 5);
  for (std::int32_t i = 0; i < extra; ++i) grid.insert(i, 3);
  EXPECT_EQ(grid.capacity_per_cell(), cap);
  EXPECT_EQ(grid.spilled(), 5u);
  EXPECT_EQ(grid.member_count(3), static_cast<std::uint32_t>(extra));
  for (std::int32_t i = 0; i < extra; ++i) grid.erase(i, 3);
  EXPECT_EQ(grid.spilled(), 0u);
  EXPECT_EQ(grid.member_count(3), 0u);
}

// Where slabs' rows do not line up, the images across the interface count from a per-cell
// anchor, so the rows of an interface column share a few classes: the class count (what a scan
// there reads: the class and its images) must not grow with the number of rows. Before
// anchors, every interface cell had a class of its own: 16,000 in a 120,000-disk shock. (The
// smaller box is 8 high, not 2: at 2 its slabs' rows happen to line up 2:1, which gives fewer
// classes than rows in general do.)
TEST(CellGrid, SlabInterfacesShareClassesHoweverManyRows) {
  for (int px = 0; px < 2; ++px)
    for (int py = 0; py < 2; ++py) {
      std::size_t classes[2], cells[2], interface_cells[2];
      for (int tall = 0; tall < 2; ++tall) {
        const Case c{"slabs", {30.0, tall ? 32.0 : 8.0, px == 1, py == 1, 0.05}, true};
        SCOPED_TRACE(describe(c) + (tall ? " tall" : ""));
        CellGrid grid;
        build(grid, c);
        classes[tall] = grid.num_classes();
        cells[tall] = static_cast<std::size_t>(grid.num_cells());
        interface_cells[tall] = 0;
        for (std::int32_t cell = 0; cell < grid.num_cells(); ++cell)
          interface_cells[tall] += grid.cell_class(cell).anchors > 0 ? 1 : 0;
      }
      SCOPED_TRACE(describe({"slabs", {30.0, 8.0, px == 1, py == 1, 0.05}, true}));
      ASSERT_GT(cells[1], 3 * cells[0]) << "the tall box must have ~4x the cells";
      ASSERT_GT(interface_cells[1], 3 * interface_cells[0]) << "and ~4x the interface cells";
      EXPECT_LE(classes[1], classes[0] + classes[0] / 4)
          << classes[0] << " classes for " << cells[0] << " cells (" << interface_cells[0]
          << " at interfaces), " << classes[1] << " for " << cells[1] << " cells ("
          << interface_cells[1] << " at interfaces)";
    }
}

// The narrow layout is there to give cells several anchors: check that it does.
TEST(CellGrid, NarrowSlabsGiveCellsUpToFourAnchors) {
  const GridGeometry g{2.0, 1.7, false, false, 0.1};
  std::vector<double> edges, sizes;
  narrow_slabs(g, edges, sizes);
  CellGrid grid;
  grid.build_slabs(g, edges, sizes);
  int most = 0;
  for (std::int32_t cell = 0; cell < grid.num_cells(); ++cell)
    most = std::max<int>(most, grid.cell_class(cell).anchors);
  EXPECT_EQ(most, CellGrid::kMaxAnchors);
}
