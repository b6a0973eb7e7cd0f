// MODEL.md §5's stop criterion of constant-force runs (protocols/StopCriterion): undecided until a
// whole window lies behind the latest sample, *stopped* when the strain advanced less than
// stop_strain since the latest sample at least a window earlier, *flowing* once |strain| reaches
// flow_strain; bounded memory, and checkpoints that continue with the same verdicts.

#include "protocols/StopCriterion.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace granshear {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(StopCriterion, AnEmptyWindowIsUndecided) {
    StopCriterion c(10.0, 0.5, 100.0);
    EXPECT_EQ(c.lastTime(), 0.0);
    EXPECT_EQ(c.lastStrain(), 0.0);
    EXPECT_TRUE(c.save().empty());
    // One sample has nothing a window earlier to compare with, however still the strain.
    EXPECT_EQ(c.judge(3.0, 1.0), "");
    EXPECT_EQ(c.lastTime(), 3.0);
    EXPECT_EQ(c.lastStrain(), 1.0);
}

TEST(StopCriterion, UndecidedUntilAWholeWindowLiesBehind) {
    StopCriterion c(10.0, 0.5, 100.0);
    for (int t = 0; t < 10; ++t) EXPECT_EQ(c.judge(t, 2.0), "") << "t = " << t;
    // t = 10: the sample at t = 0 is exactly one window earlier ("at least", so it counts).
    EXPECT_EQ(c.judge(10.0, 2.0), "stopped");
}

TEST(StopCriterion, StoppedOnlyStrictlyBelowStopStrain) {
    // Advances of exactly stop_strain (0.25, exact in binary) are not "less than" it.
    StopCriterion at(4.0, 0.25, 100.0);
    at.judge(0.0, 1.0);
    EXPECT_EQ(at.judge(4.0, 1.25), "");
    StopCriterion below(4.0, 0.25, 100.0);
    below.judge(0.0, 1.0);
    EXPECT_EQ(below.judge(4.0, 1.2499999), "stopped");
    // Backwards counts as an advance of its size.
    StopCriterion back(4.0, 0.25, 100.0);
    back.judge(0.0, 1.0);
    EXPECT_EQ(back.judge(4.0, 0.75), "");
}

TEST(StopCriterion, FlowingFromExactlyFlowStrainInEitherDirection) {
    StopCriterion c(1000.0, 0.5, 10.0);
    EXPECT_EQ(c.judge(1.0, 9.999999), "");
    EXPECT_EQ(c.judge(2.0, 10.0), "flowing");
    StopCriterion negative(1000.0, 0.5, 10.0);
    EXPECT_EQ(negative.judge(1.0, -9.999999), "");
    EXPECT_EQ(negative.judge(2.0, -10.0), "flowing");
    // Flowing is judged before the window: a first sample beyond flow_strain flows at once.
    StopCriterion first(1000.0, 0.5, 10.0);
    EXPECT_EQ(first.judge(0.0, 12.0), "flowing");
}

TEST(StopCriterion, TheReferenceIsTheLatestSampleAtLeastAWindowEarlier) {
    StopCriterion c(10.0, 0.1, 100.0);
    EXPECT_EQ(c.judge(0.0, 0.0), "");
    EXPECT_EQ(c.judge(5.0, 1.0), "");
    // t = 12: only t = 0 is a window earlier; the strain advanced 1.05 since then.
    EXPECT_EQ(c.judge(12.0, 1.05), "");
    // t = 15: t = 5 is now a window earlier and the strain advanced only 0.05 since then (from
    // t = 0 it would be 1.05: not stopped).
    EXPECT_EQ(c.judge(15.0, 1.05), "stopped");
}

TEST(StopCriterion, KeepsOnlyTheSamplesOfTheLastWindow) {
    StopCriterion c(10.0, 1e-9, 1e9);
    for (int t = 0; t < 100000; ++t) c.judge(0.5 * t, 0.01 * t);
    // 20 samples per window, the reference and the current one: at most 22 pairs.
    EXPECT_LE(c.save().size(), 2u * 22u);
    EXPECT_GE(c.save().size(), 2u * 21u);
    EXPECT_EQ(c.lastTime(), 0.5 * 99999);
}

