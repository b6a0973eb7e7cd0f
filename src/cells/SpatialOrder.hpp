#pragma once
/// \file SpatialOrder.hpp
/// The fast engine's memory order: disks sorted by the cell they lie in, cells in row-major
/// order (x fastest), as LAMMPS's atom_modify sort bins them. Disks near in space are then near
/// in memory, so the pair loop finds its partners in cache whatever order a file listed them in.
///
/// Row-major rather than a Hilbert or Morton curve: measured on this machine (periodic φ = 0.85,
/// N = 65,536, one thread, cells 1.7 σ), row-major cells ran 3.27e7 atom-steps/s, strips 4 cells
/// wide 3.09e7, a Hilbert curve 2.30e7. The pair loop walks partners j > i of each disk, and in
/// row-major order those are the next cells of its row and the row above: a forward stream.

#include "core/State.hpp"

namespace granshear::cells {

/// The disks sorted by cell of CellGrid::over(s, cellWidth) (the neighbour list's grid), ties
/// broken by id. It depends on the
/// positions and ids alone, so the same disks listed in any order get the same memory order.
Permutation cellOrder(const State& s, double cellWidth);

} // namespace granshear::cells
