// A head-on collision of two small disks, integrated by velocity Verlet on every engine,
// against the exact solution: during contact the overlap δ = σ − r obeys
// δ'' + 2γ δ' + ω0² δ = 0 with reduced mass μ = m/2, ω0² = k/μ = 2ε/(σ² m), γ = b/(2μ) = b/m,
// so the disks separate after t_c = π/ω_d, ω_d = √(ω0² − γ²), with restitution
// e = exp(−γ π/ω_d) (0.92004 for b = 0.0375).
//
// The damping force jumps from 0 to −b v_n when contact begins, and velocity Verlet applies it
// from the first step that finds an overlap, so the outcome depends on where in a step the
// contact begins: up to one step of that force at entry and at exit, a relative error of at
// most 2 (b/μ) dt = 0.15 dt, which therefore bounds every case and makes the outcome converge
// as dt → 0. A collision that begins exactly at contact (onset on a step boundary) does better:
// within 0.05 dt over the working range 0.005 ≤ dt ≤ 0.05 (exit phase still varies with dt;
// at dt = 0.0025 it reaches 0.057 dt).

#include "Support.hpp"

#include "integrate/VelocityVerlet.hpp"

#include <cmath>
#include <numbers>

namespace granshear::test {
namespace {

struct Outcome {
    double restitution;
    double contactTime;
};

/// Two small disks `gap` short of contact approach each other at relative speed 0.2.
Outcome collide(Engine& engine, double dt, const Interaction& in, double gap = 0.0) {
    State s;
    s.box = Box{10.0, 10.0, true};
    s.addDisk(4.0, 5.0, 1.0);
    s.addDisk(5.0 + gap, 5.0, 1.0);
    const double w0 = 0.2; // approach speed
    s.vx[0] = 0.5 * w0;
    s.vx[1] = -0.5 * w0;
    engine.prepare(s, in);
    VelocityVerlet vv(engine, dt);
    vv.start(s);
    long inContact = 0;
    bool touched = false;
    for (long k = 0; k < static_cast<long>(20.0 / dt); ++k) {
        vv.step(s);
        const bool overlap = s.x[1] - s.x[0] < 1.0;
        inContact += overlap;
        touched = touched || overlap;
        if (touched && !overlap) break;
    }
    return {(s.vx[1] - s.vx[0]) / w0, static_cast<double>(inContact) * dt};
}

template <typename Kind>
class HeadOnCollision : public ::testing::Test {
protected:
    std::unique_ptr<Engine> engine = Kind::make();
};
TYPED_TEST_SUITE(HeadOnCollision, EngineKinds, EngineKindNames);

TYPED_TEST(HeadOnCollision, MatchesTheDampedOscillatorAndConvergesAsDtShrinks) {
    const Interaction in{1.0, 0.0375};
    const double gamma = in.damping / 1.0;
    const double omegaD = std::sqrt(2.0 * in.epsilon - gamma * gamma);
    const double exactE = std::exp(-gamma * std::numbers::pi / omegaD);
    const double exactT = std::numbers::pi / omegaD;
    ASSERT_NEAR(exactE, 0.92004, 5e-6);

    // The error is first order and not monotone in dt.
    const double mu = 0.5;
    for (double dt : {0.05, 0.04, 0.03, 0.02, 0.01, 0.005, 0.0025, 0.00125, 0.0003125}) {
        const Outcome o = collide(*this->engine, dt, in);
        const double eError = std::abs(o.restitution - exactE);
        std::printf("dt %.7f: e = %.7f (error %.2e = %.3f dt), t_c = %.4f (exact %.4f)\n", dt,
                    o.restitution, eError, eError / dt, o.contactTime, exactT);
        if (dt >= 0.005) {
            EXPECT_LE(eError, 0.05 * dt) << "dt = " << dt;
        }
        EXPECT_LE(eError, 2.0 * in.damping / mu * dt) << "dt = " << dt;
        EXPECT_LE(std::abs(o.contactTime - exactT), 2.0 * dt) << "dt = " << dt;
    }
}

TYPED_TEST(HeadOnCollision, AnyOnsetPhaseStaysWithinTheDampingSwitchBound) {
    const Interaction in{1.0, 0.0375};
    const double mu = 0.5;
    const double omegaD = std::sqrt(2.0 * in.epsilon - in.damping * in.damping);
    const double exactE = std::exp(-in.damping * std::numbers::pi / omegaD);
    for (double dt : {0.05, 0.02, 0.01}) {
        double worst = 0.0;
        for (int p = 1; p < 20; ++p) { // onsets spread over one step (approach 0.2 dt per step)
            const Outcome o = collide(*this->engine, dt, in, 0.2 * dt * p / 20.0);
            worst = std::max(worst, std::abs(o.restitution - exactE));
            EXPECT_LE(std::abs(o.contactTime - std::numbers::pi / omegaD), 2.0 * dt);
        }
        std::printf("dt %.3f: worst |e - e_exact| over onset phases %.2e = %.3f dt\n", dt, worst,
                    worst / dt);
        EXPECT_LE(worst, 2.0 * in.damping / mu * dt) << "dt = " << dt;
    }
}

TYPED_TEST(HeadOnCollision, WithoutDampingTheBounceIsElastic) {
    const Outcome o = collide(*this->engine, 0.01, Interaction{1.0, 0.0}, 0.3);
    EXPECT_NEAR(o.restitution, 1.0, 1e-3);
}

} // namespace
} // namespace granshear::test
