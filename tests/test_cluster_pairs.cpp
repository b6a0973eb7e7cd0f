// The cluster-pair kernel (clusters/ClusterPairs.hpp) on every Highway target this CPU supports,
// the scalar fallback among them: forces agree with the reference engine at the typed engine tests'
// tolerance, periodic and walled, damped or not, N a multiple of the cluster size or not; and one
// target gives the same bits every time.

// The same set of targets as the kernel's translation unit compiles.
#define HWY_COMPILE_ALL_ATTAINABLE
#include <hwy/highway.h>

#include "Support.hpp"

#include "cells/SpatialOrder.hpp"
#include "clusters/ClusterPairs.hpp"

#include <cstring>
#include <iostream>

namespace granshear::test {
namespace {

using clusters::ClusterPairs;

constexpr double kSkin = 0.3;

/// Runs `body` once per compiled target the CPU supports, with Highway's dispatch held on it;
/// prints the compiled targets it lacks as skipped.
template <typename Body>
void onEveryTarget(Body body) {
    hwy::SetSupportedTargetsForTest(0); // the CPU's own targets, whatever a failed test left
    // Back to the CPU's own choice however the body ends.
    struct Release {
        ~Release() { hwy::SetSupportedTargetsForTest(0); }
    } release;
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
    for (std::int64_t t = HWY_TARGETS; t != 0; t &= t - 1) {
        const std::int64_t one = t & -t;
        if (std::find(targets.begin(), targets.end(), one) == targets.end())
            std::cout << "[ SKIPPED  ] target " << hwy::TargetName(one)
                      << ": compiled, not supported by this CPU\n";
    }
    ASSERT_FALSE(targets.empty());
    for (std::int64_t t : targets) {
        hwy::SetSupportedTargetsForTest(t);
        SCOPED_TRACE(std::string("target ") + hwy::TargetName(t));
        ASSERT_STREQ(ClusterPairs::target(), hwy::TargetName(t));
        std::cout << "[ TARGET   ] " << hwy::TargetName(t) << '\n';
        body();
    }
}

struct Forces {
    std::vector<double> fx, fy;
};

Forces clusterForces(const State& s, const Interaction& in) {
    ClusterPairs pairs;
    pairs.build(s, kSkin);
    Forces f;
    pairs.forces(s, cells::SpringDashpot{in.epsilon, in.damping}, f.fx, f.fy);
    return f;
}

/// The reference engine's forces and the cluster kernel's agree within forceTol of
/// test_engine_properties (1e-12 of the largest pair force).
void expectAgreement(const State& s, const Interaction& in) {
    auto reference = makeEngine("reference");
    const Result want = evaluateAll(*reference, s, in);
    const Forces got = clusterForces(s, in);
    ASSERT_EQ(got.fx.size(), s.size());
    ASSERT_EQ(got.fy.size(), s.size());
    const double tol = 1e-12 * std::max(want.maxPairForce, 1e-300) + 1e-15;
    for (std::size_t i = 0; i < s.size(); ++i) {
        ASSERT_NEAR(got.fx[i], want.fx[i], tol) << "disk " << i << " of " << s.size();
        ASSERT_NEAR(got.fy[i], want.fy[i], tol) << "disk " << i << " of " << s.size();
    }
}

/// The states of the comparison: random order (clusters spanning the box, one bin) and the cell
/// engine's spatial order (compact clusters, many bins).
std::vector<State> statesOf(std::size_t n, bool walled, std::uint64_t seed) {
    State random = randomState(n, 0.9, walled, walled ? 2.0 : 1.0, seed);
    State sorted =
        permuted(random, cells::cellOrder(random, largestContactDistance(random) + kSkin));
    return {random, sorted};
}

TEST(ClusterPairs, ForcesAgreeWithTheReferenceOnEveryTarget) {
    onEveryTarget([] {
        for (bool walled : {false, true})
            for (double b : {0.0, 0.0375})
                for (std::size_t n : {2, 3, 4, 5, 7, 8, 61, 400, 1203}) {
                    SCOPED_TRACE((walled ? "walled, N = " : "periodic, N = ") + std::to_string(n) +
                                 ", b = " + std::to_string(b));
                    for (const State& s : statesOf(n, walled, 100 + n))
                        expectAgreement(s, Interaction{1.0, b});
                }
    });
}

TEST(ClusterPairs, PositionsOutsideTheBoxGiveTheirImagesForces) {
    // Engines take any positions along periodic axes (State.hpp): a period added to some.
    onEveryTarget([] {
        for (bool walled : {false, true}) {
            State s = statesOf(300, walled, 7)[1];
            for (std::size_t i = 0; i < s.size(); i += 3) s.x[i] += s.box.Lx;
            if (!walled)
                for (std::size_t i = 1; i < s.size(); i += 5) s.y[i] -= s.box.Ly;
            expectAgreement(s, Interaction{1.0, 0.0375});
        }
    });
}

TEST(ClusterPairs, OneTargetGivesTheSameBitsEveryTime) {
    const auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
        return a.size() == b.size() &&
               std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
    };
    onEveryTarget([&] {
        for (bool walled : {false, true}) {
            const State s = statesOf(1203, walled, 3)[1];
            const Interaction in{1.0, 0.0375};
            ClusterPairs pairs;
            pairs.build(s, kSkin);
            Forces first, again;
            pairs.forces(s, cells::SpringDashpot{in.epsilon, in.damping}, first.fx, first.fy);
            pairs.forces(s, cells::SpringDashpot{in.epsilon, in.damping}, again.fx, again.fy);
            const Forces rebuilt = clusterForces(s, in);
            EXPECT_TRUE(same(first.fx, again.fx) && same(first.fy, again.fy));
            EXPECT_TRUE(same(first.fx, rebuilt.fx) && same(first.fy, rebuilt.fy));
        }
    });
}

} // namespace
} // namespace granshear::test
