// The integrators against CVODE (SUNDIALS), which solves the exact equations of motion with a
// restart at every contact event. CVODE itself is first checked against the exact damped
// oscillator of a head-on collision and shown converged far below the errors it judges.

#include "Support.hpp"

#include "core/MinimumImage.hpp"
#include "core/Random.hpp"
#include "integrate/CvodeReference.hpp"
#include "integrate/Integrator.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"

#include <cmath>
#include <numbers>

namespace granshear::test {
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

/// A compressed periodic packing stirred gently: the first velocity seed for which no contact
/// opens or closes over t = 5, damped or not (a minimum may hold pairs just at contact).
State smoothSystem(Engine& e) {
    const State packed = quenchedPacking(16, 1.2, 41, e);
    for (std::uint64_t seed = 42; seed < 142; ++seed) {
        State s = packed;
        randomVelocities(s, 0.005, seed);
        bool smooth = true;
        for (double b : {0.0, 0.0375}) {
            State t = s;
            e.prepare(t, Interaction{1.0, b});
            smooth = smooth && integrateWithCvode(e, t, 5.0).contactEvents == 0;
        }
        if (smooth) return s;
    }
    ADD_FAILURE() << "no velocity seed keeps every contact";
    return packed;
}

/// A dilute gas whose disks collide often: contacts open and close.
State collidingSystem() {
    State s = randomState(8, 0.5, false, 1.0, 43, 0.3);
    return s;
}

State reference(Engine& e, State s, double T, const Interaction& in, double rtol = 1e-12) {
    e.prepare(s, in);
    CvodeOptions o;
    o.relativeTolerance = rtol;
    integrateWithCvode(e, s, T, 0.0, o);
    return s;
}

State integrate(Engine& e, const std::string& name, State s, double dt, double T,
                const Interaction& in) {
    e.prepare(s, in);
    auto integ = makeIntegrator(name, e, dt);
    integ->start(s);
    for (long k = 0; k < std::lround(T / dt); ++k) integ->step(s);
    return s;
}

TEST(Cvode, IsConvergedFarBelowTheIntegratorErrors) {
    auto e = makeEngine("reference");
    const Interaction in{1.0, 0.0375};
    for (const State& s0 : {smoothSystem(*e), collidingSystem()}) {
        const State tight = reference(*e, s0, 10.0, in, 1e-12);
        const State loose = reference(*e, s0, 10.0, in, 1e-10);
        const double refError = maxDisplacement(tight, loose);
        const double vvError =
            maxDisplacement(tight, integrate(*e, "velocity-verlet", s0, 0.01, 10.0, in));
        std::printf("CVODE rtol 1e-10 vs 1e-12: %.2e; velocity Verlet dt 0.01: %.2e\n", refError,
                    vvError);
        EXPECT_LT(refError, 1e-7);
        EXPECT_LT(refError, 1e-3 * vvError);
    }
}

struct OrderCase {
    std::string integrator;
    double damping;
    double lo, hi; ///< accepted range of the measured order
    double dt;     ///< largest of dt, dt/2, dt/4 (high orders need larger dt to stay above
                   ///< CVODE's own error, ~1e-11 here)
};

TEST(Integrators, GlobalErrorHasTheExpectedOrderForSmoothMotion) {
    auto e = makeEngine("reference");
    const State s0 = smoothSystem(*e);
    const double T = 5.0;
    // Velocity Verlet is second order without damping and first order with it (damping sees
    // the half-step velocity, MODEL.md §3); RK4 is fourth order and Gear's six-value method fifth
    // order (with its exact start-up) either way.
    for (const OrderCase& c :
         {OrderCase{"velocity-verlet", 0.0, 1.8, 2.2, 0.04},
          OrderCase{"velocity-verlet", 0.0375, 0.8, 1.3, 0.04},
          OrderCase{"rk4", 0.0, 3.6, 4.4, 0.2}, OrderCase{"rk4", 0.0375, 3.6, 4.4, 0.2},
          OrderCase{"gear5", 0.0, 4.4, 5.8, 0.1}, OrderCase{"gear5", 0.0375, 4.4, 5.8, 0.1}}) {
        const Interaction in{1.0, c.damping};
        e->prepare(s0, in);
        State ref = s0;
        const CvodeReport rep = integrateWithCvode(*e, ref, T);
        ASSERT_EQ(rep.contactEvents, 0) << "the smooth system changed contacts";
        double errors[3];
        const double dts[3] = {c.dt, c.dt / 2, c.dt / 4};
        for (int k = 0; k < 3; ++k)
            errors[k] = maxDisplacement(ref, integrate(*e, c.integrator, s0, dts[k], T, in));
        const double order = std::log2(errors[1] / errors[2]);
        std::printf("%-16s b = %.4f: errors %.2e %.2e %.2e, order %.2f (then %.2f)\n",
                    c.integrator.c_str(), c.damping, errors[0], errors[1], errors[2],
                    std::log2(errors[0] / errors[1]), order);
        EXPECT_GE(order, c.lo) << c.integrator << " b = " << c.damping;
        EXPECT_LE(order, c.hi) << c.integrator << " b = " << c.damping;
    }
}

TEST(Integrators, OrderThatSurvivesContactEventsIsReported) {
    auto e = makeEngine("reference");
    const State s0 = collidingSystem();
    const Interaction in{1.0, 0.0375};
    const double T = 10.0;
    State ref = s0;
    e->prepare(ref, in);
    const CvodeReport rep = integrateWithCvode(*e, ref, T);
    ASSERT_GT(rep.contactEvents, 4);
    for (const std::string& name : integratorNames()) {
        double errors[3];
        const double dts[3] = {0.02, 0.01, 0.005};
        for (int k = 0; k < 3; ++k)
            errors[k] = maxDisplacement(ref, integrate(*e, name, s0, dts[k], T, in));
        std::printf("%-16s with %ld contact events: errors %.2e %.2e %.2e, orders %.2f %.2f\n",
                    name.c_str(), rep.contactEvents, errors[0], errors[1], errors[2],
                    std::log2(errors[0] / errors[1]), std::log2(errors[1] / errors[2]));
        EXPECT_LT(errors[2], errors[0]) << name;
    }
}

} // namespace
} // namespace granshear::test
