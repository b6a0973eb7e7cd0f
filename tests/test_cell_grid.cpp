// The cell grid (cells/CellGrid): a huge sparse box gets few wide cells, never narrower than asked.

#include "Support.hpp"

#include "cells/CellGrid.hpp"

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

} // namespace
} // namespace granshear::test
