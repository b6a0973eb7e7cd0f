// Memory order (issue 13): the cell engine keeps disks along a Hilbert curve. The curve visits
// every cell once, each step to a neighbouring cell; the order depends on positions and ids
// alone; permuting a state moves every per-disk array alike and files stay in id order.

#include "Support.hpp"

#include "cells/SpatialOrder.hpp"
#include "core/Random.hpp"
#include "io/DataFile.hpp"

#include <algorithm>
#include <numeric>
#include <set>

namespace granshear::test {
namespace {

Permutation shuffled(std::size_t n, std::uint64_t seed) {
    Permutation p(n);
    std::iota(p.begin(), p.end(), std::uint32_t{0});
    Random rng(seed);
    for (std::size_t k = n; k > 1; --k)
        std::swap(p[k - 1], p[static_cast<std::size_t>(rng.uniform() * static_cast<double>(k))]);
    return p;
}

TEST(HilbertIndex, VisitsEveryCellOnceEachStepToANeighbour) {
    for (int bits = 1; bits <= 6; ++bits) {
        const std::uint32_t side = 1u << bits;
        std::vector<std::pair<std::uint32_t, std::uint32_t>> at(std::size_t{side} * side);
        std::set<std::uint64_t> seen;
        for (std::uint32_t x = 0; x < side; ++x)
            for (std::uint32_t y = 0; y < side; ++y) {
                const std::uint64_t d = cells::hilbertIndex(x, y, bits);
                ASSERT_LT(d, at.size());
                ASSERT_TRUE(seen.insert(d).second) << "cell (" << x << ", " << y << ") twice";
                at[d] = {x, y};
            }
        for (std::size_t d = 1; d < at.size(); ++d) {
            const long dx = static_cast<long>(at[d].first) - static_cast<long>(at[d - 1].first);
            const long dy = static_cast<long>(at[d].second) - static_cast<long>(at[d - 1].second);
            EXPECT_EQ(std::abs(dx) + std::abs(dy), 1) << "bits " << bits << ", step " << d;
        }
    }
}

TEST(HilbertOrder, DependsOnPositionsAndIdsNotOnTheInputOrder) {
    for (bool walled : {false, true}) {
        const State s = randomState(2000, 0.8, walled, 1.5, 17);
        const Permutation a = cells::hilbertOrder(s, 1.7);
        State t = s;
        permute(t, shuffled(s.size(), 5));
        const Permutation b = cells::hilbertOrder(t, 1.7);
        for (std::size_t k = 0; k < s.size(); ++k) ASSERT_EQ(s.id[a[k]], t.id[b[k]]) << k;
        // Near in memory is near in space: consecutive disks are a few cells apart on average.
        double hop = 0.0;
        for (std::size_t k = 1; k < a.size(); ++k)
            hop += std::hypot(s.x[a[k]] - s.x[a[k - 1]], s.y[a[k]] - s.y[a[k - 1]]);
        EXPECT_LT(hop / static_cast<double>(a.size() - 1), 3.0);
    }
}

TEST(Permute, MovesEveryArrayAndFilesStayInIdOrder) {
    const State s = randomState(300, 0.8, true, 1.0, 3);
    State t = s;
    const Permutation p = shuffled(s.size(), 11);
    permute(t, p);
    for (std::size_t k = 0; k < s.size(); ++k) {
        const std::size_t i = p[k];
        EXPECT_EQ(t.x[k], s.x[i]);
        EXPECT_EQ(t.y[k], s.y[i]);
        EXPECT_EQ(t.vx[k], s.vx[i]);
        EXPECT_EQ(t.vy[k], s.vy[i]);
        EXPECT_EQ(t.imageX[k], s.imageX[i]);
        EXPECT_EQ(t.imageY[k], s.imageY[i]);
        EXPECT_EQ(t.diameter[k], s.diameter[i]);
        EXPECT_EQ(t.mass[k], s.mass[i]);
        EXPECT_EQ(t.role[k], s.role[i]);
        EXPECT_EQ(t.id[k], s.id[i]);
    }
    const PackingInfo info{300, 1.0, 0.8, 3};
    EXPECT_EQ(formatDataFile(t, info), formatDataFile(s, info));
    State back = t;
    permute(back, idOrder(t));
    EXPECT_EQ(back.id, s.id);
    EXPECT_EQ(back.x, s.x);
    const Permutation inv = inverse(p);
    for (std::size_t k = 0; k < p.size(); ++k) EXPECT_EQ(inv[p[k]], k);
}

TEST(Permute, RefusesWhatIsNoPermutation) {
    State s = randomState(4, 0.5, false, 1.0, 1);
    EXPECT_THROW(permute(s, {0, 1, 2}), std::invalid_argument);
    EXPECT_THROW(permute(s, {0, 1, 2, 2}), std::invalid_argument);
    EXPECT_THROW(permute(s, {0, 1, 2, 4}), std::invalid_argument);
    EXPECT_NO_THROW(permute(s, {3, 2, 1, 0}));
}

} // namespace
} // namespace granshear::test
