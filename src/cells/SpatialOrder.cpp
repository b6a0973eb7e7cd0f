#include "cells/SpatialOrder.hpp"

#include "cells/CellGrid.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

namespace granshear::cells {

Permutation cellOrder(const State& s, double cellWidth) {
    const std::size_t n = s.size();
    Permutation order(n);
    std::iota(order.begin(), order.end(), std::uint32_t{0});
    const CellGrid grid = CellGrid::over(s, cellWidth);
    std::vector<std::uint32_t> cell(n);
    for (std::size_t i = 0; i < n; ++i) cell[i] = grid.cellOf(s.x[i], s.y[i]);
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return std::tie(cell[a], s.id[a], a) < std::tie(cell[b], s.id[b], b);
    });
    return order;
}

} // namespace granshear::cells
