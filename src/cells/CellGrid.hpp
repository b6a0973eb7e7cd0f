#pragma once
/// \file CellGrid.hpp
/// The cell grid of the fast engine, one for its neighbour list and its memory order (so the
/// list built right after a sort finds its rows already in order).
///
/// Cells are at least `width` wide: nx = ⌊L_x / width⌋ along x; along a periodic y likewise,
/// along an open y over the disks' extent [y_min, y_max]. At most 2^20 cells along x and
/// N / n_x + 1 rows, so at most N + 2^20 cells (fewer, wider ones beyond that): a disk far from
/// the rest, or a file's huge empty box, cannot make the grid large. Cells are never narrower
/// than `width`. Cells are numbered row-major, x fastest.

#include "core/State.hpp"

#include <cstdint>

namespace granshear::cells {

struct CellGrid {
    int nx = 1, ny = 1;
    double wx = 1.0, wy = 1.0; ///< cell widths
    double Lx = 1.0, Ly = 1.0;
    double yBase = 0.0; ///< lower edge of row 0 along an open y (the lowest disk)
    bool periodicY = false;

    static CellGrid over(const State& s, double width);
    std::size_t cells() const {
        return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
    }
    /// The cell of a position (folded into the box along periodic axes, clamped to the grid so
    /// that round-off at an edge stays inside).
    std::uint32_t cellOf(double x, double y) const;
};

} // namespace granshear::cells
