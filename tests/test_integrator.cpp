// The integrators (integrate/Integrator: velocity Verlet, RK4, Gear 5) against CVODE, which solves
// the exact equations of motion with a restart at every contact event, after CVODE is shown
// converged far below the errors it judges.

#include "Support.hpp"

#include "integrate/CvodeReference.hpp"
#include "integrate/Integrator.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace granshear::test {
namespace {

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

/// A dilute gas of 8 disks that collide often: contacts open and close.
State collidingSystem(std::uint64_t seed = 43) {
    return randomState(8, 0.5, false, 1.0, seed, 0.3);
}

State reference(Engine& e, State s, double T, const Interaction& in, double rtol = 1e-12) {
    e.prepare(s, in);
    CvodeOptions o;
    o.relativeTolerance = rtol;
    integrateWithCvode(e, s, T, 0.0, o);
    return s;
}

/// An integrator's steps: the end state and the contacts that began and ended between steps.
struct Steps {
    State end;
    long onsets = 0, releases = 0;
};

Steps integrate(Engine& e, const std::string& name, State s, double dt, double T,
                const Interaction& in) {
    e.prepare(s, in);
    auto integ = makeIntegrator(name, e, dt);
    Request contacts;
    contacts.contactList = true;
    integ->start(s, contacts);
    auto before = integ->result().contactList;
    // Pairs of `a` (sorted) that `b` (sorted) lacks.
    const auto missing = [](const auto& a, const auto& b) {
        return std::count_if(a.begin(), a.end(), [&](const auto& pair) {
            return !std::binary_search(b.begin(), b.end(), pair);
        });
    };
    Steps run;
    for (long k = 0; k < std::lround(T / dt); ++k) {
        integ->step(s, contacts);
        const auto& after = integ->result().contactList;
        run.onsets += missing(after, before);
        run.releases += missing(before, after);
        before = after;
    }
    run.end = std::move(s);
    return run;
}

TEST(Cvode, IsConvergedFarBelowTheIntegratorErrors) {
    auto e = makeEngine("reference");
    const Interaction in{1.0, 0.0375};
    for (const State& s0 : {smoothSystem(*e), collidingSystem()}) {
        const State tight = reference(*e, s0, 10.0, in, 1e-12);
        const State loose = reference(*e, s0, 10.0, in, 1e-10);
        const double refError = maxDisplacement(tight, loose);
        const double vvError =
            maxDisplacement(tight, integrate(*e, "velocity-verlet", s0, 0.01, 10.0, in).end);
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
            errors[k] = maxDisplacement(ref, integrate(*e, c.integrator, s0, dts[k], T, in).end);
        const double order = std::log2(errors[1] / errors[2]);
        std::printf("%-16s b = %.4f: errors %.2e %.2e %.2e, order %.2f (then %.2f)\n",
                    c.integrator.c_str(), c.damping, errors[0], errors[1], errors[2],
                    std::log2(errors[0] / errors[1]), order);
        EXPECT_GE(order, c.lo) << c.integrator << " b = " << c.damping;
        EXPECT_LE(order, c.hi) << c.integrator << " b = " << c.damping;
    }
}

/// Least-squares slope of log(error) against log(dt).
double fittedOrder(const std::vector<double>& dts, const std::vector<double>& logErrors) {
    const double n = static_cast<double>(dts.size());
    double mx = 0, my = 0;
    for (std::size_t k = 0; k < dts.size(); ++k) mx += std::log(dts[k]) / n, my += logErrors[k] / n;
    double sxy = 0, sxx = 0;
    for (std::size_t k = 0; k < dts.size(); ++k) {
        const double dx = std::log(dts[k]) - mx;
        sxy += dx * (logErrors[k] - my);
        sxx += dx * dx;
    }
    return sxy / sxx;
}

TEST(Integrators, GlobalErrorIsSecondOrderWithContactEvents) {
    // The expected order and its band were fixed from this argument before any slope was
    // measured. A fixed step straddles each contact onset and release at a phase within the
    // step that the method cannot see. Without damping the force is continuous at contact but
    // its derivative jumps (V'' does): the straddling step errs by O(dt²) in velocity whatever
    // the method's smooth order, and a number of events independent of dt carries that to a
    // global O(dt²). Velocity Verlet stays second order; RK4 and Gear 5 fall to second. The
    // per-event error depends on the straddling phase, which changes with dt, so one system's
    // slope scatters (1.1 to 2.5 over eight): the slope is that of the mean log error over
    // eight systems (the mean of their slopes), band 2 ± 0.35. With damping the force itself
    // jumps, O(dt) per event of either sign: one system's slope ranged 0.6 to 1.4, and the
    // damped case is not asserted here.
    const Interaction in{1.0, 0.0};
    const double T = 10.0;
    const std::vector<double> dts = {0.04, 0.02, 0.01, 0.005};
    auto e = makeEngine("reference");
    for (const std::string& name : integratorNames()) {
        std::vector<double> meanLogError(dts.size(), 0.0);
        long onsets = 0, releases = 0;
        for (std::uint64_t seed = 51; seed < 59; ++seed) {
            const State s0 = collidingSystem(seed);
            State ref = s0;
            e->prepare(ref, in);
            const long events = integrateWithCvode(*e, ref, T).contactEvents;
            for (std::size_t k = 0; k < dts.size(); ++k) {
                const Steps run = integrate(*e, name, s0, dts[k], T, in);
                meanLogError[k] += std::log(maxDisplacement(ref, run.end)) / 8.0;
                // Contacts begin and end in the interval (so the run is not contact-free),
                // and the finest runs meet CVODE's events (at larger dt a grazing contact may
                // come or go).
                EXPECT_GT(run.onsets, 0) << name << " seed " << seed << " dt " << dts[k];
                EXPECT_GT(run.releases, 0) << name << " seed " << seed << " dt " << dts[k];
                if (k + 1 == dts.size()) {
                    EXPECT_EQ(run.onsets + run.releases, events) << name << " seed " << seed;
                    onsets += run.onsets, releases += run.releases;
                }
            }
        }
        const double p = fittedOrder(dts, meanLogError);
        std::printf("%-16s %ld onsets, %ld releases: geometric mean errors %.2e %.2e %.2e %.2e, "
                    "order %.2f\n",
                    name.c_str(), onsets, releases, std::exp(meanLogError[0]),
                    std::exp(meanLogError[1]), std::exp(meanLogError[2]), std::exp(meanLogError[3]),
                    p);
        EXPECT_GE(p, 2.0 - 0.35) << name;
        EXPECT_LE(p, 2.0 + 0.35) << name;
    }
}

} // namespace
} // namespace granshear::test
