#include "cells/SpatialOrder.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

namespace granshear::cells {

std::uint64_t hilbertIndex(std::uint32_t x, std::uint32_t y, int bits) {
    // From the coarsest quadrant down: add the quadrant's place along the curve, then turn the
    // frame so that the sub-square is traversed as the curve enters it.
    const std::uint32_t side = 1u << bits;
    std::uint64_t d = 0;
    for (std::uint32_t q = side >> 1; q > 0; q >>= 1) {
        const std::uint32_t rx = (x & q) ? 1 : 0, ry = (y & q) ? 1 : 0;
        d += std::uint64_t{q} * q * ((3 * rx) ^ ry);
        if (ry == 0) {
            if (rx == 1) x = side - 1 - x, y = side - 1 - y;
            std::swap(x, y);
        }
    }
    return d;
}

Permutation hilbertOrder(const State& s, double cellWidth) {
    const std::size_t n = s.size();
    Permutation order(n);
    std::iota(order.begin(), order.end(), std::uint32_t{0});
    if (n == 0) return order;
    const double Lx = s.box.Lx, Ly = s.box.Ly;
    const auto fold = [](double v, double L) { return v - L * std::floor(v / L); };
    double yLo = 0.0, yHi = Ly;
    if (!s.box.periodicY) {
        const auto [lo, hi] = std::minmax_element(s.y.begin(), s.y.end());
        yLo = *lo;
        yHi = *hi;
    }
    // At most 2^15 cells a side: finer than that gains no locality at a million disks.
    const auto cells = [&](double L) {
        return std::clamp(static_cast<long>(L / cellWidth), 1L, 1L << 15);
    };
    const long nx = cells(Lx), ny = cells(yHi - yLo);
    int bits = 1;
    while ((1L << bits) < std::max(nx, ny)) ++bits;
    std::vector<std::uint64_t> key(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double px = fold(s.x[i], Lx);
        const double py = s.box.periodicY ? fold(s.y[i], Ly) : s.y[i] - yLo;
        const auto cell = [](double v, double L, long count) {
            return static_cast<std::uint32_t>(
                std::clamp(static_cast<long>(v / L * static_cast<double>(count)), 0L, count - 1));
        };
        key[i] = hilbertIndex(cell(px, Lx, nx), cell(py, std::max(yHi - yLo, 1e-300), ny), bits);
    }
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return std::tie(key[a], s.id[a], a) < std::tie(key[b], s.id[b], b);
    });
    return order;
}

} // namespace granshear::cells
