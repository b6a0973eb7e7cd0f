// Memory order (issue 13): the cell engine keeps disks sorted by cell, cells row by row. The
// order depends on positions and ids alone; permuting a state moves every per-disk array alike
// and files stay in id order.

#include "Support.hpp"

#include "cells/CellGrid.hpp"
#include "cells/SpatialOrder.hpp"
#include "core/Random.hpp"
#include "io/DataFile.hpp"

#include <algorithm>
#include <numeric>

namespace granshear::test {
namespace {

Permutation shuffled(std::size_t n, std::uint64_t seed) {
    Permutation p(n);
    std::iota(p.begin(), p.end(), std::uint32_t{0});
    Random rng(seed);
    for (std::size_t k = n; k > 1; --k)
        std::swap(p[k - 1], p[static_cast<std::size_t>(rng.uniform() * static_cast<double>(k))]);
    return p;
}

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

TEST(CellGrid, AHugeEmptyBoxGetsFewWideCells) {
    // Two disks in a periodic box 1e6 on a side: ⌊L/w⌋² would be 3.5e11 cells (the list once
    // died of bad_alloc on such a file); rows capped at about N / nx + 1, cells never narrower
    // than asked.
    State s;
    s.box = Box{1e6, 1e6, true};
    s.addDisk(1.0, 1.0, 1.0);
    s.addDisk(999999.5, 999999.5, 1.0);
    const cells::CellGrid g = cells::CellGrid::over(s, 1.7);
    EXPECT_EQ(g.nx, static_cast<int>(1e6 / 1.7));
    EXPECT_EQ(g.ny, 1);
    EXPECT_GE(g.wx, 1.7);
    EXPECT_GE(g.wy, 1.7);
    EXPECT_LT(g.cellOf(s.x[1], s.y[1]), g.cells());
    EXPECT_EQ(g.cellOf(-0.25, 2e6 + 3), g.cellOf(1e6 - 0.25, 3)); // folded along both axes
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

TEST(Permute, MovesEveryArrayAndFilesStayInIdOrder) {
    const State s = randomState(300, 0.8, true, 1.0, 3);
    State t = s;
    const Permutation p = shuffled(s.size(), 11);
    permute(t, p);
    for (std::size_t k = 0; k < s.size(); ++k) {
        const std::size_t i = p[k];
        EXPECT_EQ(t.x[k], s.x[i]);
        EXPECT_EQ(t.y[k], s.y[i]);
        EXPECT_EQ(t.vx[k], s.vx[i]);
        EXPECT_EQ(t.vy[k], s.vy[i]);
        EXPECT_EQ(t.imageX[k], s.imageX[i]);
        EXPECT_EQ(t.imageY[k], s.imageY[i]);
        EXPECT_EQ(t.diameter[k], s.diameter[i]);
        EXPECT_EQ(t.mass[k], s.mass[i]);
        EXPECT_EQ(t.role[k], s.role[i]);
        EXPECT_EQ(t.id[k], s.id[i]);
    }
    const PackingInfo info{300, 1.0, 0.8, 3};
    EXPECT_EQ(formatDataFile(t, info), formatDataFile(s, info));
    State back = t;
    permute(back, idOrder(t));
    EXPECT_EQ(back.id, s.id);
    EXPECT_EQ(back.x, s.x);
    const Permutation inv = inverse(p);
    for (std::size_t k = 0; k < p.size(); ++k) EXPECT_EQ(inv[p[k]], k);
}

TEST(Permute, RefusesWhatIsNoPermutation) {
    State s = randomState(4, 0.5, false, 1.0, 1);
    EXPECT_THROW(permute(s, {0, 1, 2}), std::invalid_argument);
    EXPECT_THROW(permute(s, {0, 1, 2, 2}), std::invalid_argument);
    EXPECT_THROW(permute(s, {0, 1, 2, 4}), std::invalid_argument);
    EXPECT_NO_THROW(permute(s, {3, 2, 1, 0}));
}

} // namespace
} // namespace granshear::test
