#pragma once
// Initial state of a hard-disk gas, in the units of ../shared/PHYSICS.md: lengths in lambda1
// (the initial Enskog mean free path), speeds in u_rms1, times in tau1 = lambda1 / u_rms1.
#include <cstddef>

namespace hardshock {

/// Box and disk size for N disks at packing fraction eta in a box of aspect ratio Lx/Ly.
struct SystemGeometry {
  std::size_t n = 0;
  double packing_fraction = 0;
  double aspect_ratio = 1;
  double diameter = 0;        ///< d (lambda1)
  double lx = 0, ly = 0;      ///< box (lambda1)
  double number_density = 0;  ///< n1 = N / (Lx Ly) (lambda1^-2)
};

/// Geometry with lambda1 = 1/(sqrt(2 pi) d n b2(eta)) = 1 as the length unit.
SystemGeometry make_geometry(std::size_t n, double packing_fraction, double aspect_ratio);

/// Number of sites of the densest square lattice with spacing >= d that fits the box with walls:
/// the most disks the lattice start can place.
std::size_t lattice_capacity(const SystemGeometry& g);

/// The lattice of at least N sites with the widest spacing (>= d) that fits the box: nx columns
/// by ny rows ({0, 0} when none does). engine/lattice_start.hpp places the disks on it.
struct LatticeSites {
  std::size_t nx, ny;
};
LatticeSites lattice_sites(const SystemGeometry& g);

}  // namespace hardshock
