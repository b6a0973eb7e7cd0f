// Permuting a state (core/State): every per-disk array moves alike, files stay in id order, and
// what is no permutation is refused.

#include "Support.hpp"

#include "io/DataFile.hpp"

#include <stdexcept>

namespace granshear::test {
namespace {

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
