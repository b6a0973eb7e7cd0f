// The cell engine's Verlet list (cells/NeighborList) against a search over all pairs: every row
// holds exactly the partners closer than σ_ij + skin by the same separation rule, none of two
// boundary disks, split by block as NeighborList.hpp says, each part ascending; in the memory
// order and out of it, on grids 1 or 2 cells wide, with many blocks or one, on every instruction
// set the CPU runs; the pairs it counts are the pairs it lists, each once; and a row it marks
// plain needs no periodic image until the list is stale.

#include "Support.hpp"

#include "cells/NeighborList.hpp"
#include "cells/SpatialOrder.hpp"
#include "core/MinimumImage.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace granshear::test {
namespace {

struct Rows {
    std::vector<std::vector<std::uint32_t>> own, cross;
};

Rows listed(const cells::NeighborList& list, std::size_t n) {
    Rows r{std::vector<std::vector<std::uint32_t>>(n), std::vector<std::vector<std::uint32_t>>(n)};
    for (std::size_t b = 0; b < list.blocks(); ++b) {
        const std::uint32_t* p = list.partners(b);
        for (std::uint32_t i = list.blockBegin(b); i < list.blockBegin(b + 1); ++i) {
            r.own[i].assign(p + list.own(i), p + list.cross(i));
            r.cross[i].assign(p + list.cross(i), p + list.end(i));
        }
    }
    return r;
}

Rows searched(const State& s, double skin, const cells::NeighborList& list) {
    const std::size_t n = s.size();
    std::vector<std::size_t> blockOf(n);
    for (std::size_t b = 0; b < list.blocks(); ++b)
        for (std::uint32_t i = list.blockBegin(b); i < list.blockBegin(b + 1); ++i) blockOf[i] = b;
    const Separation sep(s.box);
    Rows r{std::vector<std::vector<std::uint32_t>>(n), std::vector<std::vector<std::uint32_t>>(n)};
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j) {
            if (j == i || (s.role[i] != Role::Bulk && s.role[j] != Role::Bulk)) continue;
            const double dx = sep.dx(s.x[i] - s.x[j]), dy = sep.dy(s.y[i] - s.y[j]);
            const double cut = 0.5 * s.diameter[i] + skin + 0.5 * s.diameter[j];
            if (!(dx * dx + dy * dy < cut * cut)) continue;
            if (blockOf[j] != blockOf[i])
                r.cross[i].push_back(static_cast<std::uint32_t>(j));
            else if (j > i)
                r.own[i].push_back(static_cast<std::uint32_t>(j));
        }
    return r;
}

/// Rows marked plain in which some separation is not its nearest image's, bit for bit.
std::size_t plainRowsThatNeedAnImage(const cells::NeighborList& list, const State& s) {
    const Separation sep(s.box);
    std::size_t bad = 0;
    for (std::size_t b = 0; b < list.blocks(); ++b)
        for (std::uint32_t i = list.blockBegin(b); i < list.blockBegin(b + 1); ++i) {
            if (!list.plain(i)) continue;
            bool same = true;
            for (std::uint32_t e = list.own(i); e < list.end(i); ++e) {
                const std::uint32_t j = list.partners(b)[e];
                const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
                same &=
                    std::bit_cast<std::uint64_t>(sep.dx(dx)) == std::bit_cast<std::uint64_t>(dx) &&
                    std::bit_cast<std::uint64_t>(sep.dy(dy)) == std::bit_cast<std::uint64_t>(dy);
            }
            bad += !same;
        }
    return bad;
}

void expectSearched(const State& s, double skin, std::size_t disksPerBlock) {
    // On every instruction set this CPU runs.
    for (const InstructionSet set : {InstructionSet::Baseline, InstructionSet::Avx2}) {
        if (!supports(set)) continue;
        SCOPED_TRACE(instructionSetName(set));
        cells::NeighborList list;
        list.build(s, skin, disksPerBlock, set);
        ASSERT_EQ(list.blocks(), cells::NeighborList::blockCount(s.size(), disksPerBlock));
        const Rows got = listed(list, s.size()), want = searched(s, skin, list);
        std::size_t pairs = 0;
        for (std::size_t i = 0; i < s.size(); ++i) {
            ASSERT_EQ(got.own[i], want.own[i]) << "disk " << i;
            ASSERT_EQ(got.cross[i], want.cross[i]) << "disk " << i;
            pairs += want.own[i].size();
            for (std::uint32_t j : want.cross[i]) pairs += j > i; // once, from its lower disk
        }
        EXPECT_EQ(list.pairs(), static_cast<double>(pairs));
    }
}

