// Velocity Verlet (integrate/VelocityVerlet, MODEL.md §3) on every engine: energy error of order
// dt² for smooth undamped motion, time reversibility, momentum conservation, the rigid top
// boundary at constant velocity or force, the energy budget work = dissipation + ΔE, and a
// head-on collision against the exact damped oscillator.

#include "Support.hpp"

#include "constraints/LinearProfile.hpp"
#include "core/StressBins.hpp"
#include "integrate/VelocityVerlet.hpp"
#include "protocols/Preparation.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <utility>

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
    const Request req{.energy = true, .contactCount = true};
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
    const Request req{.bulkVirial = true};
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

/// |work − dissipation − ΔE| after shearing for time T at time step dt, and the work.
std::pair<double, double> budgetResidual(double dt, TopDrive drive, double T) {
    State s = smallPacking().state;
    auto e = makeEngine("cells");
    e->prepare(s, Interaction{});
    VelocityVerlet vv(*e, dt, drive);
    vv.trackEnergy(true);
    const Request energy{.energy = true};
    vv.start(s, energy);
    auto total = [&](double u) {
        double k = 0.0;
        for (std::size_t i = 0; i < s.size(); ++i)
            if (s.role[i] == Role::Bulk) k += 0.5 * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
        return k + u;
    };
    const double e0 = total(vv.result().potentialEnergy);
    const long n = std::lround(T / dt);
    for (long k = 0; k < n; ++k) vv.step(s, k + 1 == n ? energy : Request{});
    Result r;
    e->evaluate(s, energy, r);
    const EnergyBudget& b = vv.energyBudget();
    return {std::abs(b.workByTop - b.dissipated - (total(r.potentialEnergy) - e0)), b.workByTop};
}

TEST(EnergyBudget, WorkEqualsDissipationPlusEnergyChangeToIntegratorAccuracy) {
    const TopDrive velocity{TopDrive::Mode::Velocity, 0.02, 0.0};
    const TopDrive force{TopDrive::Mode::Force, 0.0, 0.01};
    for (const TopDrive& d : {velocity, force}) {
        const auto [r1, w1] = budgetResidual(0.05, d, 50.0);
        const auto [r2, w2] = budgetResidual(0.025, d, 50.0);
        const auto [r3, w3] = budgetResidual(0.0125, d, 50.0);
        std::printf("residual/work: %.3e (dt 0.05), %.3e (0.025), %.3e (0.0125)\n", r1 / w1,
                    r2 / w2, r3 / w3);
        EXPECT_GT(w1, 0.0);
        EXPECT_LT(r1 / w1, 1e-2);
        EXPECT_LT(r3, r1); // shrinks with dt: the budget is exact up to the integrator's error
    }
}

TEST(VelocityVerletDeferred, AFinalKickLeftToTheNextStepChangesNoBit) {
    // The same run with each final half kick done at once and left to the next step's pass
    // (settled after some steps, as a run does before it looks): the same bits in the state, the
    // top's velocity, the forces and the energy budget; at each drive, with and without the
    // linear-profile constraint. memory() refuses while a kick is due.
    const TopDrive drives[] = {{TopDrive::Mode::Velocity, 0.05, 0.0},
                               {TopDrive::Mode::Force, 0.0, 0.02}};
    for (const TopDrive& drive : drives)
        for (const bool constrained : {false, true}) {
            const State s0 = randomState(400, 0.85, true, 1.5, 12, 0.05, drive.velocity);
            const StressBins bins(s0.box.Ly, 2.0);
            auto run = [&](bool defer, State& s) {
                auto e = makeEngine("cells");
                e->prepare(s, Interaction{1.0, 0.5});
                VelocityVerlet vv(*e, 0.05, drive);
                vv.trackEnergy(true);
                vv.deferFinalKick(defer);
                if (constrained)
                    vv.setConstraint(
                        [&](State& st, double u) { enforceLinearProfile(st, bins, u); });
                vv.start(s, Request{});
                for (int k = 1; k <= 60; ++k) {
                    vv.step(s, Request{});
                    if (defer && k == 7) {
                        EXPECT_THROW(vv.memory(), std::logic_error);
                    }
                    if (k % 9 == 0 || k == 31) vv.settle(s);
                }
                vv.settle(s);
                return vv.memory();
            };
            State a = s0, b = s0;
            const VelocityVerlet::Memory ma = run(false, a), mb = run(true, b);
            EXPECT_TRUE(sameBits(a.x, b.x) && sameBits(a.y, b.y));
            EXPECT_TRUE(sameBits(a.vx, b.vx) && sameBits(a.vy, b.vy));
            EXPECT_EQ(a.imageX, b.imageX);
            EXPECT_TRUE(sameBits(ma.result.fx, mb.result.fx));
            EXPECT_TRUE(sameBits(ma.topVelocity, mb.topVelocity));
            EXPECT_TRUE(sameBits(ma.budget.workByTop, mb.budget.workByTop));
            EXPECT_TRUE(sameBits(ma.budget.dissipated, mb.budget.dissipated));
            EXPECT_TRUE(sameBits(ma.budget.workByConstraint, mb.budget.workByConstraint));
            EXPECT_EQ(ma.steps, mb.steps);
            EXPECT_NE(a.imageX, s0.imageX); // some disks crossed the periodic edge
        }
}

