// The pair law of MODEL.md §1 for isolated pairs, against the formulas written out here, on every
// engine: F = (ε/σ_ij)(1 − r/σ_ij) − b v_n along r̂_ij for r < σ_ij, nothing beyond.

#include "Support.hpp"
#include "registry/EngineRegistry.hpp"

#include <cmath>

namespace granshear::test {
namespace {

template <typename Kind>
class PairLaw : public ::testing::Test {
protected:
    std::unique_ptr<Engine> engine = Kind::make();

    /// Two disks of diameters d1, d2 on a line at angle theta, r apart, in a 10 × 10 periodic box.
    static State pair(double d1, double d2, double r, double theta = 0.3) {
        State s;
        s.box = Box{10.0, 10.0, true};
        s.addDisk(5.0 + 0.5 * r * std::cos(theta), 5.0 + 0.5 * r * std::sin(theta), d1);
        s.addDisk(5.0 - 0.5 * r * std::cos(theta), 5.0 - 0.5 * r * std::sin(theta), d2);
        return s;
    }
};
TYPED_TEST_SUITE(PairLaw, EngineKinds, EngineKindNames);

TYPED_TEST(PairLaw, SpringForceAndEnergyMatchTheFormulaForEverySizeCombination) {
    const Interaction in{2.5, 0.0};
    const double theta = 0.3;
    for (auto [d1, d2] : {std::pair{1.0, 1.0}, {1.0, 1.4}, {1.4, 1.0}, {1.4, 1.4}}) {
        const double sigma = 0.5 * (d1 + d2);
        for (double overlap : {1e-6, 0.01, 0.3, 0.9}) {
            const double r = sigma * (1.0 - overlap);
            const Result res = evaluateAll(*this->engine, this->pair(d1, d2, r, theta), in);
            const double f = in.epsilon / sigma * (1.0 - r / sigma);
            EXPECT_NEAR(res.fx[0], f * std::cos(theta), 1e-14);
            EXPECT_NEAR(res.fy[0], f * std::sin(theta), 1e-14);
            EXPECT_NEAR(res.fx[1], -res.fx[0], 1e-15);
            EXPECT_NEAR(res.fy[1], -res.fy[0], 1e-15);
            const double v = 0.5 * in.epsilon * std::pow(1.0 - r / sigma, 2);
            EXPECT_NEAR(res.potentialEnergy, v, 1e-14 * std::max(1.0, v));
            EXPECT_EQ(res.contactPairs, 1);
            // Virial of one pair: W_ab = r_a F_b with r along the line of centres.
            EXPECT_NEAR(res.virialAll.xx, r * f * std::cos(theta) * std::cos(theta), 1e-14);
            EXPECT_NEAR(res.virialAll.xy, r * f * std::cos(theta) * std::sin(theta), 1e-14);
        }
    }
}

TYPED_TEST(PairLaw, ForceIsMinusTheDerivativeOfTheEnergy) {
    const Interaction in{1.0, 0.0};
    const double h = 1e-6;
    for (double r : {0.3, 0.75, 1.0, 1.15}) {
        State s = this->pair(1.0, 1.4, r, 0.0);
        const double f = evaluateAll(*this->engine, s, in).fx[0];
        State plus = s, minus = s;
        plus.x[0] += h;
        minus.x[0] -= h;
        const double up = evaluateAll(*this->engine, plus, in).potentialEnergy;
        const double um = evaluateAll(*this->engine, minus, in).potentialEnergy;
        EXPECT_NEAR(f, -(up - um) / (2.0 * h), 1e-8) << "r = " << r;
    }
}

TYPED_TEST(PairLaw, NoForceAtOrBeyondContact) {
    // Small–small, σ_ij = 1: separations exactly 1, one ulp more, 1.5 and 4 (binary-exact).
    for (double x1 : {5.0, std::nextafter(5.0, 6.0), 5.5, 8.0}) {
        State s;
        s.box = Box{10.0, 10.0, true};
        s.addDisk(4.0, 5.0, 1.0);
        s.addDisk(x1, 5.0, 1.0);
        const Result res = evaluateAll(*this->engine, s);
        EXPECT_EQ(res.fx[0], 0.0) << "r = " << x1 - 4.0;
        EXPECT_EQ(res.fy[0], 0.0);
        EXPECT_EQ(res.potentialEnergy, 0.0);
        EXPECT_EQ(res.contactPairs, 0);
    }
}

TYPED_TEST(PairLaw, DampingOpposesTheNormalRelativeVelocity) {
    // Approaching along x at relative speed w: damping −b (v_i − v_j)·r̂ adds to the spring.
    const Interaction in{1.0, 0.5};
    State s = this->pair(1.0, 1.0, 0.9, 0.0);
    s.vx[0] = -0.2; // disk 0 sits at +x and moves towards disk 1
    s.vx[1] = 0.1;
    s.vy[0] = 0.7; // tangential motion feels nothing: the law has no friction
    const Result res = evaluateAll(*this->engine, s, in);
    const double vn = s.vx[0] - s.vx[1];
    const double spring = 1.0 * (1.0 - 0.9);
    EXPECT_NEAR(res.fx[0], spring - in.damping * vn, 1e-15);
    EXPECT_NEAR(res.fy[0], 0.0, 1e-15);
    EXPECT_NEAR(res.dampingPower, -in.damping * vn * vn, 1e-15);
}

TYPED_TEST(PairLaw, CoincidentDisksGetZeroForceButFullEnergy) {
    State s = this->pair(1.0, 1.4, 0.0);
    s.vx[0] = 0.3;
    const Result a = evaluateAll(*this->engine, s);
    const Result b = evaluateAll(*this->engine, s);
    for (int i = 0; i < 2; ++i) {
        EXPECT_EQ(a.fx[i], 0.0);
        EXPECT_EQ(a.fy[i], 0.0);
    }
    EXPECT_DOUBLE_EQ(a.potentialEnergy, 0.5); // V(0) = ε/2
    EXPECT_EQ(a.contactPairs, 1);
    EXPECT_EQ(a.potentialEnergy, b.potentialEnergy);
    // A hair apart the direction exists again and the force is the full ε/σ_ij.
    const Result c = evaluateAll(*this->engine, this->pair(1.0, 1.4, 1e-12, 0.0));
    EXPECT_NEAR(c.fx[0], 1.0 / 1.2, 1e-11);
}

TYPED_TEST(PairLaw, CoincidentDisksAddNothingToTheLargestPairForce) {
    // A coincident pair has no force, so the largest pair force is that of the other pair: two
    // small disks 0.9 apart, |F| = (ε/σ)(1 − r/σ) = 0.1. Alone, the coincident pair gives 0.
    State s = this->pair(1.0, 1.4, 0.0);
    s.vx[0] = 0.3;
    EXPECT_EQ(evaluateAll(*this->engine, s).maxPairForce, 0.0);
    s.addDisk(1.0, 1.0, 1.0);
    s.addDisk(1.9, 1.0, 1.0);
    const Result r = evaluateAll(*this->engine, s);
    EXPECT_EQ(r.contactPairs, 2);
    EXPECT_NEAR(r.maxPairForce, 1.0 * (1.0 - 0.9), 1e-15);
}

TYPED_TEST(PairLaw, PairsAcrossThePeriodicEdgeUseTheNearestImage) {
    State s;
    s.box = Box{6.0, 7.0, true};
    s.addDisk(0.1, 6.9, 1.0);
    s.addDisk(5.9, 0.2, 1.0); // nearest image at (-0.1, 7.2): separation (0.2, -0.3)
    const Result res = evaluateAll(*this->engine, s);
    const double r = std::hypot(0.2, 0.3);
    const double f = 1.0 - r;
    EXPECT_NEAR(res.fx[0], f * 0.2 / r, 1e-14);
    EXPECT_NEAR(res.fy[0], -f * 0.3 / r, 1e-14);
}

TYPED_TEST(PairLaw, BoundaryDisksIgnoreEachOtherAndFeelTheBulk) {
    State s;
    s.box = Box{10.0, 10.0, false};
    s.addDisk(5.0, 9.0, 1.0, 1.0, Role::Top);
    s.addDisk(5.9, 9.0, 1.0, 1.0, Role::Top);    // overlaps the other top disk: ignored
    s.addDisk(5.0, 8.2, 1.0, 1.0, Role::Bulk);   // pushed down by the top disk
    s.addDisk(5.0, 0.5, 1.0, 1.0, Role::Bottom); // and a bottom disk under a bulk one
    s.addDisk(5.0, 1.3, 1.0, 1.0, Role::Bulk);
    const Result res = evaluateAll(*this->engine, s);
    EXPECT_EQ(res.contactPairs, 2);
    EXPECT_NEAR(res.fy[2], -0.2, 1e-14);
    EXPECT_NEAR(res.topForceY, 0.2, 1e-14);     // the bulk pushes the top up
    EXPECT_NEAR(res.bottomForceY, -0.2, 1e-14); // and the bottom down
    // Bulk–boundary pairs count half in the bulk virial (MODEL.md §4).
    EXPECT_NEAR(res.virialBulk.yy, 0.5 * res.virialAll.yy, 1e-15);
}

TYPED_TEST(PairLaw, RefusesBadInputWithTheFieldAndItsRange) {
    auto expectRefused = [&](State s, Interaction in, const std::string& field) {
        try {
            this->engine->prepare(s, in);
            ADD_FAILURE() << "accepted bad " << field;
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
        }
    };
    const State ok = this->pair(1.0, 1.4, 1.0);
    State tiny = ok;
    // Below 2 σ_max, which neither engine's minimum image survives.
    tiny.box.Lx = 2.7;
    expectRefused(tiny, {}, "box.Lx");
    State badDiameter = ok;
    badDiameter.diameter[1] = -1.0;
    expectRefused(badDiameter, {}, "diameter");
    State nanBox = ok;
    nanBox.box.Ly = std::nan("");
    expectRefused(nanBox, {}, "box.Ly");
    expectRefused(ok, {0.0, 0.1}, "epsilon");
    expectRefused(ok, {1.0, -0.1}, "damping");
    State boundaryInPeriodic = ok;
    boundaryInPeriodic.role[0] = Role::Top;
    expectRefused(boundaryInPeriodic, {}, "walled");
}

} // namespace
} // namespace granshear::test