TEST(NeighborList, ListsExactlyThePairsASearchOverAllPairsFinds) {
    EXPECT_TRUE(rc::check([] {
        const auto n = static_cast<std::size_t>(*rc::gen::inRange(2, 700));
        const bool walled = *rc::gen::arbitrary<bool>();
        const double phi = *rc::gen::inRange(30, 95) / 100.0;
        State s = randomState(n, phi, walled, *rc::gen::inRange(50, 201) / 100.0,
                              *rc::gen::arbitrary<std::uint64_t>());
        // Some disks as the memory order leaves them, some shuffled out of it; some states with
        // disks a period or two outside the box (not folded: the minimisers' trial states).
        if (*rc::gen::arbitrary<bool>()) permute(s, cells::cellOrder(s, 1.7));
        if (*rc::gen::arbitrary<bool>())
            for (std::size_t i = 0; i < n; i += 3) s.x[i] += (i % 2 ? 1.0 : -2.0) * s.box.Lx;
        const double skin = *rc::gen::element(0.02, 0.3, 0.9);
        const auto perBlock = static_cast<std::size_t>(*rc::gen::element(1, 5, 37, 4096));
        expectSearched(s, skin, perBlock);
    }));
}

TEST(NeighborList, UntilTheListIsStaleItHoldsEveryContactAndAPlainRowNeedsNoImage) {
    // Every disk moved (wrapped into the box, as the drift does, or left as it is) either by up to
    // skin/2, or by one common displacement of skin/2 plus up to skin/(2√2) in x and in y
    // (a shear's drift: up to skin in all), the list not yet stale. Then every pair in contact is
    // listed, and in every row marked plain each separation is its nearest image's, bit for bit.
    // Without the edge margin (disks within a travel of skin of an edge taken as inside), with a
    // margin of skin/2, or taking a deep disk's partners as inside in an unfolded state, this
    // fails.
    std::size_t plainRows = 0, rows = 0, contacts = 0;
    EXPECT_TRUE(rc::check([&] {
        const auto n = static_cast<std::size_t>(*rc::gen::inRange(2, 600));
        const bool walled = *rc::gen::arbitrary<bool>();
        State s =
            randomState(n, *rc::gen::inRange(30, 90) / 100.0, walled,
                        *rc::gen::inRange(50, 201) / 100.0, *rc::gen::arbitrary<std::uint64_t>());
        if (*rc::gen::arbitrary<bool>()) permute(s, cells::cellOrder(s, 1.7));
        // Some states with disks a period outside the box, as a caller that does not fold them
        // (the minimisers' trial states) leaves them; then nothing is folded below either.
        const bool unfolded = *rc::gen::arbitrary<bool>();
        if (unfolded)
            for (std::size_t i = 0; i < n; i += 3) s.x[i] += (i % 2 ? 1.0 : -1.0) * s.box.Lx;
        const double skin = *rc::gen::element(0.02, 0.3, 0.9);
        cells::NeighborList list;
        list.build(s, skin, *rc::gen::element<std::size_t>(5, 4096));
        std::mt19937_64 g(*rc::gen::arbitrary<std::uint64_t>());
        std::uniform_real_distribution<double> u(0.0, 1.0);
        const double shrink = 1.0 - 1e-6, turn = 6.283185307;
        const bool drift = *rc::gen::arbitrary<bool>();
        const double c = drift ? 0.5 * skin * shrink : 0.0, ca = turn * u(g);
        const double cx = c * std::cos(ca), cy = walled ? 0.0 : c * std::sin(ca);
        for (std::size_t i = 0; i < n; ++i) {
            const bool movesY = s.role[i] == Role::Bulk || !walled;
            if (drift) {
                const double w = skin * shrink / (2.0 * std::sqrt(2.0));
                s.x[i] += cx + w * (2.0 * u(g) - 1.0);
                if (movesY) s.y[i] += cy + w * (2.0 * u(g) - 1.0);
            } else {
                const double r = 0.5 * skin * shrink * std::sqrt(u(g)), a = turn * u(g);
                s.x[i] += r * std::cos(a);
                if (movesY) s.y[i] += r * std::sin(a);
            }
        }
        if (!unfolded) wrapIntoBox(s);
        RC_ASSERT(!list.stale(s));
        const Rows got = listed(list, n);
        const Separation sep(s.box);
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i + 1; j < n; ++j) {
                if (s.role[i] != Role::Bulk && s.role[j] != Role::Bulk) continue;
                const double dx = sep.dx(s.x[i] - s.x[j]), dy = sep.dy(s.y[i] - s.y[j]);
                const double sigma = 0.5 * (s.diameter[i] + s.diameter[j]);
                if (!(dx * dx + dy * dy < sigma * sigma)) continue;
                ++contacts;
                const auto has = [](const std::vector<std::uint32_t>& row, std::size_t k) {
                    return std::find(row.begin(), row.end(), k) != row.end();
                };
                RC_ASSERT(has(got.own[i], j) || has(got.cross[i], j));
            }
        RC_ASSERT(plainRowsThatNeedAnImage(list, s) == 0u);
        rows += n;
        for (std::size_t i = 0; i < n; ++i) plainRows += list.plain(i);
    }));
    EXPECT_GT(plainRows, rows / 4); // most rows are plain: the test tests something
    EXPECT_GT(contacts, 1000u);
}

