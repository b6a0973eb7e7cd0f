// The linear-profile constraint (constraints/LinearProfile, MODEL.md §3): every bin's mean v_x
// becomes U⟨y⟩_b/L_y and v_y is left alone.

#include "Support.hpp"

#include "constraints/LinearProfile.hpp"
#include "core/StressBins.hpp"

#include <cmath>

namespace granshear::test {
namespace {

TEST(LinearProfile, EveryBinsMeanVelocityBecomesTheLinearProfile) {
    EXPECT_TRUE(rc::check([] {
        State s = randomState(*rc::gen::inRange(20, 300), 0.85, true, 1.0,
                              *rc::gen::arbitrary<std::uint64_t>());
        const double u = *rc::gen::inRange(-100, 100) / 1000.0;
        const StressBins bins(s.box.Ly, 1.4);
        const std::vector<double> vy = s.vy;
        enforceLinearProfile(s, bins, u);
        std::vector<double> sv(bins.count(), 0.0), sy(bins.count(), 0.0);
        std::vector<int> n(bins.count(), 0);
        for (std::size_t i = 0; i < s.size(); ++i) {
            if (s.role[i] != Role::Bulk) continue;
            const int b = bins.binOf(s.y[i]);
            sv[b] += s.vx[i], sy[b] += s.y[i], ++n[b];
        }
        for (int b = 0; b < bins.count(); ++b)
            if (n[b] > 0)
                RC_ASSERT(std::abs(sv[b] / n[b] - u * (sy[b] / n[b]) / s.box.Ly) <= 1e-15);
        RC_ASSERT(s.vy == vy);
    }));
}

} // namespace
} // namespace granshear::test
