// The bulk shear stress (observe/Stress, MODEL.md §4): Σ = −(K_xy + W_xy)/V with the kinetic
// part about the bin means, and the wall stresses.

#include "Support.hpp"

#include "core/StressBins.hpp"
#include "observe/Stress.hpp"
#include "registry/EngineRegistry.hpp"

namespace granshear::test {
namespace {

TEST(Stress, BulkShearStressIsVirialPlusProfileSubtractedKinetic) {
    // Two bulk disks in one bin with a bulk–top pair: Σ = −(Σ m δv_x δv_y + W_xy)/V.
    State s;
    s.box = Box{10.0, 10.0, false};
    s.addDisk(5.0, 8.5, 1.0);
    s.addDisk(6.0, 8.6, 1.0);
    s.addDisk(5.3, 9.3, 1.0, 1.0, Role::Top);
    s.vx = {0.1, -0.3, 0.05};
    s.vy = {0.2, 0.1, 0.0};
    const Result r = evaluateAll(*makeEngine("reference"), s);
    const StressBins bins(10.0, 10.0); // one bin
    const StressSample m = measureStress(s, r, bins);
    const double mvx = -0.1, mvy = 0.15;
    const double kxy = (0.1 - mvx) * (0.2 - mvy) + (-0.3 - mvx) * (0.1 - mvy);
    EXPECT_NEAR(m.sigma, -(kxy + r.virialBulk.xy) / 100.0, 1e-16);
    EXPECT_NEAR(m.sigmaYX, -(kxy + r.virialBulk.yx) / 100.0, 1e-16);
    EXPECT_NEAR(m.topWall, -r.topForceX / 10.0, 1e-16);
}

} // namespace
} // namespace granshear::test
