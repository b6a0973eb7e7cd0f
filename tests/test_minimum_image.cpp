// The separation rule of the fast code (core/MinimumImage): the nearest of the nine images.

#include "Support.hpp"

#include "core/MinimumImage.hpp"

#include <cmath>

namespace granshear::test {
namespace {

TEST(Separation, IsTheNearestOfTheNineImages) {
    EXPECT_TRUE(rc::check([] {
        const Box b{uniform(3.4, 40.0), uniform(3.4, 40.0), *rc::gen::arbitrary<bool>()};
        const double xi = uniform(0.0, b.Lx), xj = uniform(0.0, b.Lx);
        const double yi = uniform(0.0, b.Ly), yj = uniform(0.0, b.Ly);
        const Separation sep(b);
        const double dx = sep.dx(xi - xj), dy = sep.dy(yi - yj);
        RC_ASSERT(std::abs(dx) <= 0.5 * b.Lx);
        if (b.periodicY) RC_ASSERT(std::abs(dy) <= 0.5 * b.Ly);
        RC_ASSERT(std::sqrt(dx * dx + dy * dy) == nearestOfTheImages(xi - xj, yi - yj, b));
    }));
}

} // namespace
} // namespace granshear::test
