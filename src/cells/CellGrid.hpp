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
#include <cstring>
#include <utility>

namespace granshear::cells {

/// The least and the greatest of v[0, n) (n > 0): std::minmax_element's values, four lanes at a
/// time (GCC does not vectorise a min or max reduction without -ffast-math). As it, a NaN after
/// the first value is passed over; a first NaN is kept (the grid: every position then lands in
/// cell 0).
std::pair<double, double> valueExtent(const double* v, std::size_t n);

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

    /// cellOf(x[i], y[i]) into cell[i] for i in [lo, hi), the same cells. Four at a time where
    /// the four need no fold (they lie in the box, as nearly all do), so that the divisions go
    /// four to an instruction in an AVX2 clone.
    GRANSHEAR_INLINE void cellsOf(const double* __restrict x, const double* __restrict y,
                                  std::uint32_t* __restrict cell, std::size_t lo,
                                  std::size_t hi) const {
        using Four = double __attribute__((vector_size(4 * sizeof(double))));
        using FourInts = std::int32_t __attribute__((vector_size(4 * sizeof(std::int32_t))));
        const double xTop = Lx * (1.0 - 0x1p-50), yTop = Ly * (1.0 - 0x1p-50);
        const double lastX = nx - 1, lastY = ny - 1;
        std::size_t i = lo;
        for (; i + 4 <= hi; i += 4) {
            Four xs, ys;
            std::memcpy(&xs, x + i, sizeof xs);
            std::memcpy(&ys, y + i, sizeof ys);
            auto in = (xs >= 0.0) & (xs <= xTop);
            if (periodicY) in &= (ys >= 0.0) & (ys <= yTop);
            if (!(in[0] & in[1] & in[2] & in[3])) {
                for (std::size_t k = i; k < i + 4; ++k) cell[k] = cellOf(x[k], y[k]);
                continue;
            }
            Four qx = xs / wx, qy = (ys - (periodicY ? 0.0 : yBase)) / wy;
            qx = qx > 0.0 ? qx : 0.0; // as index(), lane by lane
            qy = qy > 0.0 ? qy : 0.0;
            qx = qx < lastX ? qx : lastX;
            qy = qy < lastY ? qy : lastY;
            const FourInts c =
                __builtin_convertvector(qy, FourInts) * nx + __builtin_convertvector(qx, FourInts);
            std::memcpy(cell + i, &c, sizeof c);
        }
        for (; i < hi; ++i) cell[i] = cellOf(x[i], y[i]);
    }

private:
    /// ⌊coord / width⌋ clamped to [0, count − 1]; NaN lands in cell 0. Clamped as a double and
    /// then truncated, which for a quotient in [0, count − 1] is its floor: no floor taken, and
    /// a loop of it vectorises (the list build's, in its AVX2 clone).
    GRANSHEAR_INLINE static int index(double coord, double width, int count) {
        double q = coord / width;
        q = q > 0.0 ? q : 0.0; // NaN too
        const double last = count - 1;
        return static_cast<int>(q < last ? q : last);
    }
    GRANSHEAR_INLINE static double fold(double v, double L) {
        // Most positions lie in [0, L) already, and where v / L cannot round up to 1 (below
        // L (1 − 2^-50)) the floor is 0 and the fold gives v itself: no division there.
        return v >= 0.0 && v <= L * (1.0 - 0x1p-50) ? v : v - L * floorExact(v / L);
    }
};

} // namespace granshear::cells