/// A walled box 20 × 40 with 10 × 20 unit disks 2 apart, in the memory order: with 50 disks per
/// block, four slabs.
State sparseGrid() {
    State s;
    s.box = Box{20.0, 40.0, false};
    for (int row = 0; row < 20; ++row)
        for (int col = 0; col < 10; ++col) s.addDisk(1.0 + 2.0 * col, 1.0 + 2.0 * row, 1.0);
    permute(s, cells::cellOrder(s, 1.7));
    return s;
}
std::size_t diskAt(const State& s, double x, double y) {
    for (std::size_t k = 0; k < s.size(); ++k)
        if (s.x[k] == x && s.y[k] == y) return k;
    return s.size();
}
/// Pairs in contact not listed in the row and part their blocks say; `contacts`, if given, gains
/// the pairs in contact (each once).
std::size_t missedContacts(const cells::NeighborList& list, const State& s,
                           std::size_t* contacts = nullptr) {
    const Rows got = listed(list, s.size());
    const Separation sep(s.box);
    std::vector<std::size_t> blockOf(s.size());
    for (std::size_t b = 0; b < list.blocks(); ++b)
        for (std::uint32_t i = list.blockBegin(b); i < list.blockBegin(b + 1); ++i) blockOf[i] = b;
    std::size_t missed = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
        for (std::size_t j = 0; j < s.size(); ++j) {
            if (j == i || (s.role[i] != Role::Bulk && s.role[j] != Role::Bulk)) continue;
            if (blockOf[j] == blockOf[i] && j < i) continue; // listed under the smaller
            const double dx = sep.dx(s.x[i] - s.x[j]), dy = sep.dy(s.y[i] - s.y[j]);
            const double sigma = 0.5 * (s.diameter[i] + s.diameter[j]);
            if (!(dx * dx + dy * dy < sigma * sigma)) continue;
            if (contacts) *contacts += j > i;
            const auto& row = blockOf[j] != blockOf[i] ? got.cross[i] : got.own[i];
            missed += std::find(row.begin(), row.end(), j) == row.end();
        }
    return missed;
}

