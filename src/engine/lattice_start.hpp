#pragma once
// The engine's start: N disks on a lattice (physics/initial_state.hpp gives the box, the disk
// size and the sites), as engine Disks drawn with the realization's Rng.
#include <vector>

#include "engine/rng.hpp"
#include "engine/simulation.hpp"
#include "physics/initial_state.hpp"

namespace hardshock {

/// N disks on a random subset of the sites of lattice_sites(g) (never overlapping, inside the
/// walls), equal speeds in random directions, zero total momentum, u_rms = 1 exactly (N > 1).
std::vector<Disk> lattice_start(const SystemGeometry& g, Rng& rng);

}  // namespace hardshock
