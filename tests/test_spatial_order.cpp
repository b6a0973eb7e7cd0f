// Memory order (cells/SpatialOrder, issue 13): the cell engine keeps disks sorted by cell, cells
// row by row, each cell by ids; the order depends on positions and ids alone.

#include "Support.hpp"

#include "cells/SpatialOrder.hpp"

#include <algorithm>

namespace granshear::test {
namespace {

TEST(CellOrder, WalksTheCellsRowByRowAndEachCellByIds) {
    const State s = randomState(3000, 0.8, false, 1.5, 2);
    const double w = 1.7;
    const Permutation a = cells::cellOrder(s, w);
    const long nx = static_cast<long>(s.box.Lx / w), ny = static_cast<long>(s.box.Ly / w);
    const auto cellOf = [&](std::size_t i) {
        const auto c = [](double v, double L, long n) {
            return std::min(static_cast<long>(v / L * static_cast<double>(n)), n - 1);
        };
        return c(s.y[i], s.box.Ly, ny) * nx + c(s.x[i], s.box.Lx, nx);
    };
    for (std::size_t k = 1; k < a.size(); ++k) {
        const long c0 = cellOf(a[k - 1]), c1 = cellOf(a[k]);
        ASSERT_LE(c0, c1) << k;
        if (c0 == c1) {
            EXPECT_LT(s.id[a[k - 1]], s.id[a[k]]) << k;
        }
    }
}

TEST(CellOrder, DependsOnPositionsAndIdsNotOnTheInputOrder) {
    for (bool walled : {false, true}) {
        const State s = randomState(2000, 0.8, walled, 1.5, 17);
        const Permutation a = cells::cellOrder(s, 1.7);
        State t = s;
        permute(t, shuffled(s.size(), 5));
        const Permutation b = cells::cellOrder(t, 1.7);
        for (std::size_t k = 0; k < s.size(); ++k) ASSERT_EQ(s.id[a[k]], t.id[b[k]]) << k;
    }
}

} // namespace
} // namespace granshear::test