TEST(StopCriterion, ARestoredCriterionGivesTheSameVerdicts) {
    // A strain that creeps, then stops: the verdicts after a restore are the uninterrupted ones.
    auto strain = [](int k) { return k < 40 ? 0.05 * k : 2.0 + 1e-4 * (k - 40); };
    StopCriterion whole(7.0, 0.01, 100.0);
    std::vector<std::string> verdicts;
    for (int k = 0; k < 80; ++k) verdicts.push_back(whole.judge(0.5 * k, strain(k)));
    EXPECT_EQ(verdicts[45], "");
    EXPECT_EQ(verdicts[79], "stopped");

    StopCriterion first(7.0, 0.01, 100.0);
    for (int k = 0; k < 50; ++k) first.judge(0.5 * k, strain(k));
    StopCriterion resumed(7.0, 0.01, 100.0);
    resumed.restore(first.save());
    EXPECT_EQ(resumed.lastTime(), first.lastTime());
    EXPECT_EQ(resumed.lastStrain(), first.lastStrain());
    for (int k = 50; k < 80; ++k) EXPECT_EQ(resumed.judge(0.5 * k, strain(k)), verdicts[k]) << k;
}

TEST(StopCriterion, RestoreRefusesAnOddNumberOfValues) {
    StopCriterion c(10.0, 0.5, 100.0);
    c.judge(0.0, 0.0);
    EXPECT_THROW(c.restore({1.0, 2.0, 3.0}), std::invalid_argument);
    // An empty record restores an empty window.
    c.restore({});
    EXPECT_TRUE(c.save().empty());
    EXPECT_EQ(c.judge(1.0, 0.0), "");
}

TEST(StopCriterion, ANonFiniteStrainIsNeverStopped) {
    // A window of constant strain, then NaN: NaN is not "less than" anything, so not stopped,
    // and it is no flow either.
    StopCriterion c(2.0, 0.5, 10.0);
    c.judge(0.0, 1.0);
    c.judge(1.0, 1.0);
    EXPECT_EQ(c.judge(2.0, kNaN), "");
    // While the NaN sample is the reference, no finite strain after it is called stopped.
    EXPECT_EQ(c.judge(4.0, 1.0), "");
    // An infinite strain has reached any flow_strain.
    EXPECT_EQ(c.judge(5.0, kInf), "flowing");
    EXPECT_EQ(c.judge(6.0, -kInf), "flowing");
}

TEST(StopCriterion, ANonFiniteTimeIsUndecidedAndNoReference) {
    // A NaN time compared against the oldest sample and could say "stopped".
    StopCriterion c(2.0, 0.5, 10.0);
    c.judge(0.0, 1.0);
    c.judge(1.0, 1.0);
    EXPECT_EQ(c.judge(kNaN, 1.0), "");
    EXPECT_EQ(c.judge(kInf, 1.0), "");
    EXPECT_EQ(c.save(), (std::vector<double>{0.0, 1.0, 1.0, 1.0})) << "kept no NaN sample";
    EXPECT_EQ(c.judge(2.0, 1.0), "stopped"); // the finite ones still judge
}

TEST(StopCriterion, RestoreRefusesNonFiniteOrUnorderedTimes) {
    StopCriterion c(2.0, 0.5, 10.0);
    EXPECT_THROW(c.restore({0.0, 1.0, kNaN, 1.0}), std::invalid_argument);
    EXPECT_THROW(c.restore({3.0, 1.0, 1.0, 1.0}), std::invalid_argument);
    EXPECT_NO_THROW(c.restore({0.0, 1.0, 1.0, kNaN})); // a strain may be anything judge saw
}

} // namespace
} // namespace granshear