TEST(NeighborList, RebuildingOnlyTheStaleBlocksKeepsEveryContactListed) {
    // A walled box cut into blocks (slabs, in the memory order), its upper part sheared and
    // stirred step after step while the rest barely moves, as at the start of a shear run. At each
    // step the list is refreshed (rebuilt where stale() finds it stale): then every pair in contact
    // is listed, in the row and part its blocks say, each part ascending, and a plain row needs no
    // image. Some updates rebuild only some blocks. Taking only a block's own disks as those its
    // rows must hold (not those of the blocks beside it) fails this.
    long partial = 0, updates = 0;
    std::size_t contacts = 0;
    EXPECT_TRUE(rc::check([&] {
        const auto n = static_cast<std::size_t>(*rc::gen::inRange(60, 500));
        State s =
            randomState(n, *rc::gen::inRange(60, 90) / 100.0, true,
                        *rc::gen::inRange(200, 601) / 100.0, *rc::gen::arbitrary<std::uint64_t>());
        permute(s, cells::cellOrder(s, 1.7));
        const double skin = *rc::gen::element(0.1, 0.3);
        const std::size_t perBlock = n / static_cast<std::size_t>(*rc::gen::inRange(3, 9));
        cells::NeighborList list;
        list.build(s, skin, perBlock);
        std::mt19937_64 g(*rc::gen::arbitrary<std::uint64_t>());
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        double yLo = s.y[0], yHi = s.y[0];
        for (double y : s.y) yLo = std::min(yLo, y), yHi = std::max(yHi, y);
        const double moving = yLo + (yHi - yLo) * *rc::gen::inRange(40, 90) / 100.0;
        const double stir = skin * *rc::gen::inRange(10, 45) / 100.0;
        const int period = *rc::gen::inRange(2, 12);
        for (int step = 0; step < 60; ++step) {
            // The drag turns back every `period` steps, so that disks return to where an older
            // list was built (judged from the wrong positions, a list would look fresh there).
            const double sense = (step / period) % 2 == 0 ? 1.0 : -1.0;
            for (std::size_t i = 0; i < n; ++i) {
                // Above `moving`: dragged along x with height, and stirred; below: a jitter.
                const double a = s.y[i] > moving ? stir : 0.002 * skin;
                const double drag =
                    s.y[i] > moving ? sense * 2.0 * stir * (s.y[i] - moving) / (yHi - moving) : 0;
                s.x[i] += drag + a * u(g);
                if (s.role[i] == Role::Bulk) s.y[i] += a * u(g);
            }
            wrapIntoBox(s);
            updates += list.refresh(s, skin, perBlock);
            const Rows got = listed(list, n);
            for (std::size_t i = 0; i < n; ++i) {
                RC_ASSERT(std::is_sorted(got.own[i].begin(), got.own[i].end()));
                RC_ASSERT(std::is_sorted(got.cross[i].begin(), got.cross[i].end()));
            }
            RC_ASSERT(missedContacts(list, s, &contacts) == 0u);
            RC_ASSERT(plainRowsThatNeedAnImage(list, s) == 0u);
        }
        partial += list.partialBuilds();
    }));
    EXPECT_GT(partial, 20); // the test rebuilt parts of lists
    EXPECT_GT(updates, partial);
    EXPECT_GT(contacts, 10000u);
}

TEST(NeighborList, RowsRebuiltApartAreJudgedFromWhereTheyWereBuilt) {
    // Four blocks of a sparse grid in a walled box. i and j, in the top block, are listed (1.15
    // apart, the cut 1.3); then j moves off to 1.35 and a third disk, a, by 0.4: the top blocks
    // are rebuilt, without the pair. Then a returns and j comes back to 0.95, a contact. Judged
    // from where the rebuilt rows were built, a has moved 0.4 (stale: rebuilt again, the pair
    // listed); judged from the first build, nothing has moved farther than 0.2 and the list would
    // look fresh without the contact. So also when, before a and j return, a disk of a lower
    // block moves and its blocks are rebuilt: the top block's rows must be rebuilt with them
    // (they share one set of positions), else they would be judged from the first build's.
    const State s = sparseGrid();
    const std::size_t i = diskAt(s, 9.0, 37.0), j = diskAt(s, 11.0, 37.0), a = diskAt(s, 3.0, 35.0),
                      lower = diskAt(s, 5.0, 15.0);
    ASSERT_LT(std::max({i, j, a, lower}), s.size());
    const double skin = 0.3;
    const std::size_t perBlock = 50;
    for (const bool lowerMoves : {false, true}) {
        SCOPED_TRACE(lowerMoves ? "a lower block rebuilt meanwhile" : "");
        State t = s;
        t.x[j] = 10.15;
        cells::NeighborList list;
        list.build(t, skin, perBlock);
        ASSERT_EQ(list.blocks(), 4u);
        t.x[j] = 10.35, t.x[a] += 0.4;
        ASSERT_TRUE(list.refresh(t, skin, perBlock));
        ASSERT_EQ(list.partialBuilds(), 1);
        if (lowerMoves) {
            t.x[lower] += 0.4;
            ASSERT_TRUE(list.refresh(t, skin, perBlock));
        }
        t.x[a] -= 0.4, t.x[j] = 9.95;
        list.refresh(t, skin, perBlock);
        EXPECT_EQ(missedContacts(list, t), 0u);
    }
}

