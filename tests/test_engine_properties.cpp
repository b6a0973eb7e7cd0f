// Invariants of the force field on rapidcheck-generated states (N 2…300, φ 0.05…1.3, periodic
// and walled boxes, random velocities), each checked on every engine; the cell-list engine
// checked against the reference on the same states and along a trajectory; each engine's
// smallest box.

#include "Support.hpp"

#include "core/MinimumImage.hpp"
#include "core/Random.hpp"
#include "core/State.hpp"
#include "integrate/VelocityVerlet.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace granshear::test {
namespace {

/// 1e-12 of the largest pair force, the tolerance of the issue.
double forceTol(const Result& r) {
    return 1e-12 * std::max(r.maxPairForce, 1e-300);
}

/// Scale of a sum over pairs of r·F (energy, virial): largest pair force × σ_max × pairs.
double pairSumScale(const Result& r) {
    return std::max(r.maxPairForce, 1e-300) * 1.4 *
           static_cast<double>(std::max(1L, r.contactPairs));
}
/// Round-off tolerance for such sums.
double pairSumTol(const Result& r) {
    return 1e-12 * pairSumScale(r);
}
/// Finite differences with h = 1e-7 are good to about 1e-7 of that scale (round-off of U / h,
/// and pairs crossing contact within ±h); a wrong virial is off by order one.
double finiteDifferenceTol(const Result& r) {
    return 1e-6 * (pairSumScale(r) + 1e-3);
}

/// Moving coordinates of size L by a rigid motion changes them by up to an ulp of L, so a pair's
/// separation r by up to 2 ulps: its force by that times the stiffness ε/σ_min² = 1, and its
/// direction by that over r, which turns the force |F| ≤ max pair force by as much. A disk sums
/// up to 16 such contacts (φ ≤ 1.3, σ ratio 1.4). Without the 1/r term near-coincident pairs
/// failed it (rapidcheck seed 5094198661367076072 of the reflection test: 1.04e-12, allowed
/// 8.7e-13).
double rigidMotionTol(const Result& r, const State& s) {
    const double L = std::max(s.box.Lx, s.box.Ly);
    const Separation sep(s.box);
    double rMin = std::numeric_limits<double>::infinity(); // closest contact
    for (std::size_t i = 0; i < s.size(); ++i)
        for (std::size_t j = i + 1; j < s.size(); ++j) {
            const double d = std::hypot(sep.dx(s.x[i] - s.x[j]), sep.dy(s.y[i] - s.y[j]));
            if (d < 0.5 * (s.diameter[i] + s.diameter[j])) rMin = std::min(rMin, d);
        }
    const double perContact = 2.0 * (std::nextafter(L, 2 * L) - L) * (1.0 + r.maxPairForce / rMin);
    return forceTol(r) + 16.0 * perContact;
}

template <typename Kind>
class EngineProperties : public ::testing::Test {
protected:
    std::unique_ptr<Engine> engine = Kind::make();
};
TYPED_TEST_SUITE(EngineProperties, EngineKinds, EngineKindNames);

TYPED_TEST(EngineProperties, NetForceVanishesInPeriodicBoxes) {
    EXPECT_TRUE(rc::check([&] {
        State s = *genState();
        s.box.periodicY = true;
        std::fill(s.role.begin(), s.role.end(), Role::Bulk);
        const Result r = evaluateAll(*this->engine, s);
        const double sx = std::accumulate(r.fx.begin(), r.fx.end(), 0.0);
        const double sy = std::accumulate(r.fy.begin(), r.fy.end(), 0.0);
        const double tol = 1e-14 * static_cast<double>(s.size()) * r.maxPairForce;
        RC_ASSERT(std::abs(sx) <= tol);
        RC_ASSERT(std::abs(sy) <= tol);
    }));
}

TYPED_TEST(EngineProperties, PermutingDisksPermutesForces) {
    EXPECT_TRUE(rc::check([&] {
        const State s = *genState();
        std::vector<std::size_t> p(s.size());
        std::iota(p.begin(), p.end(), 0);
        Random rng(*rc::gen::arbitrary<std::uint64_t>());
        for (std::size_t k = p.size(); k > 1; --k) // Fisher–Yates
            std::swap(p[k - 1],
                      p[static_cast<std::size_t>(rng.uniform() * static_cast<double>(k))]);
        State t = s;
        for (std::size_t k = 0; k < s.size(); ++k) {
            t.x[k] = s.x[p[k]];
            t.y[k] = s.y[p[k]];
            t.vx[k] = s.vx[p[k]];
            t.vy[k] = s.vy[p[k]];
            t.diameter[k] = s.diameter[p[k]];
            t.role[k] = s.role[p[k]];
        }
        const Result a = evaluateAll(*this->engine, s);
        const Result b = evaluateAll(*this->engine, t);
        for (std::size_t k = 0; k < s.size(); ++k) {
            RC_ASSERT(std::abs(b.fx[k] - a.fx[p[k]]) <= forceTol(a));
            RC_ASSERT(std::abs(b.fy[k] - a.fy[p[k]]) <= forceTol(a));
        }
        RC_ASSERT(std::abs(a.potentialEnergy - b.potentialEnergy) <= pairSumTol(a));
        RC_ASSERT(a.contactPairs == b.contactPairs);
    }));
}

TYPED_TEST(EngineProperties, PeriodicTranslationChangesNothing) {
    EXPECT_TRUE(rc::check([&] {
        const State s = *genState();
        const double ax = *rc::gen::inRange(-1000, 1000) * s.box.Lx / 997.0;
        const double ay = s.box.periodicY ? *rc::gen::inRange(-1000, 1000) * s.box.Ly / 991.0 : 0.0;
        State t = s;
        for (std::size_t i = 0; i < s.size(); ++i) {
            t.x[i] += ax;
            t.y[i] += ay;
        }
        wrapIntoBox(t);
        const Result a = evaluateAll(*this->engine, s);
        const Result b = evaluateAll(*this->engine, t);
        RC_ASSERT(maxForceDifference(a, b) <= rigidMotionTol(a, s));
        RC_ASSERT(a.contactPairs == b.contactPairs);
    }));
}

TYPED_TEST(EngineProperties, ReflectionFlipsXForcesAndShearStress) {
    EXPECT_TRUE(rc::check([&] {
        const State s = *genState();
        State t = s;
        for (std::size_t i = 0; i < s.size(); ++i) {
            t.x[i] = s.box.Lx - s.x[i];
            t.vx[i] = -s.vx[i];
        }
        wrapIntoBox(t);
        const Result a = evaluateAll(*this->engine, s);
        const Result b = evaluateAll(*this->engine, t);
        const double tol = rigidMotionTol(a, s);
        for (std::size_t i = 0; i < s.size(); ++i) {
            RC_ASSERT(std::abs(b.fx[i] + a.fx[i]) <= tol);
            RC_ASSERT(std::abs(b.fy[i] - a.fy[i]) <= tol);
        }
        const double wTol = tol * 1.4 * static_cast<double>(std::max(1L, a.contactPairs));
        RC_ASSERT(std::abs(b.virialAll.xy + a.virialAll.xy) <= wTol);
        RC_ASSERT(std::abs(b.virialAll.yx + a.virialAll.yx) <= wTol);
        RC_ASSERT(std::abs(b.virialAll.xx - a.virialAll.xx) <= wTol);
        RC_ASSERT(std::abs(b.topForceX + a.topForceX) <= wTol);
    }));
}

TYPED_TEST(EngineProperties, QuarterTurnOfASquarePeriodicBoxRotatesForcesAndVirial) {
    EXPECT_TRUE(rc::check([&] {
        const int n = *rc::gen::inRange(2, 301);
        const double phi = *rc::gen::inRange(50, 1301) / 1000.0;
        const State s = randomState(static_cast<std::size_t>(n), phi, false, 1.0,
                                    *rc::gen::arbitrary<std::uint64_t>());
        RC_PRE(s.box.Lx == s.box.Ly);
        // R(90°): (x, y) → (−y, x), folded back into [0, L).
        State t = s;
        for (std::size_t i = 0; i < s.size(); ++i) {
            t.x[i] = s.box.Lx - s.y[i];
            t.y[i] = s.x[i];
            t.vx[i] = -s.vy[i];
            t.vy[i] = s.vx[i];
        }
        wrapIntoBox(t);
        const Result a = evaluateAll(*this->engine, s);
        const Result b = evaluateAll(*this->engine, t);
        const double tol = rigidMotionTol(a, s);
        for (std::size_t i = 0; i < s.size(); ++i) {
            RC_ASSERT(std::abs(b.fx[i] + a.fy[i]) <= tol);
            RC_ASSERT(std::abs(b.fy[i] - a.fx[i]) <= tol);
        }
        const double wTol = tol * 1.4 * static_cast<double>(std::max(1L, a.contactPairs));
        RC_ASSERT(std::abs(b.virialAll.xx - a.virialAll.yy) <= wTol);
        RC_ASSERT(std::abs(b.virialAll.yy - a.virialAll.xx) <= wTol);
        RC_ASSERT(std::abs(b.virialAll.xy + a.virialAll.yx) <= wTol);
    }));
}

TYPED_TEST(EngineProperties, UniformVelocityChangesNoForce) {
    EXPECT_TRUE(rc::check([&] {
        const State s = *genState();
        State t = s;
        for (std::size_t i = 0; i < s.size(); ++i) {
            t.vx[i] += 0.25;
            t.vy[i] -= 0.125;
        }
        const Result a = evaluateAll(*this->engine, s);
        const Result b = evaluateAll(*this->engine, t);
        RC_ASSERT(maxForceDifference(a, b) <= forceTol(a) + 1e-15);
    }));
}

TYPED_TEST(EngineProperties, DampingOnlyDissipatesAndStressIsSymmetric) {
    EXPECT_TRUE(rc::check([&] {
        const State s = *genState();
        const Result r = evaluateAll(*this->engine, s);
        RC_ASSERT(r.dampingPower <= 0.0);
        RC_ASSERT(std::abs(r.virialAll.xy - r.virialAll.yx) <= pairSumTol(r));
        RC_ASSERT(std::abs(r.virialBulk.xy - r.virialBulk.yx) <= pairSumTol(r));
    }));
}

TYPED_TEST(EngineProperties, WallForcesAreTheForcesOnTheBoundaryDisks) {
    EXPECT_TRUE(rc::check([&] {
        const State s = randomState(*rc::gen::inRange(2, 301), *rc::gen::inRange(300, 1301) / 1e3,
                                    true, 1.0, *rc::gen::arbitrary<std::uint64_t>());
        const Result r = evaluateAll(*this->engine, s);
        double top = 0.0, bottom = 0.0;
        for (std::size_t i = 0; i < s.size(); ++i) {
            if (s.role[i] == Role::Top) top += r.fx[i];
            if (s.role[i] == Role::Bottom) bottom += r.fx[i];
        }
        const double tol = 1e-14 * static_cast<double>(s.size()) * r.maxPairForce;
        RC_ASSERT(std::abs(r.topForceX - top) <= tol);
        RC_ASSERT(std::abs(r.bottomForceX - bottom) <= tol);
    }));
}

/// The same state at rest: its forces and virial are the static (conservative) ones.
State atRest(State s) {
    std::fill(s.vx.begin(), s.vx.end(), 0.0);
    std::fill(s.vy.begin(), s.vy.end(), 0.0);
    return s;
}
double energyOf(Engine& e, const State& s) {
    return evaluateAll(e, atRest(s)).potentialEnergy;
}

TYPED_TEST(EngineProperties, ShearVirialIsTheStrainDerivativeOfTheEnergy) {
    // Affine shear x → x + γ y of a walled box (x stays periodic): dU/dγ = −W_yx, i.e. the
    // static shear stress −W_xy/V = (1/V) dU/dγ.
    EXPECT_TRUE(rc::check([&] {
        const State s =
            randomState(*rc::gen::inRange(2, 301), *rc::gen::inRange(50, 1301) / 1e3, true,
                        *rc::gen::inRange(50, 201) / 100.0, *rc::gen::arbitrary<std::uint64_t>());
        const double h = 1e-7;
        auto sheared = [&](double g) {
            State t = s;
            for (std::size_t i = 0; i < s.size(); ++i) t.x[i] += g * s.y[i];
            wrapIntoBox(t);
            return energyOf(*this->engine, t);
        };
        const double dUdg = (sheared(h) - sheared(-h)) / (2.0 * h);
        const Result r = evaluateAll(*this->engine, atRest(s));
        RC_ASSERT(std::abs(dUdg + r.virialAll.yx) <= finiteDifferenceTol(r));
    }));
}

TYPED_TEST(EngineProperties, PressureIsMinusTheVolumeDerivativeOfTheEnergy) {
    // Isotropic dilation by λ: V = λ² V0 and P = (W_xx + W_yy)/(2V) = −dU/dV at λ = 1.
    EXPECT_TRUE(rc::check([&] {
        const State s = *genState();
        const double h = 1e-7;
        auto dilated = [&](double lambda) {
            State t = s;
            t.box.Lx *= lambda;
            t.box.Ly *= lambda;
            for (std::size_t i = 0; i < s.size(); ++i) {
                t.x[i] *= lambda;
                t.y[i] *= lambda;
            }
            wrapIntoBox(t);
            return energyOf(*this->engine, t);
        };
        const double V = s.box.Lx * s.box.Ly;
        const double dUdV = (dilated(1.0 + h) - dilated(1.0 - h)) / (4.0 * h * V);
        const Result r = evaluateAll(*this->engine, atRest(s));
        const double P = (r.virialAll.xx + r.virialAll.yy) / (2.0 * V);
        RC_ASSERT(std::abs(P + dUdV) <= finiteDifferenceTol(r) / V);
    }));
}

/// One Request flag and the Result fields it owns: whether they read zero (vectors empty), and
/// whether they agree with the reference engine's, everything requested, at the tolerances of
/// CellsAgainstReference below.
struct Flag {
    bool Request::*member;
    bool (*unset)(const Result&);
    bool (*agrees)(const Result& r, const Result& reference);
};
bool tensorsAgree(const Tensor2& a, const Tensor2& b, double tol) {
    return std::abs(a.xx - b.xx) <= tol && std::abs(a.xy - b.xy) <= tol &&
           std::abs(a.yx - b.yx) <= tol && std::abs(a.yy - b.yy) <= tol;
}
bool isZero(const Tensor2& t) {
    return t.xx == 0.0 && t.xy == 0.0 && t.yx == 0.0 && t.yy == 0.0;
}
const Flag kEnergy{&Request::energy, [](const Result& r) { return r.potentialEnergy == 0.0; },
                   [](const Result& r, const Result& a) {
                       return std::abs(r.potentialEnergy - a.potentialEnergy) <= pairSumTol(a);
                   }};
const Flag kVirial{&Request::virial,
                   [](const Result& r) { return isZero(r.virialAll) && r.maxPairForce == 0.0; },
                   [](const Result& r, const Result& a) {
                       return tensorsAgree(r.virialAll, a.virialAll, pairSumTol(a)) &&
                              std::abs(r.maxPairForce - a.maxPairForce) <= forceTol(a);
                   }};
const Flag kBulkVirial{&Request::bulkVirial,
                       [](const Result& r) {
                           return isZero(r.virialBulk) && r.topForceX == 0.0 &&
                                  r.topForceY == 0.0 && r.bottomForceX == 0.0 &&
                                  r.bottomForceY == 0.0;
                       },
                       [](const Result& r, const Result& a) {
                           const double tol = pairSumTol(a);
                           return tensorsAgree(r.virialBulk, a.virialBulk, tol) &&
                                  std::abs(r.topForceX - a.topForceX) <= tol &&
                                  std::abs(r.topForceY - a.topForceY) <= tol &&
                                  std::abs(r.bottomForceX - a.bottomForceX) <= tol &&
                                  std::abs(r.bottomForceY - a.bottomForceY) <= tol;
                       }};
const Flag kDissipation{&Request::dissipation,
                        [](const Result& r) { return r.dampingPower == 0.0; },
                        [](const Result& r, const Result& a) {
                            return std::abs(r.dampingPower - a.dampingPower) <= pairSumTol(a);
                        }};
const Flag kContacts{&Request::contacts, [](const Result& r) { return r.contacts.empty(); },
                     [](const Result& r, const Result& a) { return r.contacts == a.contacts; }};
const Flag kContactCount{
    &Request::contactCount, [](const Result& r) { return r.contactPairs == 0; },
    [](const Result& r, const Result& a) { return r.contactPairs == a.contactPairs; }};
const Flag kDiskVirial{&Request::diskVirial, [](const Result& r) { return r.diskVirialXY.empty(); },
                       [](const Result& r, const Result& a) {
                           if (r.diskVirialXY.size() != a.diskVirialXY.size()) return false;
                           for (std::size_t i = 0; i < a.diskVirialXY.size(); ++i)
                               if (std::abs(r.diskVirialXY[i] - a.diskVirialXY[i]) > pairSumTol(a))
                                   return false;
                           return true;
                       }};
const Flag kContactList{
    &Request::contactList, [](const Result& r) { return r.contactList.empty(); },
    [](const Result& r, const Result& a) { return r.contactList == a.contactList; }};
const Flag* const kFlags[] = {&kEnergy,   &kVirial,       &kBulkVirial, &kDissipation,
                              &kContacts, &kContactCount, &kDiskVirial, &kContactList};

/// On generated states, with whatever an earlier evaluation left in the result: the flag alone
/// fills its fields as the reference engine does and leaves every other field zero; every flag
/// but this one leaves its fields zero and fills the others; so does a shear run's sample (the
/// cell engine's Tally::Sample). The forces are the same to the last bit whatever is requested
/// (sampling never changes a trajectory).
void checkFlag(Engine& engine, const Flag& flag) {
    auto reference = makeEngine("reference");
    EXPECT_TRUE(rc::check([&] {
        const State s = *genState();
        const Interaction in{*rc::gen::inRange(1, 100) / 10.0, *rc::gen::inRange(0, 200) / 100.0};
        const Result truth = evaluateAll(*reference, s, in);
        const Result everything = evaluateAll(engine, s, in);
        Request alone, others = Request::all();
        alone.*flag.member = true;
        others.*flag.member = false;
        const Request sample{
            .energy = true, .bulkVirial = true, .contactCount = true, .diskVirial = true};
        for (const Request& request : {alone, others, sample}) {
            Result r = everything; // stale values that must not survive
            engine.evaluate(s, request, r);
            RC_ASSERT(r.fx == everything.fx);
            RC_ASSERT(r.fy == everything.fy);
            for (const Flag* f : kFlags) {
                const bool ok = request.*f->member ? f->agrees(r, truth) : f->unset(r);
                RC_ASSERT(ok);
            }
        }
    }));
}

TYPED_TEST(EngineProperties, EnergyIsComputedOnlyWhenRequested) {
    checkFlag(*this->engine, kEnergy);
}
TYPED_TEST(EngineProperties, VirialAndLargestPairForceOnlyWhenRequested) {
    checkFlag(*this->engine, kVirial);
}
TYPED_TEST(EngineProperties, BulkVirialAndWallForcesOnlyWhenRequested) {
    checkFlag(*this->engine, kBulkVirial);
}
TYPED_TEST(EngineProperties, DampingPowerIsComputedOnlyWhenRequested) {
    checkFlag(*this->engine, kDissipation);
}
TYPED_TEST(EngineProperties, ContactsAreCountedOnlyWhenRequested) {
    checkFlag(*this->engine, kContacts);
}
TYPED_TEST(EngineProperties, ContactPairsAreCountedOnlyWhenRequested) {
    checkFlag(*this->engine, kContactCount);
}
TYPED_TEST(EngineProperties, DiskVirialIsComputedOnlyWhenRequested) {
    checkFlag(*this->engine, kDiskVirial);
}
TYPED_TEST(EngineProperties, ContactListIsListedOnlyWhenRequested) {
    checkFlag(*this->engine, kContactList);
}

TEST(CellsAgainstReference, EveryTallyAgreesOnGeneratedStates) {
    auto reference = makeEngine("reference");
    auto cells = makeEngine("cells");
    EXPECT_TRUE(rc::check([&] {
        const State s = *genState();
        const Interaction in{*rc::gen::inRange(1, 100) / 10.0, *rc::gen::inRange(0, 200) / 100.0};
        const Result a = evaluateAll(*reference, s, in);
        const Result b = evaluateAll(*cells, s, in);
        const double tol = forceTol(a);
        const double sumTol = pairSumTol(a);
        RC_ASSERT(maxForceDifference(a, b) <= tol);
        RC_ASSERT(a.contactPairs == b.contactPairs);
        RC_ASSERT(a.contacts == b.contacts);
        RC_ASSERT(a.contactList == b.contactList);
        RC_ASSERT(std::abs(a.potentialEnergy - b.potentialEnergy) <= sumTol);
        RC_ASSERT(std::abs(a.dampingPower - b.dampingPower) <= sumTol);
        RC_ASSERT(std::abs(a.maxPairForce - b.maxPairForce) <= tol);
        for (auto [wa, wb] : {std::pair{a.virialAll, b.virialAll}, {a.virialBulk, b.virialBulk}}) {
            RC_ASSERT(std::abs(wa.xx - wb.xx) <= sumTol);
            RC_ASSERT(std::abs(wa.xy - wb.xy) <= sumTol);
            RC_ASSERT(std::abs(wa.yx - wb.yx) <= sumTol);
            RC_ASSERT(std::abs(wa.yy - wb.yy) <= sumTol);
        }
        for (std::size_t i = 0; i < s.size(); ++i)
            RC_ASSERT(std::abs(a.diskVirialXY[i] - b.diskVirialXY[i]) <= sumTol);
        RC_ASSERT(std::abs(a.topForceX - b.topForceX) <= sumTol);
        RC_ASSERT(std::abs(a.topForceY - b.topForceY) <= sumTol);
        RC_ASSERT(std::abs(a.bottomForceX - b.bottomForceX) <= sumTol);
        RC_ASSERT(std::abs(a.bottomForceY - b.bottomForceY) <= sumTol);
    }));
}

TEST(CellsAgainstReference, AgreesAfterDisksMoveAndCrossTheEdges) {
    // The list is reused while disks drift (less than skin/2) and cross the periodic edges,
    // then rebuilt once they have moved further; forces must match the reference throughout.
    auto reference = makeEngine("reference");
    auto cells = makeEngine("cells");
    State s = randomState(200, 0.9, false, 1.3, 7);
    cells->prepare(s, {});
    reference->prepare(s, {});
    Result a, b;
    for (int k = 0; k < 40; ++k) {
        for (std::size_t i = 0; i < s.size(); ++i) {
            s.x[i] += 0.02 * s.vx[i] / 0.1;
            s.y[i] -= 0.03 * s.vy[i] / 0.1;
        }
        wrapIntoBox(s);
        reference->evaluate(s, Request::all(), a);
        cells->evaluate(s, Request::all(), b);
        ASSERT_LE(maxForceDifference(a, b), forceTol(a)) << "move " << k;
        ASSERT_EQ(a.contactPairs, b.contactPairs);
    }
    EXPECT_GT(cells->rebuildCount(), 3);
    EXPECT_LT(cells->rebuildCount(), 40);
}

TYPED_TEST(EngineProperties, TwoDisksInteractThroughTheNearestOfTheNineImages) {
    // Each engine's own minimum image (the reference writes its own) against the brute force:
    // the pair's energy is ε/2 (1 − r/σ)² at the nearest image's r, and zero beyond contact.
    EXPECT_TRUE(rc::check([&] {
        State s;
        s.box = Box{uniform(3.4, 6.0), uniform(3.4, 6.0), *rc::gen::arbitrary<bool>()};
        s.addDisk(uniform(0.0, s.box.Lx), uniform(0.0, s.box.Ly), 1.0);
        s.addDisk(uniform(0.0, s.box.Lx), uniform(0.0, s.box.Ly), 1.4);
        const double r = nearestOfTheImages(s.x[0] - s.x[1], s.y[0] - s.y[1], s.box);
        const double sigma = 1.2, overlap = std::max(0.0, 1.0 - r / sigma);
        const Result res = evaluateAll(*this->engine, s);
        const double expected = 0.5 * overlap * overlap; // ε = 1
        RC_ASSERT(std::abs(res.potentialEnergy - expected) <= 1e-14 + 1e-12 * expected);
        RC_ASSERT(res.contactPairs == (r < sigma ? 1 : 0));
    }));
}

TEST(CellsEngine, RefusesBoxesShorterThanTwiceCutoffPlusSkin) {
    // 2 × (1.4 + 0.3) = 3.4: the cell engine needs it, the reference only 2 × 1.4 = 2.8.
    State s;
    s.box = Box{3.3, 10.0, true};
    s.addDisk(1.0, 1.0, 1.4);
    s.addDisk(2.0, 1.0, 1.4);
    EXPECT_THROW(makeEngine("cells")->prepare(s, {}), std::invalid_argument);
    EXPECT_NO_THROW(makeEngine("reference")->prepare(s, {}));
    s.box.Lx = 3.4;
    EXPECT_NO_THROW(makeEngine("cells")->prepare(s, {}));
    EXPECT_THROW(makeEngine("no-such-engine"), std::invalid_argument);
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

TEST(CellsEngine, ABoxTooSmallForItNamesTheWidestDisk) {
    // Within half the box but not within its skin: the engine's refusal names the disk.
    State s = randomState(10, 0.5, false, 1.0, 1);
    s.diameter[3] = 0.49 * std::min(s.box.Lx, s.box.Ly);
    try {
        makeEngine("cells")->prepare(s, Interaction{});
        ADD_FAILURE() << "accepted a disk of diameter " << s.diameter[3];
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("the widest disk is atom id " +
                                             std::to_string(s.id[3]) + ", diameter "),
                  std::string::npos)
            << e.what();
    }
    // A diameter of 1e308 overflows the bound: it said "periodic lengths must be >= inf".
    s.diameter[3] = 1e308;
    try {
        makeEngine("cells")->prepare(s, Interaction{});
        ADD_FAILURE() << "accepted a disk of diameter 1e308";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(">= a length beyond any double"), std::string::npos)
            << e.what();
        EXPECT_EQ(std::string(e.what()).find("inf"), std::string::npos) << e.what();
    }
}

} // namespace
} // namespace granshear::test
