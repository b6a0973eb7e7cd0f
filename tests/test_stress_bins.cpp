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

TEST(StressBins, MeansAreOverTheBulkAndNameEachBulkDisksBin) {
    State s;
    s.box = Box{10.0, 10.0, false};
    s.addDisk(1.0, 0.5, 1.0);
    s.addDisk(2.0, 9.9, 1.0, 1.0, Role::Top); // a boundary disk: in no bin, in no mean
    s.addDisk(3.0, 2.9, 1.0);
    s.addDisk(4.0, 2.1, 1.0);
    s.vx = {1.0, 100.0, 2.0, 4.0};
    s.vy = {0.0, 100.0, -1.0, 1.0};
    const StressBins bins(10.0, 1.4);
    const BinMeans m = bulkBinMeans(s, bins);
    EXPECT_EQ(m.binOfDisk, (std::vector<std::int32_t>{0, -1, 2, 1}));
    EXPECT_EQ(m.count, (std::vector<long>{1, 1, 1, 0, 0, 0, 0, 0}));
    EXPECT_EQ(m.vx[0], 1.0);
    EXPECT_EQ(m.vx[7], 0.0); // the top disk's bin has no bulk disk
    EXPECT_EQ(m.vy[2], -1.0);
}

} // namespace
} // namespace granshear
