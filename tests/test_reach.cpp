// How far a disk may go (core/Reach): one rule for both coordinates, both boxes and image counts.

#include "core/Reach.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace granshear {
namespace {

TEST(Reach, OneRuleForBothCoordinatesBothBoxesAndImageCounts) {
    // core/Reach.hpp: |x| < 2^20 L_x and |y| < 2^20 L_y whether y is periodic or walled; NaN is
    // out of reach; image counts within ±2^20.
    for (const bool periodicY : {true, false}) {
        const Box box{2.0, 3.0, periodicY};
        EXPECT_TRUE(withinReach(-2.0 * kReachPeriods + 1.0, 3.0 * kReachPeriods - 1.0, box));
        EXPECT_FALSE(withinReach(2.0 * kReachPeriods, 0.0, box));
        EXPECT_FALSE(withinReach(0.0, -3.0 * kReachPeriods, box));
        EXPECT_FALSE(withinReach(std::nan(""), 0.0, box));
        EXPECT_FALSE(withinReach(0.0, std::nan(""), box));
    }
    EXPECT_TRUE(imageWithinReach(kReachPeriods) && imageWithinReach(-kReachPeriods));
    EXPECT_FALSE(imageWithinReach(kReachPeriods + 1.0) || imageWithinReach(std::nan("")));
}

} // namespace
} // namespace granshear
