// Trajectories of velocity Verlet (MODEL.md §3) on every engine: energy conservation of order dt²
// for smooth undamped motion, time reversibility, momentum conservation, the rigid top
// boundary at constant velocity or force, and the two engines following the same trajectory.

#include "Support.hpp"

#include "core/Random.hpp"
#include "integrate/VelocityVerlet.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"

#include <cmath>

namespace granshear::test {
namespace {

double kinetic(const State& s) {
    double k = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
        k += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
    return k;
}

struct EnergyRun {
    double maxError;    ///< max_t |E(t) − E(0)|
    bool contactsFixed; ///< no contact opened or closed
};

/// Undamped run of duration T: the largest excursion of the total energy.
EnergyRun energyError(Engine& e, State s, double dt, double T) {
    e.prepare(s, Interaction{1.0, 0.0});
    VelocityVerlet vv(e, dt);
    const Request req{.energy = true, .contacts = true};
    vv.start(s, req);
    const double e0 = kinetic(s) + vv.result().potentialEnergy;
    const long pairs0 = vv.result().contactPairs;
    EnergyRun run{0.0, true};
    for (long k = 0; k < std::lround(T / dt); ++k) {
        vv.step(s, req);
        run.maxError =
            std::max(run.maxError, std::abs(kinetic(s) + vv.result().potentialEnergy - e0));
        run.contactsFixed = run.contactsFixed && vv.result().contactPairs == pairs0;
    }
    return run;
}

template <typename Kind>
class Trajectory : public ::testing::Test {
protected:
    std::unique_ptr<Engine> engine = Kind::make();
};
TYPED_TEST_SUITE(Trajectory, EngineKinds, EngineKindNames);

TYPED_TEST(Trajectory, EnergyErrorIsSecondOrderForSmallOscillationsAboutAMinimum) {
    // A compressed packing (φ = 1.1) oscillating with amplitude ~1e-5: no contact changes.
    State s = quenchedPacking(64, 1.1, 21, *this->engine);
    randomVelocities(s, 1e-5, 22);
    const EnergyRun coarse = energyError(*this->engine, s, 0.05, 20.0);
    const EnergyRun fine = energyError(*this->engine, s, 0.025, 20.0);
    ASSERT_TRUE(coarse.contactsFixed && fine.contactsFixed);
    const double ratio = coarse.maxError / fine.maxError;
    std::printf("no contact changes: energy error %.3e (dt 0.05) / %.3e (dt 0.025) = %.3f\n",
                coarse.maxError, fine.maxError, ratio);
    EXPECT_NEAR(ratio, 4.0, 0.5);
}

TYPED_TEST(Trajectory, EnergyErrorRatioWithContactChangesIsReported) {
    // A packing near jamming stirred hard enough to open and close contacts: the force has a
    // kink at contact, so the order is not guaranteed; the ratio is reported.
    State s = quenchedPacking(64, 0.85, 23, *this->engine);
    randomVelocities(s, 0.02, 24);
    const EnergyRun coarse = energyError(*this->engine, s, 0.05, 20.0);
    const EnergyRun fine = energyError(*this->engine, s, 0.025, 20.0);
    EXPECT_FALSE(coarse.contactsFixed);
    const double ratio = coarse.maxError / fine.maxError;
    std::printf("with contact changes: energy error %.3e (dt 0.05) / %.3e (dt 0.025) = %.3f\n",
                coarse.maxError, fine.maxError, ratio);
    this->RecordProperty("energy_error_ratio_with_contact_changes", std::to_string(ratio));
    EXPECT_GT(ratio, 1.0);
}

TYPED_TEST(Trajectory, ReversingVelocitiesRetracesTheRun) {
    State start = quenchedPacking(100, 0.9, 25, *this->engine);
    randomVelocities(start, 1e-3, 26);
    State s = start;
    this->engine->prepare(s, Interaction{1.0, 0.0});
    for (int leg = 0; leg < 2; ++leg) {
        VelocityVerlet vv(*this->engine, 0.05);
        vv.start(s);
        for (int k = 0; k < 400; ++k) vv.step(s);
        for (std::size_t i = 0; i < s.size(); ++i) {
            s.vx[i] = -s.vx[i];
            s.vy[i] = -s.vy[i];
        }
    }
    double worst = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
        worst = std::max({worst, std::abs(s.unwrappedX(i) - start.unwrappedX(i)),
                          std::abs(s.unwrappedY(i) - start.unwrappedY(i)),
                          std::abs(s.vx[i] - start.vx[i]), std::abs(s.vy[i] - start.vy[i])});
    EXPECT_LT(worst, 1e-12);
}

TYPED_TEST(Trajectory, DampedPeriodicRunConservesMomentum) {
    State s = quenchedPacking(100, 0.85, 27, *this->engine);
    randomVelocities(s, 0.01, 28);
    for (std::size_t i = 0; i < s.size(); ++i) s.vx[i] += 0.003; // nonzero total momentum
    auto momentum = [&] {
        double px = 0.0, py = 0.0;
        for (std::size_t i = 0; i < s.size(); ++i) px += s.vx[i], py += s.vy[i];
        return std::pair{px, py};
    };
    const auto [px0, py0] = momentum();
    this->engine->prepare(s, Interaction{1.0, 0.0375});
    VelocityVerlet vv(*this->engine, 0.05);
    vv.start(s);
    for (int k = 0; k < 1000; ++k) vv.step(s);
    const auto [px, py] = momentum();
    EXPECT_NEAR(px, px0, 1e-13);
    EXPECT_NEAR(py, py0, 1e-13);
    EXPECT_LT(kinetic(s), 0.5 * 100 * (0.01 * 0.01 * 2 + 0.003 * 0.003)); // damping took some
}

TYPED_TEST(Trajectory, TopBoundaryAtConstantVelocityMovesRigidly) {
    State s = randomState(150, 0.85, true, 1.0, 29, 0.01, 0.0);
    const State start = s;
    const double u = 0.05, dt = 0.05;
    this->engine->prepare(s, Interaction{});
    VelocityVerlet vv(*this->engine, dt, TopDrive{TopDrive::Mode::Velocity, u, 0.0});
    vv.start(s);
    for (int k = 0; k < 500; ++k) vv.step(s);
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Top) {
            EXPECT_NEAR(s.unwrappedX(i) - start.unwrappedX(i), u * vv.time(), 1e-12);
            EXPECT_EQ(s.y[i], start.y[i]);
            EXPECT_EQ(s.vx[i], u);
            EXPECT_EQ(s.vy[i], 0.0);
        } else if (s.role[i] == Role::Bottom) {
            EXPECT_EQ(s.x[i], start.x[i]);
            EXPECT_EQ(s.y[i], start.y[i]);
        }
    }
}

