#include "cells/CellGrid.hpp"

#include "core/Floor.hpp"
#include "core/InstructionSet.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

namespace granshear::cells {

namespace {
constexpr long kMaxCellsPerSide = 1L << 20;

int cellsAlong(double length, double width, long cap) {
    // May exceed a long: clamped as a double; a NaN extent (a NaN position) takes one cell.
    const double c = floorExact(length / width);
    return c >= 1.0 ? static_cast<int>(std::min(c, static_cast<double>(cap))) : 1;
}
} // namespace

GRANSHEAR_CLONES_AVX2 std::pair<double, double> valueExtent(const double* v, std::size_t n) {
    using Four = double __attribute__((vector_size(4 * sizeof(double))));
    Four lo = Four{} + v[0], hi = lo;
    std::size_t i = 1;
    for (; i + 4 <= n; i += 4) {
        Four x;
        std::memcpy(&x, v + i, sizeof x);
        lo = x < lo ? x : lo;
        hi = x > hi ? x : hi;
    }
    double least = lo[0], greatest = hi[0];
    for (int k = 1; k < 4; ++k) {
        least = lo[k] < least ? lo[k] : least;
        greatest = hi[k] > greatest ? hi[k] : greatest;
    }
    for (; i < n; ++i) {
        least = v[i] < least ? v[i] : least;
        greatest = v[i] > greatest ? v[i] : greatest;
    }
    return {least, greatest};
}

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
        const auto [lo, hi] = valueExtent(s.y.data(), n);
        g.yBase = lo;
        const double range = hi - lo;
        g.ny = cellsAlong(range, width, rowsCap);
        g.wy = range > 0.0 ? range / g.ny : 1.0;
    }
    return g;
}

} // namespace granshear::cells
