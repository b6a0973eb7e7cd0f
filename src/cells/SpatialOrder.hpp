#pragma once
/// \file SpatialOrder.hpp
/// The fast engine's memory order: disks sorted along a Hilbert curve over a grid of square
/// cells, so that disks near in space are near in memory (the pair loop then reads its
/// partners from cache, whatever order a file listed them in). As LAMMPS's atom_modify sort.

#include "core/State.hpp"

namespace granshear::cells {

/// The Hilbert order of the disks over cells `cellWidth` wide (x folded into the box, y too when
/// periodic; an open y axis spans the disks' extent), ties broken by id. It depends on the
/// positions and ids alone, so the same disks listed in any order get the same memory order.
Permutation hilbertOrder(const State& s, double cellWidth);

/// Distance along the Hilbert curve of cell (x, y) on a 2^bits × 2^bits grid.
std::uint64_t hilbertIndex(std::uint32_t x, std::uint32_t y, int bits);

} // namespace granshear::cells