/// The cell engine, noting what each evaluation was told of the motion before it and how far the
/// disks had in fact moved since the one before (from their unwrapped positions).
class MotionNoted final : public Engine {
public:
    std::string name() const override { return inner_->name(); }
    double minimumPeriod(double sigma) const override { return inner_->minimumPeriod(sigma); }
    void prepare(const State& s, const Interaction& i) override { inner_->prepare(s, i); }
    bool velocityDependent() const override { return inner_->velocityDependent(); }
    void evaluate(const State& s, const Request& request, Result& result) override {
        double moved = 0.0;
        for (std::size_t i = 0; i < s.size() && !last_.empty(); ++i)
            moved = std::max(moved, std::hypot(s.unwrappedX(i) - last_[2 * i],
                                               s.unwrappedY(i) - last_[2 * i + 1]));
        last_.clear();
        for (std::size_t i = 0; i < s.size(); ++i)
            last_.insert(last_.end(), {s.unwrappedX(i), s.unwrappedY(i)});
        told.push_back(request.movedAtMost);
        movedBy.push_back(moved);
        inner_->evaluate(s, request, result);
    }
    std::vector<double> told, movedBy;

private:
    std::unique_ptr<Engine> inner_ = makeEngine("cells");
    std::vector<double> last_;
};

TEST(VelocityVerletDrift, TellsTheEngineHowFarADiskMovedAtMost) {
    // Request::movedAtMost, from the drift's fastest disk: a bound on every disk's motion since
    // the last evaluation (the cell engine trusts it to skip the test of its list), and a close
    // one; not known (infinity) at the start. With the drift in its own pass (the constraint) and
    // fused with the kicks; a NaN speed gives a NaN bound, which no engine takes for small.
    for (const bool constrained : {false, true}) {
        State s = randomState(300, 0.85, true, 1.5, 5, 0.05, 0.04);
        const StressBins bins(s.box.Ly, 2.0);
        MotionNoted e;
        e.prepare(s, Interaction{1.0, 0.5});
        VelocityVerlet vv(e, 0.05, {TopDrive::Mode::Velocity, 0.04, 0.0});
        vv.deferFinalKick(true);
        if (constrained)
            vv.setConstraint([&](State& st, double u) { enforceLinearProfile(st, bins, u); });
        vv.start(s, Request{});
        for (int k = 0; k < 40; ++k) vv.step(s, Request{});
        ASSERT_EQ(e.told.size(), 41u);
        EXPECT_TRUE(std::isinf(e.told[0]));
        for (std::size_t k = 1; k < e.told.size(); ++k) {
            EXPECT_GT(e.movedBy[k], 0.0);
            EXPECT_LE(e.movedBy[k], e.told[k] * (1.0 + 1e-12) + 1e-13) << k;
            EXPECT_GE(e.movedBy[k], e.told[k] * (1.0 - 1e-9)) << k;
        }
        vv.settle(s);
        s.vy[7] = std::numeric_limits<double>::quiet_NaN();
        vv.step(s, Request{});
        EXPECT_TRUE(std::isnan(e.told.back()));
    }
}

TEST(VelocityVerletDrift, FoldsEveryDiskThatLeavesTheBoxAsWrapIntoBoxWould) {
    // The drift folds a chunk of 64 disks only when one of them left the box: disks crossing
    // each edge, by a fraction of the box and by several periods, in the first, a middle and the
    // last (short) chunk, against the drift done disk by disk with wrapAxis.
    for (const bool walled : {false, true}) {
        State s; // on a grid 3.4 apart: no contacts, so the first half kick leaves v alone
        s.box = Box{61.2, 61.2, !walled};
        for (std::size_t k = 0; k < 300; ++k)
            s.addDisk(1.7 + 3.4 * static_cast<double>(k % 18),
                      1.7 + 3.4 * static_cast<double>(k / 18), 1.0);
        for (std::size_t i = 0; i < s.size(); ++i) s.vx[i] = s.vy[i] = 1e-3;
        const double dt = 0.05;
        const std::vector<std::pair<std::size_t, double>> kicks = {
            {0, 2.5}, {63, -0.3}, {64, 7.25}, {130, -3.5}, {299, 0.9}};
        for (const auto& [i, periods] : kicks) {
            s.vx[i] = periods * s.box.Lx / dt;
            if (!walled) s.vy[i] = -periods * s.box.Ly / dt;
        }
        State want = s;
        for (std::size_t i = 0; i < want.size(); ++i) {
            want.x[i] += dt * want.vx[i];
            want.y[i] += dt * want.vy[i];
            wrapAxis(want.x[i], want.imageX[i], want.box.Lx);
            if (!walled) wrapAxis(want.y[i], want.imageY[i], want.box.Ly);
        }
        auto e = makeEngine("cells");
        e->prepare(s, Interaction{1.0, 0.0});
        VelocityVerlet vv(*e, dt);
        vv.start(s, Request{});
        vv.step(s, Request{});
        const std::size_t bytes = s.size() * sizeof(double);
        EXPECT_EQ(std::memcmp(s.x.data(), want.x.data(), bytes), 0);
        EXPECT_EQ(std::memcmp(s.y.data(), want.y.data(), bytes), 0);
        EXPECT_EQ(s.imageX, want.imageX);
        EXPECT_EQ(s.imageY, want.imageY);
        EXPECT_EQ(s.imageX[64], 7);
    }
}

} // namespace
} // namespace granshear::test
