#include "cells/CellGrid.hpp"

#include "core/Floor.hpp"

#include <algorithm>
#include <cmath>

namespace granshear::cells {

namespace {
constexpr long kMaxCellsPerSide = 1L << 20;

int cellsAlong(double length, double width, long cap) {
    const double c = floorExact(length / width); // may exceed a long: clamped as a double
    return static_cast<int>(std::clamp(c, 1.0, static_cast<double>(cap)));
}
} // namespace

CellGrid CellGrid::over(const State& s, double width) {
    CellGrid g;
    const std::size_t n = s.size();
    g.Lx = s.box.Lx;
    g.Ly = s.box.Ly;
    g.periodicY = s.box.periodicY;
    g.nx = cellsAlong(g.Lx, width, kMaxCellsPerSide);
    g.wx = g.Lx / g.nx;
    const long rowsCap = std::min(kMaxCellsPerSide, static_cast<long>(n) / g.nx + 1);
    if (g.periodicY) {
        g.ny = cellsAlong(g.Ly, width, rowsCap);
        g.wy = g.Ly / g.ny;
    } else if (n > 0) {
        const auto [lo, hi] = std::minmax_element(s.y.begin(), s.y.end());
        g.yBase = *lo;
        const double range = *hi - *lo;
        g.ny = cellsAlong(range, width, rowsCap);
        g.wy = range > 0.0 ? range / g.ny : 1.0;
    }
    return g;
}

} // namespace granshear::cells