TYPED_TEST(Trajectory, TopBoundaryUnderConstantForceAcceleratesAsARigidBody) {
    // Free top boundary (no bulk to touch): U = F0 t/M and x = F0 t²/(2M), which velocity Verlet
    // integrates exactly for a constant force.
    State s;
    s.box = Box{12.0, 12.0, false};
    for (int k = 0; k < 6; ++k) s.addDisk(2.0 * k, 11.0, 1.0, 1.0, Role::Top);
    s.addDisk(3.0, 1.0, 1.0, 1.0, Role::Bottom);
    s.addDisk(3.0, 5.0, 1.0);
    const State start = s;
    const double F0 = 0.3, M = 6.0, dt = 0.05;
    this->engine->prepare(s, Interaction{});
    VelocityVerlet vv(*this->engine, dt, TopDrive{TopDrive::Mode::Force, 0.0, F0});
    vv.start(s);
    for (int k = 0; k < 200; ++k) vv.step(s);
    const double t = vv.time();
    EXPECT_NEAR(vv.topVelocity(), F0 * t / M, 1e-12);
    for (std::size_t i = 0; i < 6; ++i)
        EXPECT_NEAR(s.unwrappedX(i) - start.x[i], 0.5 * F0 * t * t / M, 1e-11);
}

TYPED_TEST(Trajectory, UnderConstantForceMomentumChangesByAppliedAndBottomForces) {
    // d(P_bulk + M U)/dt = F0 − (x force on the bottom from the bulk), step by step.
    State s = randomState(150, 0.9, true, 1.0, 30, 0.0, 0.0);
    const double F0 = 0.05, dt = 0.05;
    this->engine->prepare(s, Interaction{});
    VelocityVerlet vv(*this->engine, dt, TopDrive{TopDrive::Mode::Force, 0.0, F0});
    const Request req{.virial = true};
    vv.start(s, req);
    auto momentum = [&] {
        double p = 0.0;
        for (std::size_t i = 0; i < s.size(); ++i)
            if (s.role[i] != Role::Bottom) p += s.mass[i] * s.vx[i];
        return p;
    };
    for (int k = 0; k < 300; ++k) {
        const double p0 = momentum();
        const double b0 = vv.result().bottomForceX;
        vv.step(s, req);
        const double expected = 0.5 * dt * ((F0 - b0) + (F0 - vv.result().bottomForceX));
        ASSERT_NEAR(momentum() - p0, expected, 1e-13) << "step " << k;
        double topV = 0.0;
        for (std::size_t i = 0; i < s.size(); ++i)
            if (s.role[i] == Role::Top) topV = s.vx[i];
        ASSERT_EQ(topV, vv.topVelocity());
    }
    EXPECT_GT(vv.topVelocity(), 0.0);
}

TEST(TrajectoryAgreement, EnginesFollowTheSameTrajectoryFor1000Steps) {
    auto cells = makeEngine("cells");
    auto reference = makeEngine("reference");
    State a = quenchedPacking(256, 0.85, 31, *cells);
    randomVelocities(a, 1e-3, 32);
    State b = a;
    cells->prepare(a, Interaction{});
    reference->prepare(b, Interaction{});
    VelocityVerlet va(*cells, 0.05), vb(*reference, 0.05);
    va.start(a);
    vb.start(b);
    double worst = 0.0;
    for (int k = 0; k < 1000; ++k) {
        va.step(a);
        vb.step(b);
        for (std::size_t i = 0; i < a.size(); ++i)
            worst = std::max({worst, std::abs(a.unwrappedX(i) - b.unwrappedX(i)),
                              std::abs(a.unwrappedY(i) - b.unwrappedY(i)),
                              std::abs(a.vx[i] - b.vx[i]), std::abs(a.vy[i] - b.vy[i])});
    }
    std::printf("max position/velocity difference over 1000 steps: %.3e\n", worst);
    EXPECT_LT(worst, 1e-10);
}

} // namespace
} // namespace granshear::test
