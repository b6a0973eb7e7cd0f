// Block averages (observe/BlockAverage): the error of independent samples is σ/√n, and the
// running accumulator continues across a checkpoint bit for bit.

#include "core/Random.hpp"
#include "observe/BlockAverage.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace granshear {
namespace {

TEST(BlockAverage, ErrorOfIndependentSamplesIsSigmaOverRootN) {
    Random rng(5);
    std::vector<double> v(4096);
    for (double& x : v) x = rng.normal();
    const MeanError m = blockAverage(v);
    EXPECT_NEAR(m.mean, 0.0, 4.0 / 64.0);
    EXPECT_NEAR(m.error, 1.0 / 64.0, 0.3 / 64.0);
}

TEST(BlockAverage, ARestoredCountMustBeLevelZerosCount) {
    // {3, 0, 0}: three values and no level; result() read levels_[0] of an empty vector.
    BlockAccumulator a;
    EXPECT_THROW(a.restore({3.0, 0.0, 0.0}), std::invalid_argument);
    BlockAccumulator b;
    b.add(1.0);
    b.add(2.0);
    std::vector<double> saved = b.save();
    saved[3] = 5.0; // level 0 counts 5 of 2 values
    EXPECT_THROW(b.restore(saved), std::invalid_argument);
    BlockAccumulator empty;
    empty.restore({0.0, 0.0, 0.0}); // no values, no levels: as a fresh accumulator
    EXPECT_EQ(empty.result().samples, 0);
}

TEST(BlockAverage, TheRunningAccumulatorSurvivesACheckpoint) {
    Random rng(7);
    BlockAccumulator whole, first;
    for (int k = 0; k < 1000; ++k) {
        const double x = rng.normal();
        whole.add(x);
        if (k < 613) first.add(x);
    }
    BlockAccumulator resumed;
    resumed.restore(first.save());
    Random again(7);
    for (int k = 0; k < 1000; ++k) {
        const double x = again.normal();
        if (k >= 613) resumed.add(x);
    }
    EXPECT_EQ(whole.result().mean, resumed.result().mean);
    EXPECT_EQ(whole.result().error, resumed.result().error);
    EXPECT_EQ(whole.save(), resumed.save());
}

} // namespace
} // namespace granshear
