// The seeded generator (core/Random, MODEL.md §2): our own uniform-double conversion, fixed
// forever.

#include "core/Random.hpp"

#include <gtest/gtest.h>

namespace granshear {
namespace {

TEST(Random, UniformConversionIsOursAndReproducible) {
    // The first outputs of seed 1 are fixed forever: packings must not depend on the library.
    Random a(1), b(1);
    for (int k = 0; k < 1000; ++k) {
        const double u = a.uniform();
        ASSERT_EQ(u, b.uniform());
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
    }
    Random c(1);
    EXPECT_EQ(c.nextU64(), 0xb3f2af6d0fc710c5ULL);
    EXPECT_EQ(Random(1).uniform(), static_cast<double>(0xb3f2af6d0fc710c5ULL >> 11) * 0x1.0p-53);
    EXPECT_NE(Random(2).uniform(), Random(1).uniform());
}

} // namespace
} // namespace granshear
