// Memory order (cells/SpatialOrder, issue 13): the cell engine keeps disks sorted by cell, cells
// row by row, each cell by ids where the ids follow space, else by position; the order depends
// on positions and ids alone, and the engine keeps the rule it judged when it was prepared.

#include "Support.hpp"

#include "cells/CellEngine.hpp"
#include "cells/SpatialOrder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace granshear::test {
namespace {

using cells::WithinCell;

/// The cell of disk i in a periodic box's grid of cells at least w wide, row-major.
long cellOf(const State& s, double w, std::size_t i) {
    const long nx = static_cast<long>(s.box.Lx / w), ny = static_cast<long>(s.box.Ly / w);
    const auto c = [](double v, double L, long n) {
        return std::min(static_cast<long>(v / L * static_cast<double>(n)), n - 1);
    };
    return c(s.y[i], s.box.Ly, ny) * nx + c(s.x[i], s.box.Lx, nx);
}

/// The state with its ids dealt out at random: what a shuffled or foreign file gives.
State withShuffledIds(State s, std::uint64_t seed) {
    const Permutation p = shuffled(s.size(), seed);
    for (std::size_t i = 0; i < s.size(); ++i) s.id[i] = p[i] + 1;
    return s;
}

TEST(CellOrder, WalksTheCellsRowByRowAndEachCellByIds) {
    const State s = randomState(3000, 0.8, false, 1.5, 2);
    const double w = 1.7;
    const Permutation a = cells::cellOrder(s, w);
    for (std::size_t k = 1; k < a.size(); ++k) {
        const long c0 = cellOf(s, w, a[k - 1]), c1 = cellOf(s, w, a[k]);
        ASSERT_LE(c0, c1) << k;
        if (c0 == c1) {
            EXPECT_LT(s.id[a[k - 1]], s.id[a[k]]) << k;
        }
    }
}

TEST(CellOrder, ByPositionWalksTheSameCellsAndEachCellUpInY) {
    const State s = withShuffledIds(randomState(3000, 0.8, false, 1.5, 2), 3);
    const double w = 1.7;
    const Permutation a = cells::cellOrder(s, w, WithinCell::ByPosition);
    std::size_t sameCell = 0, idsAscend = 0;
    for (std::size_t k = 1; k < a.size(); ++k) {
        const long c0 = cellOf(s, w, a[k - 1]), c1 = cellOf(s, w, a[k]);
        ASSERT_LE(c0, c1) << k;
        if (c0 != c1) continue;
        ++sameCell;
        EXPECT_LT(s.y[a[k - 1]], s.y[a[k]]) << k;
        idsAscend += s.id[a[k - 1]] < s.id[a[k]];
    }
    EXPECT_GT(sameCell, a.size() / 3);
    // The ids were dealt at random: by id would have ordered these cells otherwise.
    EXPECT_LT(idsAscend, sameCell * 3 / 4);
}

TEST(CellOrder, DependsOnPositionsAndIdsNotOnTheInputOrder) {
    for (bool walled : {false, true})
        for (WithinCell within : {WithinCell::ById, WithinCell::ByPosition}) {
            const State s = withShuffledIds(randomState(2000, 0.8, walled, 1.5, 17), 4);
            const Permutation a = cells::cellOrder(s, 1.7, within);
            State t = s;
            permute(t, shuffled(s.size(), 5));
            const Permutation b = cells::cellOrder(t, 1.7, within);
            for (std::size_t k = 0; k < s.size(); ++k) ASSERT_EQ(s.id[a[k]], t.id[b[k]]) << k;
        }
}

TEST(CellOrder, KeepsTheIdsOfAPlacedPackingEvenShearedAndJudgesRandomIdsByPosition) {
    for (bool walled : {false, true}) {
        // randomPlacement numbers disks along space (Placement.hpp), as every packing
        // granshear writes: so every committed result keeps its memory order.
        State s = randomState(2000, 0.8, walled, 1.0, 23);
        EXPECT_EQ(cells::withinCellOrder(s, 1.7), WithinCell::ById) << walled;
        // Sheared to a strain of 20: x moves by up to 20 L, y not at all.
        State sheared = s;
        for (std::size_t i = 0; i < s.size(); ++i) sheared.x[i] += 20.0 * s.y[i];
        EXPECT_EQ(cells::withinCellOrder(sheared, 1.7), WithinCell::ById) << walled;
        // The same disks with ids dealt at random, in any input order.
        State random = withShuffledIds(s, 8);
        EXPECT_EQ(cells::withinCellOrder(random, 1.7), WithinCell::ByPosition) << walled;
        permute(random, shuffled(s.size(), 9));
        EXPECT_EQ(cells::withinCellOrder(random, 1.7), WithinCell::ByPosition) << walled;
    }
    // A NaN position (a state gone wrong between health checks) upsets neither the judgement
    // nor the sort.
    State bad = withShuffledIds(randomState(500, 0.8, false, 1.0, 2), 6);
    for (std::size_t i = 0; i < bad.size(); i += 7) bad.y[i] = std::nan("");
    EXPECT_EQ(cells::withinCellOrder(bad, 1.7), WithinCell::ByPosition);
    Permutation p = cells::cellOrder(bad, 1.7, WithinCell::ByPosition);
    std::sort(p.begin(), p.end());
    for (std::size_t k = 0; k < p.size(); ++k) ASSERT_EQ(p[k], k);
}

TEST(CellEngine, KeepsTheOrderWithinACellItJudgedWhenPreparedAndACheckpointRestoresIt) {
    const State placed = randomState(2000, 0.85, false, 1.0, 31);
    const State random = withShuffledIds(placed, 12);
    cells::CellEngine a{EngineOptions{}}, b{EngineOptions{}};
    a.prepare(placed, Interaction{});
    b.prepare(random, Interaction{});
    // By id saves nothing, as engines before the rule saved: older checkpoints read as by id.
    EXPECT_TRUE(a.internalState().empty());
    EXPECT_EQ(b.internalState(), std::vector<double>{1.0});
    EXPECT_NE(a.memoryOrder().find("by id"), std::string::npos) << a.memoryOrder();
    EXPECT_NE(b.memoryOrder().find("by position"), std::string::npos) << b.memoryOrder();
    const double w = largestContactDistance(random) + cells::CellEngine::kOrderMargin;
    EXPECT_EQ(b.preferredOrder(random), cells::cellOrder(random, w, WithinCell::ByPosition));
    // Kept whatever the state it sorts later: a run's rule does not change as the disks move.
    EXPECT_EQ(a.preferredOrder(random), cells::cellOrder(random, w, WithinCell::ById));
    EXPECT_NE(a.preferredOrder(random), b.preferredOrder(random));
    // A checkpoint's saved rule wins over the judgement of the state it was taken from.
    a.restoreInternalState(placed, {1.0});
    EXPECT_EQ(a.preferredOrder(random), b.preferredOrder(random));
    b.restoreInternalState(random, {});
    EXPECT_EQ(b.preferredOrder(random), cells::cellOrder(random, w, WithinCell::ById));
    b.restoreInternalState(random, std::vector<double>(4 * random.size(), 0.5)); // old anchor
    EXPECT_TRUE(b.internalState().empty());
    for (const std::vector<double>& bad :
         {std::vector<double>{2.0}, {0.5}, {1.0, 1.0}, std::vector<double>(7, 0.0)}) {
        try {
            b.restoreInternalState(random, bad);
            ADD_FAILURE() << bad.size() << " values accepted";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("0 or 1"), std::string::npos) << e.what();
        }
    }
}

} // namespace
} // namespace granshear::test
