// Stress bins (core/StressBins, MODEL.md §4): ⌈L_y/w⌉ bins over [0, L_y), the last one
// narrower, and every height in the nearest bin.

#include "core/StressBins.hpp"

#include <gtest/gtest.h>

namespace granshear {
namespace {

TEST(StressBins, CoverTheBulkWithANarrowerLastBin) {
    const StressBins bins(10.0, 1.4);
    EXPECT_EQ(bins.count(), 8); // ⌈10/1.4⌉
    EXPECT_DOUBLE_EQ(bins.height(0), 1.4);
    EXPECT_NEAR(bins.height(7), 10.0 - 7 * 1.4, 1e-12);
    EXPECT_EQ(bins.binOf(-0.3), 0); // outside [0, L_y): nearest bin
    EXPECT_EQ(bins.binOf(10.5), 7);
    EXPECT_EQ(bins.binOf(1e300), 7); // far beyond an int of bins
    EXPECT_EQ(bins.binOf(-1e300), 0);
    EXPECT_EQ(bins.binOf(2.9), 2);
}

} // namespace
} // namespace granshear
