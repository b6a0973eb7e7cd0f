// The cell grid (cells/CellGrid): a huge sparse box gets few wide cells, never narrower than asked;
// a cell is the floor of position / width clamped to the grid, NaN in cell 0, the same four at a
// time (cellsOf) as one by one; an open y spans the disks from the lowest.

#include "Support.hpp"

#include "cells/CellGrid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace granshear::test {
namespace {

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

TEST(CellGrid, ANaNFirstPositionInAnOpenYGivesOneRow) {
    // The extent of the disks' y is then NaN (a NaN y first, as std::minmax_element keeps it):
    // one row, every disk in a cell of the grid (the row count was once a NaN cast to int).
    State s;
    s.box = Box{10.0, 10.0, false};
    s.addDisk(1.0, std::nan(""), 1.0);
    s.addDisk(5.0, 3.0, 1.0);
    const cells::CellGrid g = cells::CellGrid::over(s, 1.7);
    EXPECT_EQ(g.ny, 1);
    for (std::size_t i = 0; i < s.size(); ++i) EXPECT_LT(g.cellOf(s.x[i], s.y[i]), g.cells());
}

/// The cell as it was first written: ⌊position / width⌋ clamped to the grid, a NaN in cell 0.
std::uint32_t floorCell(const cells::CellGrid& g, double x, double y) {
    const auto index = [](double coord, double width, int count) {
        const double c = std::floor(coord / width);
        return c > 0.0 ? (c < count - 1 ? static_cast<int>(c) : count - 1) : 0;
    };
    const auto fold = [](double v, double L) { return v - L * std::floor(v / L); };
    const double fx = x >= 0.0 && x < g.Lx ? x : fold(x, g.Lx);
    const double fy = g.periodicY ? (y >= 0.0 && y < g.Ly ? y : fold(y, g.Ly)) : y - g.yBase;
    return static_cast<std::uint32_t>(index(fy, g.wy, g.ny) * g.nx + index(fx, g.wx, g.nx));
}

TEST(CellGrid, ACellIsTheFloorOfPositionOverWidthFourAtATimeAsOneByOne) {
    EXPECT_TRUE(rc::check([] {
        const bool periodicY = *rc::gen::arbitrary<bool>();
        State s;
        s.box = Box{*rc::gen::inRange(3, 400) + 0.25, *rc::gen::inRange(3, 400) + 0.5, periodicY};
        const auto n = static_cast<std::size_t>(*rc::gen::inRange(1, 60));
        const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
        for (std::size_t i = 0; i < n; ++i) {
            // Mostly in the box; some on its edges, a period or many out, or not finite.
            const auto coord = [&](double L) {
                switch (*rc::gen::inRange(0, 10)) {
                case 0:
                    return *rc::gen::element(0.0, -0.0, L, std::nextafter(L, 0.0), -1e-300);
                case 1:
                    return *rc::gen::inRange(-3000, 3000) * L / 7.0;
                case 2:
                    return *rc::gen::element(nan, inf, -inf, 1e300, -1e300);
                default:
                    return *rc::gen::inRange(0, 1 << 20) * L / (1 << 20);
                }
            };
            s.addDisk(coord(s.box.Lx), coord(s.box.Ly), 1.0);
        }
        const cells::CellGrid g = cells::CellGrid::over(s, *rc::gen::element(0.9, 1.7, 2.5));
        std::vector<std::uint32_t> four(n);
        // In the instruction set's clone, as the list build calls it.
        const InstructionSet set =
            *rc::gen::element(InstructionSet::Baseline, InstructionSet::Avx2);
        RC_PRE(supports(set));
        callOn(set, [&](auto)
                        GRANSHEAR_INLINE { g.cellsOf(s.x.data(), s.y.data(), four.data(), 0, n); });
        for (std::size_t i = 0; i < n; ++i) {
            RC_ASSERT(g.cellOf(s.x[i], s.y[i]) == four[i]);
            // A finite position in the box takes the floor's cell (a fold of one out of it may
            // round onto the box's far edge, which both clamp alike).
            if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && s.x[i] >= 0.0 &&
                s.x[i] < s.box.Lx && (!periodicY || (s.y[i] >= 0.0 && s.y[i] < s.box.Ly)))
                RC_ASSERT(four[i] == floorCell(g, s.x[i], s.y[i]));
            if (std::isnan(s.x[i]) && (std::isnan(s.y[i]) || !periodicY))
                RC_ASSERT(four[i] % static_cast<std::uint32_t>(g.nx) == 0u);
            RC_ASSERT(four[i] < g.cells());
        }
        if (!periodicY && !std::isnan(s.y[0])) {
            std::vector<double> ys(s.y);
            ys.erase(std::remove_if(ys.begin(), ys.end(), [](double v) { return std::isnan(v); }),
                     ys.end());
            RC_ASSERT(g.yBase == *std::min_element(ys.begin(), ys.end()));
        }
    }));
}

} // namespace
} // namespace granshear::test
