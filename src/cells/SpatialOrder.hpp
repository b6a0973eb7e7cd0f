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
///
/// Within a cell the order matters too, from some 65,536 disks on: a cell's disks in random
/// order cost the weighed pair loop 8% at 65,536 cold disks (16.9 against 15.6 ns per
/// atom-step, the same pairs; a sub-order by y gave 15.5–15.8, by x 15.5–16.3, strips of 44 or
/// 64 cells no gain), and the branching loop 38%. Ties within a cell are broken by id where the
/// ids follow space, as in every packing granshear places (Placement.hpp) and so in every
/// committed result; else (a shuffled or foreign file) by position, y then x.

#include "core/State.hpp"

#include <cstdint>

namespace granshear::cells {

/// How the disks of one cell are ordered.
enum class WithinCell : std::uint8_t { ById, ByPosition };

/// ById when the ids follow space: taken by id, the median distance (nearest image along a
/// periodic y) between the y of one disk and the next is at most 2 `cellWidth`. granshear's
/// packings measure about 1 σ (1.01 for a quenched 4,096-disk packing); random ids L_y / 4. Only y
/// is looked at: shear moves disks along x by amounts that grow with the strain, along y it leaves
/// them.
WithinCell withinCellOrder(const State& s, double cellWidth);

/// The disks sorted by cell of CellGrid::over(s, cellWidth) (the neighbour list's grid), within
/// a cell by `within` (ties by id). It depends on the positions and ids alone, so the same disks
/// listed in any order get the same memory order.
Permutation cellOrder(const State& s, double cellWidth, WithinCell within = WithinCell::ById);

} // namespace granshear::cells
