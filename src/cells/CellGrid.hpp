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

#include "core/Floor.hpp"
#include "core/InstructionSet.hpp"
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
    /// that round-off at an edge stays inside). Inline: the list build computes it in its
    /// instruction set's clone (core/InstructionSet.hpp).
    GRANSHEAR_INLINE std::uint32_t cellOf(double x, double y) const {
        const int cx = index(fold(x, Lx), wx, nx);
        const int cy = index((periodicY ? fold(y, Ly) : y) - yBase, wy, ny);
        return static_cast<std::uint32_t>(cy * nx + cx);
    }

private:
    GRANSHEAR_INLINE static int index(double coord, double width, int count) {
        const double c = floorExact(coord / width); // compared as a double; NaN lands in cell 0
        return c > 0.0 ? (c < count - 1 ? static_cast<int>(c) : count - 1) : 0;
    }
    GRANSHEAR_INLINE static double fold(double v, double L) {
        // Most positions lie in [0, L) already, and where v / L cannot round up to 1 (below
        // L (1 − 2^-50)) the floor is 0 and the fold gives v itself: no division there.
        return v >= 0.0 && v <= L * (1.0 - 0x1p-50) ? v : v - L * floorExact(v / L);
    }
};

} // namespace granshear::cells
