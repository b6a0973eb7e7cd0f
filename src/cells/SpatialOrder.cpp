#include "cells/SpatialOrder.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

namespace granshear::cells {

Permutation cellOrder(const State& s, double cellWidth) {
    const std::size_t n = s.size();
    Permutation order(n);
    std::iota(order.begin(), order.end(), std::uint32_t{0});
    if (n == 0) return order;
    const double Lx = s.box.Lx, Ly = s.box.Ly;
    const auto fold = [](double v, double L) { return v - L * std::floor(v / L); };
    double yLo = 0.0, height = Ly;
    if (!s.box.periodicY) {
        const auto [lo, hi] = std::minmax_element(s.y.begin(), s.y.end());
        yLo = *lo;
        height = std::max(*hi - *lo, cellWidth);
    }
    // At most 2^20 cells a side and about N cells in all: a disk far from the rest cannot make
    // the grid large.
    const auto count = [&](double L) {
        return std::clamp(static_cast<long>(L / cellWidth), 1L, 1L << 20);
    };
    const long nx = count(Lx);
    const long ny = std::min(count(height), static_cast<long>(n) / nx + 1);
    const auto cell = [](double v, double L, long cells) {
        return std::clamp(static_cast<long>(v / L * static_cast<double>(cells)), 0L, cells - 1);
    };
    std::vector<long> key(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double py = s.box.periodicY ? fold(s.y[i], Ly) : s.y[i] - yLo;
        key[i] = cell(py, height, ny) * nx + cell(fold(s.x[i], Lx), Lx, nx);
    }
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return std::tie(key[a], s.id[a], a) < std::tie(key[b], s.id[b], b);
    });
    return order;
}

} // namespace granshear::cells
