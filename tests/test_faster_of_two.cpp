// cells/FasterOfTwo: the timing that picks the cell engine's pair loop (issue 26). The choice
// follows the clock, so these tests give it made-up times.

#include "cells/FasterOfTwo.hpp"

#include <gtest/gtest.h>

#include <tuple>
#include <vector>

namespace granshear::cells {
namespace {

/// Runs `calls` calls, way k taking cost[k] seconds, and returns which way ran at each.
std::vector<int> drive(FasterOfTwo& f, long calls, double cost0, double cost1) {
    std::vector<int> ran;
    for (long c = 0; c < calls; ++c) {
        const int w = f.which();
        ran.push_back(w);
        f.took(w == 0 ? cost0 : cost1);
    }
    return ran;
}

TEST(FasterOfTwo, TriesBothThenKeepsTheFaster) {
    for (const auto& [cost0, cost1, expected] : {std::tuple{2.0, 1.0, 1}, {1.0, 2.0, 0}}) {
        FasterOfTwo f(4, 10);
        const std::vector<int> ran = drive(f, 18, cost0, cost1);
        EXPECT_EQ(ran,
                  (std::vector<int>{0, 0, 0, 0, 1, 1, 1, 1, expected, expected, expected, expected,
                                    expected, expected, expected, expected, expected, expected}));
        EXPECT_EQ(f.chosen(), expected);
    }
}

TEST(FasterOfTwo, TriesAgainEachCycleAndFollowsAChange) {
    FasterOfTwo f(2, 5);
    drive(f, 9, 1.0, 2.0); // one whole cycle: 0 is faster
    EXPECT_EQ(f.chosen(), 0);
    const std::vector<int> ran = drive(f, 9, 3.0, 2.0); // now 1 is
    EXPECT_EQ(ran, (std::vector<int>{0, 0, 1, 1, 1, 1, 1, 1, 1}));
    EXPECT_EQ(f.chosen(), 1);
}

TEST(FasterOfTwo, TheFirstHalfOfATrialWarmsUpAndIsNotCounted) {
    // Way 0 is slow only on its first call of each trial (cold caches, an untrained predictor):
    // that call is not timed, so way 0, faster afterwards, is kept.
    FasterOfTwo f(4, 10);
    long call = 0;
    for (; call < 8; ++call) {
        const int w = f.which();
        const bool firstOfTrial = call % 4 == 0;
        f.took(w == 0 ? (firstOfTrial ? 100.0 : 1.0) : 2.0);
    }
    EXPECT_EQ(f.chosen(), 0);
}

TEST(FasterOfTwo, ACallSlowedOnceDoesNotDecide) {
    // Way 0 takes 1 but one of its timed calls 10 (an interrupt, a page fault), way 1 takes 1.5
    // every time: each way is judged without its slowest timed call, so way 0 is kept (their
    // whole sums, 11 against 3, would keep the slower way for the whole cycle).
    FasterOfTwo f(4, 10);
    for (long call = 0; call < 8; ++call) {
        const int w = f.which();
        f.took(w == 1 ? 1.5 : call == 3 ? 10.0 : 1.0);
    }
    EXPECT_EQ(f.chosen(), 0);
}

TEST(FasterOfTwo, AWayFasterAtEveryCallBeatsOneFastCall) {
    // Way 0's timed calls take 0.90, 1, 1, 1; way 1's 0.92 each: way 1 is kept (judged by the
    // fastest call, way 0 would be).
    FasterOfTwo f(8, 10);
    const double way0[] = {0.90, 1.0, 1.0, 1.0};
    for (long call = 0; call < 16; ++call) {
        const int w = f.which();
        f.took(w == 1 ? 0.92 : call < 4 ? 5.0 : way0[call - 4]);
    }
    EXPECT_EQ(f.chosen(), 1);
}

TEST(FasterOfTwo, AFirstTrialThatWasCloseIsTriedAgainSoon) {
    // Within 10% of each other at first (a run's start), the ways are tried again after 2·trial
    // calls, by when way 0 has slowed; then cycles of 2·trial + keep.
    FasterOfTwo f(4, 10);
    std::vector<int> ran;
    for (long call = 0; call < 34; ++call) {
        const int w = f.which();
        ran.push_back(w);
        f.took(w == 1 ? 1.0 : call < 8 ? 0.95 : 1.3);
    }
    std::vector<int> want = {0, 0, 0, 0, 1, 1, 1, 1};
    want.insert(want.end(), 8, 0);
    want.insert(want.end(), {0, 0, 0, 0, 1, 1, 1, 1});
    want.insert(want.end(), 10, 1);
    EXPECT_EQ(ran, want);
}

TEST(FasterOfTwo, TheFirstTrialIsShorterAndACloseOneIsFollowedByAWholeOne) {
    // The first trial, 2 calls each way, is decisive: its choice is kept for `keep` calls, then
    // trials of 4 each way. The engine's: a first trial of 4 calls each way, then of 8.
    FasterOfTwo f(4, 10, 2);
    std::vector<int> want = {0, 0, 1, 1};
    want.insert(want.end(), 10, 1);
    want.insert(want.end(), {0, 0, 0, 0, 1, 1, 1, 1});
    EXPECT_EQ(drive(f, 22, 2.0, 1.0), want);
    FasterOfTwo engines;
    EXPECT_EQ(drive(engines, 10, 2.0, 1.0), (std::vector<int>{0, 0, 0, 0, 1, 1, 1, 1, 1, 1}));
    // A close first trial of 2 each way: kept for 2·4 calls, then a whole trial of 4 each way.
    FasterOfTwo close(4, 10, 2);
    std::vector<int> ran;
    for (long call = 0; call < 20; ++call) {
        const int w = close.which();
        ran.push_back(w);
        close.took(w == 1 ? 1.0 : call < 4 ? 0.95 : 1.3);
    }
    want = {0, 0, 1, 1};
    want.insert(want.end(), 8, 0);
    want.insert(want.end(), {0, 0, 0, 0, 1, 1, 1, 1});
    EXPECT_EQ(ran, want);
    EXPECT_EQ(close.chosen(), 1);
}

TEST(FasterOfTwo, ATieKeepsTheFirst) {
    FasterOfTwo f(2, 3);
    drive(f, 4, 1.0, 1.0);
    EXPECT_EQ(f.chosen(), 0);
    EXPECT_EQ(f.which(), 0);
}

} // namespace
} // namespace granshear::cells