TEST(NeighborList, APartnerThatLeftItsBlocksNeighbourhoodStillKeepsItsRowNeedingNoImage) {
    // j's row (a lower block, deep in x: plain) lists i, of the block above. That whole block
    // then jumps 4 up, out of reach of j's, and i crosses the x edge. j's block must be judged
    // with i's (the blocks near it when its rows were built: their disks are its partners), so
    // that its plain row is rebuilt; judged from the blocks near it now, it is not.
    State s = sparseGrid();
    const std::size_t j = diskAt(s, 17.0, 29.0), i = diskAt(s, 17.0, 31.0);
    ASSERT_LT(std::max(i, j), s.size());
    s.y[i] = 30.1;
    cells::NeighborList list;
    list.build(s, 0.3, 50);
    ASSERT_EQ(list.blocks(), 4u);
    ASSERT_TRUE(list.plain(j));
    for (std::size_t k = 150; k < 200; ++k) s.y[k] += 4.0;
    s.x[i] += 3.5;
    wrapIntoBox(s);
    ASSERT_TRUE(list.refresh(s, 0.3, 50));
    EXPECT_EQ(missedContacts(list, s), 0u);
    EXPECT_EQ(plainRowsThatNeedAnImage(list, s), 0u);
}

TEST(NeighborList, ANaNPositionMakesTheBlocksAroundItStale) {
    // A NaN y on a block's first disk: its extent is NaN, and its travel too. Two neighbouring
    // slabs then close on each other by 0.56, more than the skin: the list must be rebuilt (a
    // NaN extent taken as near no block hid it).
    State s = sparseGrid();
    const std::size_t j = diskAt(s, 9.0, 29.0), i = diskAt(s, 9.0, 31.0);
    ASSERT_LT(std::max(i, j), s.size());
    s.y[i] = 29.0 + 1.35; // not listed (the cut 1.3)
    s.y[100] = std::numeric_limits<double>::quiet_NaN();
    ASSERT_NE(j, 100u);
    cells::NeighborList list;
    list.build(s, 0.3, 50);
    for (std::size_t k = 101; k < 150; ++k) s.y[k] += 0.28;
    for (std::size_t k = 150; k < 200; ++k) s.y[k] -= 0.28;
    EXPECT_TRUE(list.refresh(s, 0.3, 50));
    EXPECT_EQ(missedContacts(list, s), 0u);
}

TEST(NeighborList, ADriftOfAlmostTheSkinKeepsEveryPlainRowPlain) {
    // A deep disk (farther than margin + reach from the edge: plain without a look at its
    // partners) and a partner 0.25 from the edge; all drift by 0.29 towards it, which is no
    // reason to rebuild. The partner has crossed the edge: the row must not have been plain. With
    // a margin of skin/2 it was.
    State s;
    s.box = Box{20.0, 20.0, true};
    s.addDisk(1.5, 10.0, 1.0);
    s.addDisk(0.25, 10.0, 1.0);
    s.addDisk(10.0, 5.0, 1.0);
    cells::NeighborList list;
    list.build(s, 0.3, 4096);
    for (double& x : s.x) x -= 0.29;
    wrapIntoBox(s);
    ASSERT_FALSE(list.stale(s));
    EXPECT_EQ(plainRowsThatNeedAnImage(list, s), 0u);
    EXPECT_TRUE(list.plain(2)); // a row far from every edge stays plain
}

TEST(NeighborList, AGridOneOrTwoCellsWideVisitsNoCellTwice) {
    // The smallest periodic box the engine accepts is 2 (σ_max + skin) long: 2 cells per side,
    // where the 3×3 stencil would meet the same cell from both sides.
    for (const double skin : {0.3, 0.9})
        for (const bool walled : {false, true}) {
            State s = randomState(12, 0.6, walled, 1.0, 3);
            const double L = 2.0 * (1.4 + skin) * 1.05;
            s.box.Lx = L;
            if (!walled) s.box.Ly = L;
            wrapIntoBox(s);
            expectSearched(s, skin, 4);
            expectSearched(s, skin, 4096);
        }
}

TEST(NeighborList, TheDefaultBlockIs4096DisksOr32RootNAndTheCountIsCapped) {
    using L = cells::NeighborList;
    EXPECT_EQ(L::blockCount(8191, 0), 1u); // every committed study (N < 8192): one block
    EXPECT_EQ(L::blockCount(16384, 0), 4u);
    EXPECT_EQ(L::blockCount(65536, 0), 8u);     // 8192 disks, 32 √N
    EXPECT_EQ(L::blockCount(1u << 20, 0), 32u); // 32,768
    EXPECT_EQ(L::blockCount(1u << 20, 7), 1024u);
    EXPECT_EQ(L::blockCount(100, 4096), 1u);
    EXPECT_EQ(L::blockCount(65536, 4096), 16u); // an explicit size is kept
}

