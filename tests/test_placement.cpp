// Random placement (quench/Placement, MODEL.md §2): half small, half large, inside the box, in
// memory order that follows space.

#include "core/State.hpp"
#include "quench/Placement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <tuple>

namespace granshear {
namespace {

TEST(Placement, HalfSmallHalfLargeInsideTheBox) {
    const double L = squareSideFor(1000, 0.85, 1.4);
    const State s = randomPlacement(1000, Box{L, L, true}, 3);
    EXPECT_NEAR(packingFraction(s), 0.85, 1e-12);
    int small = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        small += s.diameter[i] == 1.0;
        EXPECT_TRUE(s.x[i] >= 0.0 && s.x[i] < L && s.y[i] >= 0.0 && s.y[i] < L);
    }
    EXPECT_EQ(small, 500);
    // Memory order follows space: strips 16 wide in x, bands 2 high within a strip, x within a
    // band.
    for (std::size_t i = 1; i < s.size(); ++i) {
        const auto key = [&](std::size_t k) {
            return std::tuple{std::floor(s.x[k] / 16.0), std::floor(s.y[k] / 2.0), s.x[k]};
        };
        EXPECT_LE(key(i - 1), key(i)) << "disk " << i;
    }
    EXPECT_THROW(randomPlacement(1, Box{L, L, true}, 3), std::invalid_argument);
    EXPECT_THROW(squareSideFor(10, -0.1, 1.4), std::invalid_argument);
}

} // namespace
} // namespace granshear
