// floorExact (core/Floor): the bits of std::floor for every double, so the cell grid, and with
// it the memory order and every committed result, cannot tell the two apart.

#include "Support.hpp"

#include "core/Floor.hpp"

#include <cstring>
#include <limits>
#include <vector>

namespace granshear::test {
namespace {

void expectFloorBits(double v) {
    const double want = std::floor(v), got = floorExact(v);
    if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(got)) << v;
        return;
    }
    EXPECT_EQ(std::memcmp(&want, &got, sizeof want), 0) << v << ": " << got << " for " << want;
}

TEST(FloorExact, GivesTheBitsOfStdFloorAtTheEdges) {
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> edges = {0.0,
                                 -0.0,
                                 inf,
                                 -inf,
                                 std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::denorm_min(),
                                 std::numeric_limits<double>::max(),
                                 0x1p52,
                                 0x1p52 - 0.5,
                                 0x1p53,
                                 0x1p63,
                                 0x1p64};
    for (double k = -3.0; k <= 3.0; k += 1.0)
        for (const double d : {0.0, 0.5, 0.25, 0.999999999999, 1e-300})
            edges.insert(edges.end(),
                         {k + d, k - d, std::nextafter(k, inf), std::nextafter(k, -inf)});
    for (const double v : edges) {
        expectFloorBits(v);
        expectFloorBits(-v);
    }
}

TEST(FloorExact, GivesTheBitsOfStdFloorOverEveryMagnitude) {
    EXPECT_TRUE(rc::check([] {
        const auto bits = *rc::gen::arbitrary<std::uint64_t>();
        double v;
        std::memcpy(&v, &bits, sizeof v); // every pattern: all exponents, signs, NaNs
        expectFloorBits(v);
        const double scaled = (*rc::gen::inRange(-1000000, 1000000)) / 997.0;
        expectFloorBits(scaled);
    }));
}

} // namespace
} // namespace granshear::test