TEST(NeighborList, StaleOnceTwoDisksMayHaveClosedTheSkinOrOneTravelledFartherThanIt) {
    // Valid while every displacement lies within skin/2 of a common one (zero, or the centre of
    // their bounding box), so that no pair has closed by more than the skin, and no disk has
    // travelled farther than the skin (the plain rows' margin).
    State s = randomState(200, 0.8, false, 1.0, 11);
    cells::NeighborList list;
    list.build(s, 0.3, 64);
    EXPECT_FALSE(list.stale(s));
    State moved = s;
    moved.x[17] += 0.299; // one disk alone: it has closed on the others by 0.299
    EXPECT_FALSE(list.stale(moved));
    moved.x[17] += 0.002;
    EXPECT_TRUE(list.stale(moved));
    moved = s;
    moved.x[17] += 0.149, moved.x[18] -= 0.149; // two towards each other: 0.298
    EXPECT_FALSE(list.stale(moved));
    moved.x[18] -= 0.004; // 0.302
    EXPECT_TRUE(list.stale(moved));
    moved = s;
    moved.x[17] += 0.2, moved.y[18] += 0.22; // a box 0.2 wide, 0.22 high: its diagonal 0.297
    EXPECT_FALSE(list.stale(moved));
    moved.y[18] += 0.03; // 0.25 high: the diagonal 0.320
    EXPECT_TRUE(list.stale(moved));
    moved = s;
    for (std::size_t i = 0; i < s.size(); ++i) moved.x[i] += 0.2995; // all together, within skin
    moved.x[5] += 0.0004;
    EXPECT_FALSE(list.stale(moved));
    moved.x[5] += 0.0002; // 0.3001: farther than the skin from where it was
    EXPECT_TRUE(list.stale(moved));
}

TEST(NeighborList, ABoundOnTheMotionGivesTheAnswersOfMeasuringEveryTime) {
    // Told how far at most the disks moved since the last call, the list bounds their travel from
    // the last one it measured and measures again only when that bound could be stale: along any
    // walk (each step a common drift, as a shear's walls, and each disk's own motion up to the
    // bound), the same answers as a list that measures at every call, rebuilt at the same steps.
    EXPECT_TRUE(rc::check([] {
        const auto n = static_cast<std::size_t>(*rc::gen::inRange(2, 300));
        const bool walled = *rc::gen::arbitrary<bool>();
        State s = randomState(n, *rc::gen::inRange(30, 90) / 100.0, walled, 1.0,
                              *rc::gen::arbitrary<std::uint64_t>());
        const double skin = *rc::gen::element(0.02, 0.3, 0.9);
        cells::NeighborList told, measuring;
        told.build(s, skin, 64);
        measuring.build(s, skin, 64);
        std::mt19937_64 g(*rc::gen::arbitrary<std::uint64_t>());
        std::uniform_real_distribution<double> u(0.0, 1.0);
        long builds = 0;
        for (int step = 0; step < 200; ++step) {
            const double bound = skin * *rc::gen::element(0.0, 0.001, 0.02, 0.2);
            const double common = bound * u(g), own = bound - common;
            const double ca = 6.283185307 * u(g);
            for (std::size_t i = 0; i < n; ++i) {
                const double r = own * std::sqrt(u(g)), a = 6.283185307 * u(g);
                s.x[i] += common * std::cos(ca) + r * std::cos(a);
                s.y[i] += common * std::sin(ca) + r * std::sin(a);
            }
            wrapIntoBox(s);
            // A bound a shade above the motion: each coordinate's own rounding.
            const bool stale = told.stale(s, bound * (1.0 + 1e-12));
            RC_ASSERT(stale == measuring.stale(s));
            if (stale) {
                told.build(s, skin, 64);
                measuring.build(s, skin, 64);
                ++builds;
            }
        }
        RC_TAG(builds > 0 ? "rebuilt" : "never stale");
    }));
}

TEST(NeighborList, TrustsTheBoundItIsGiven) {
    // What a caller says of the motion is taken as said: told that nothing moved, the list does
    // not look (a disk that travelled past the skin goes unseen); told nothing, it looks.
    State s = randomState(200, 0.8, false, 1.0, 11);
    cells::NeighborList list;
    list.build(s, 0.3, 64);
    s.x[17] += 0.31;
    EXPECT_FALSE(list.stale(s, 0.0));
    EXPECT_TRUE(list.stale(s));
    list.build(s, 0.3, 64);
    s.x[17] += 0.31;
    EXPECT_TRUE(list.stale(s, 0.31));
    EXPECT_TRUE(list.stale(s, std::numeric_limits<double>::quiet_NaN()));
}

} // namespace
} // namespace granshear::test
