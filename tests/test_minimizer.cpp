// The minimisers (quench/Minimizer, MODEL.md §2) on every engine: CG, L-BFGS and FIRE reach the
// tolerance without raising the energy, find a jammed minimum again after a small kick, never
// read a divergence as converged, and the same seed gives the same packing bit for bit.

#include "Support.hpp"

#include "core/MinimumImage.hpp"
#include "core/Random.hpp"
#include "observe/PackingDiagnostics.hpp"
#include "quench/Minimizer.hpp"
#include "quench/Placement.hpp"

namespace granshear::test {
namespace {

template <typename Kind>
class Quench : public ::testing::Test {
protected:
    std::unique_ptr<Engine> engine = Kind::make();

    State placed(std::size_t n, double phi, std::uint64_t seed) {
        const double L = squareSideFor(n, phi, 1.4);
        State s = randomPlacement(n, Box{L, L, true}, seed);
        engine->prepare(s, Interaction{});
        return s;
    }
};
TYPED_TEST_SUITE(Quench, EngineKinds, EngineKindNames);

TYPED_TEST(Quench, ConjugateGradientNeverRaisesTheEnergyAndReachesTheTolerance) {
    State s = this->placed(128, 0.9, 11);
    const MinimizeReport rep = minimizeConjugateGradient(*this->engine, s);
    ASSERT_TRUE(rep.converged);
    EXPECT_LT(rep.maxForce, 1e-12);
    EXPECT_GT(rep.iterations, 10);
    for (std::size_t k = 1; k < rep.energies.size(); ++k)
        ASSERT_LE(rep.energies[k], rep.energies[k - 1] * (1.0 + 1e-12)) << "step " << k;
    // An independent look at the result: max force and energy from a fresh evaluation.
    const PackingDiagnostics d = diagnosePacking(*this->engine, s);
    EXPECT_LT(d.maxForce, 1e-12);
    EXPECT_NEAR(d.energy, rep.energy, 1e-13 * rep.energy); // folding into the box rounds
    EXPECT_FALSE(d.unjammed);
    EXPECT_GT(d.pressure, 0.0);
    EXPECT_GT(d.contactNumber, 3.0);
}

TYPED_TEST(Quench, TheSameSeedGivesTheSamePackingBitForBit) {
    State a = this->placed(200, 0.85, 5);
    State b = this->placed(200, 0.85, 5);
    minimizeConjugateGradient(*this->engine, a);
    minimizeConjugateGradient(*this->engine, b);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    State c = this->placed(200, 0.85, 6);
    EXPECT_NE(a.x, c.x);
}

TYPED_TEST(Quench, LbfgsNeverRaisesTheEnergyAndReachesTheTolerance) {
    State s = this->placed(128, 0.9, 11);
    const MinimizeReport rep = minimizeLbfgs(*this->engine, s);
    ASSERT_TRUE(rep.converged);
    EXPECT_LT(rep.maxForce, 1e-12);
    EXPECT_EQ(rep.method, "l-bfgs");
    for (std::size_t k = 1; k < rep.energies.size(); ++k)
        ASSERT_LE(rep.energies[k], rep.energies[k - 1] * (1.0 + 1e-12)) << "step " << k;
    const PackingDiagnostics d = diagnosePacking(*this->engine, s);
    EXPECT_LT(d.maxForce, 1e-12);
    EXPECT_FALSE(d.unjammed);
    // A quasi-Newton direction needs about one force evaluation per iteration (CG needs more).
    EXPECT_LT(static_cast<double>(rep.forceEvaluations), 1.5 * static_cast<double>(rep.iterations));
}

TYPED_TEST(Quench, FireReachesTheTolerance) {
    State s = this->placed(64, 0.9, 2);
    const MinimizeReport rep = minimizeFire(*this->engine, s);
    EXPECT_TRUE(rep.converged);
    EXPECT_LT(rep.maxForce, 1e-12);
}

TYPED_TEST(Quench, FireStepsInTheStiffContactsTimeUnit) {
    // ε = 1e8: the stable step is ~6e-5 τ, below FIRE's smallest step in τ. In the time unit
    // √(m σ²/ε) (and a tolerance scaled with the forces) it quenches as the ε = 1 packing does.
    State soft = this->placed(64, 0.9, 2), stiff = soft;
    Interaction hard;
    hard.epsilon = 1e8;
    this->engine->prepare(stiff, hard);
    MinimizeOptions o;
    o.forceTolerance = 1e-12 * hard.epsilon;
    o.timeUnit = 1e-4;
    const MinimizeReport rep = minimizeFire(*this->engine, stiff, o);
    EXPECT_TRUE(rep.converged && rep.finite);
    this->engine->prepare(soft, Interaction{});
    minimizeFire(*this->engine, soft);
    for (std::size_t i = 0; i < soft.size(); ++i)
        ASSERT_NEAR(stiff.x[i], soft.x[i], 1e-6) << "disk " << i;
}

TYPED_TEST(Quench, ADivergenceIsNeverReadAsConverged) {
    // Forces that overflow (ε = 1e308) used to pass max_i |F_i| < tolerance: std::max drops
    // the NaN their squares make. Now the quench ends at once, neither finite nor converged; a
    // NaN position (no forces on it) is caught at the end.
    State s = this->placed(64, 0.9, 2);
    Interaction overflowing;
    overflowing.epsilon = 1e308;
    State lost = s;
    lost.x[5] = std::nan("");
    this->engine->prepare(lost, Interaction{});
    for (auto* minimize : {&minimizeConjugateGradient, &minimizeLbfgs, &minimizeFire}) {
        State t = s;
        this->engine->prepare(t, overflowing);
        const MinimizeReport rep = (*minimize)(*this->engine, t, MinimizeOptions{});
        EXPECT_FALSE(rep.finite || rep.converged) << rep.method;
        EXPECT_LT(rep.iterations, 3) << rep.method << ": a NaN must end the quench at once";
        this->engine->prepare(lost, Interaction{});
        State u = lost;
        const MinimizeReport at = (*minimize)(*this->engine, u, MinimizeOptions{});
        EXPECT_FALSE(at.finite || at.converged) << at.method;
    }
}

TYPED_TEST(Quench, EveryMinimiserReturnsToAJammedMinimumAfterASmallKick) {
    State minimum = this->placed(64, 0.95, 4);
    ASSERT_TRUE(minimizeConjugateGradient(*this->engine, minimum).converged);
    const PackingDiagnostics d = diagnosePacking(*this->engine, minimum);
    ASSERT_FALSE(d.unjammed);
    Result contacts;
    this->engine->evaluate(minimum, Request{.contacts = true}, contacts);

    for (auto minimise : {minimizeConjugateGradient, minimizeLbfgs, minimizeFire}) {
        State s = minimum;
        Random rng(99);
        for (std::size_t i = 0; i < s.size(); ++i) {
            s.x[i] += 1e-3 * (2.0 * rng.uniform() - 1.0);
            s.y[i] += 1e-3 * (2.0 * rng.uniform() - 1.0);
        }
        wrapIntoBox(s);
        const MinimizeReport rep = minimise(*this->engine, s, MinimizeOptions{});
        ASSERT_TRUE(rep.converged) << rep.method;
        // Compare non-rattlers after removing the mean translation (a zero mode of the box).
        const double L = s.box.Lx;
        double mx = 0.0, my = 0.0;
        int backbone = 0;
        std::vector<double> dx(s.size()), dy(s.size());
        for (std::size_t i = 0; i < s.size(); ++i) {
            dx[i] = nearestImage(s.x[i] - minimum.x[i], L, 1.0 / L);
            dy[i] = nearestImage(s.y[i] - minimum.y[i], L, 1.0 / L);
            if (contacts.contacts[i] < 3) continue;
            mx += dx[i];
            my += dy[i];
            ++backbone;
        }
        mx /= backbone;
        my /= backbone;
        double worst = 0.0;
        for (std::size_t i = 0; i < s.size(); ++i)
            if (contacts.contacts[i] >= 3)
                worst = std::max({worst, std::abs(dx[i] - mx), std::abs(dy[i] - my)});
        EXPECT_LT(worst, 1e-8) << rep.method << ": " << backbone << " non-rattlers";
        EXPECT_NEAR(rep.energy, d.energy, 1e-12 * d.energy) << rep.method;
    }
}

TYPED_TEST(Quench, BoundaryDisksStayPut) {
    State s = randomState(120, 0.9, true, 1.0, 8, 0.0);
    this->engine->prepare(s, Interaction{});
    const State before = s;
    ASSERT_TRUE(minimizeConjugateGradient(*this->engine, s).converged);
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Bulk) continue;
        EXPECT_EQ(s.x[i], before.x[i]);
        EXPECT_EQ(s.y[i], before.y[i]);
    }
}

} // namespace
} // namespace granshear::test
