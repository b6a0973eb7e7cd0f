// The ground truth of the integrators (integrate/CvodeReference): CVODE with a restart at every
// contact event against the exact damped oscillator of a head-on collision.

#include "integrate/CvodeReference.hpp"
#include "registry/EngineRegistry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace granshear {
namespace {

TEST(Cvode, ReproducesTheExactHeadOnCollision) {
    // Small disks touching at t = 0, approaching at w0: overlap δ = (w0/ω_d) e^{−γt} sin(ω_d t)
    // until t_c = π/ω_d, then separation at e w0 (γ = b/m, ω_d² = 2ε/(σ²m) − γ²).
    const double b = 0.0375, w0 = 0.2, gamma = b, omegaD = std::sqrt(2.0 - b * b);
    const double tc = std::numbers::pi / omegaD, e = std::exp(-gamma * tc);
    auto exactR = [&](double t) {
        return t < tc ? 1.0 - w0 / omegaD * std::exp(-gamma * t) * std::sin(omegaD * t)
                      : 1.0 + e * w0 * (t - tc);
    };
    auto engine = makeEngine("reference");
    for (double T : {1.0, 2.0, 4.0}) {
        State s;
        s.box = Box{10.0, 10.0, true};
        s.addDisk(4.0, 5.0, 1.0);
        s.addDisk(5.0, 5.0, 1.0);
        s.vx = {0.5 * w0, -0.5 * w0};
        engine->prepare(s, Interaction{1.0, b});
        const CvodeReport rep = integrateWithCvode(*engine, s, T);
        EXPECT_NEAR(s.x[1] - s.x[0], exactR(T), 1e-9) << "t = " << T;
        EXPECT_NEAR(0.5 * (s.x[0] + s.x[1]), 4.5, 1e-12);
        EXPECT_EQ(rep.contactEvents, T > tc ? 1 : 0) << "t = " << T; // the release (onset at t = 0)
    }
}

} // namespace
} // namespace granshear
