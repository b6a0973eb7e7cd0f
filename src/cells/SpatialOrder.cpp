#include "cells/SpatialOrder.hpp"

#include "cells/CellGrid.hpp"
#include "core/MinimumImage.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

namespace granshear::cells {

WithinCell withinCellOrder(const State& s, double cellWidth) {
    const std::size_t n = s.size();
    if (n < 2) return WithinCell::ById;
    const Permutation byId = idOrder(s);
    const Separation sep(s.box);
    std::vector<double> dy(n - 1);
    for (std::size_t k = 1; k < n; ++k) {
        const double d = s.y[byId[k]] - s.y[byId[k - 1]];
        const double a = std::abs(s.box.periodicY ? sep.dyFor<false>(d) : d);
        dy[k - 1] = std::isnan(a) ? HUGE_VAL : a; // a total order for nth_element
    }
    const auto median = dy.begin() + static_cast<std::ptrdiff_t>(dy.size() / 2);
    std::nth_element(dy.begin(), median, dy.end());
    return *median <= 2.0 * cellWidth ? WithinCell::ById : WithinCell::ByPosition;
}

Permutation cellOrder(const State& s, double cellWidth, WithinCell within) {
    const std::size_t n = s.size();
    Permutation order(n);
    std::iota(order.begin(), order.end(), std::uint32_t{0});
    const CellGrid grid = CellGrid::over(s, cellWidth);
    std::vector<std::uint32_t> cell(n);
    for (std::size_t i = 0; i < n; ++i) cell[i] = grid.cellOf(s.x[i], s.y[i]);
    if (within == WithinCell::ById) {
        std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
            return std::tie(cell[a], s.id[a], a) < std::tie(cell[b], s.id[b], b);
        });
    } else {
        // NaN (a state gone wrong between health checks) compares as 0: a total order for sort.
        const auto key = [](const std::vector<double>& v) {
            std::vector<double> k(v);
            for (double& e : k) e = std::isnan(e) ? 0.0 : e;
            return k;
        };
        const std::vector<double> ky = key(s.y), kx = key(s.x);
        std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
            return std::tie(cell[a], ky[a], kx[a], s.id[a], a) <
                   std::tie(cell[b], ky[b], kx[b], s.id[b], b);
        });
    }
    return order;
}

} // namespace granshear::cells
