// Threads (issue 13): the cell engine's blocks are fixed by N, never by the thread count, and
// their sums are combined in block order; element-wise loops update each disk alone. So a run
// gives the same bits on one thread and on two, periodic or sheared, sampled or not.

#include "Support.hpp"

#include "core/InstructionSet.hpp"

#include "core/Threads.hpp"
#include "integrate/VelocityVerlet.hpp"
#include "quench/Minimizer.hpp"

#include <cstring>

namespace granshear::test {
namespace {

struct Trajectory {
    State state;
    std::vector<Result> samples;
    long builds = 0;
};

/// `steps` velocity-Verlet steps on `threads` threads, everything tallied every 7th step.
/// The team the engine's loops ran with on `threads` threads, as observed inside its parallel
/// regions (not omp_get_max_threads(), which is only the request): one thread never enters
/// OpenMP (0), two must have been two, else the test below compared one thread with itself.
void expectTeamOf(int threads) {
    if (threads == 1) {
        EXPECT_EQ(largestTeam(), 0) << "one thread entered an OpenMP region";
    } else {
        EXPECT_EQ(largestTeam(), threads)
            << "asked for " << threads << " threads, the engine's loops ran with " << largestTeam()
            << ": the run did not test threads";
    }
}

Trajectory run(State s, int threads, std::size_t disksPerBlock, long steps, TopDrive drive = {},
               EngineOptions::PairTest test = EngineOptions::PairTest::Auto,
               double damping = Interaction{}.damping,
               EngineOptions::Instructions set = EngineOptions::Instructions::Auto) {
    const int before = threadCount();
    useThreads(threads);
    resetLargestTeam();
    EngineOptions o;
    o.disksPerBlock = disksPerBlock;
    o.pairTest = test;
    o.instructions = set;
    auto e = makeEngine("cells", o);
    e->prepare(s, Interaction{1.0, damping});
    VelocityVerlet vv(*e, 0.05, drive);
    vv.trackEnergy(true);
    vv.start(s, Request::all());
    Trajectory t;
    // Every 7th step sampled: by turns everything, and what a shear run's sample asks for.
    const Request sample{
        .energy = true, .bulkVirial = true, .contactCount = true, .diskVirial = true};
    for (long k = 1; k <= steps; ++k) {
        vv.step(s, k % 14 == 0 ? Request::all() : k % 7 == 0 ? sample : Request{});
        if (k % 7 == 0) t.samples.push_back(vv.result());
    }
    t.state = s;
    t.builds = e->rebuildCount();
    expectTeamOf(threads);
    useThreads(before);
    return t;
}

void expectSameBits(const Trajectory& a, const Trajectory& b) {
    EXPECT_TRUE(sameBits(a.state.x, b.state.x));
    EXPECT_TRUE(sameBits(a.state.y, b.state.y));
    EXPECT_TRUE(sameBits(a.state.vx, b.state.vx));
    EXPECT_TRUE(sameBits(a.state.vy, b.state.vy));
    EXPECT_EQ(a.builds, b.builds);
    ASSERT_EQ(a.samples.size(), b.samples.size());
    for (std::size_t k = 0; k < a.samples.size(); ++k) {
        const Result &p = a.samples[k], &q = b.samples[k];
        EXPECT_TRUE(sameBits(p.fx, q.fx) && sameBits(p.fy, q.fy)) << "sample " << k;
        EXPECT_TRUE(sameBits(p.potentialEnergy, q.potentialEnergy)) << k;
        for (auto c : {&Tensor2::xx, &Tensor2::xy, &Tensor2::yx, &Tensor2::yy})
            EXPECT_TRUE(sameBits(p.virialBulk.*c, q.virialBulk.*c)) << k;
        EXPECT_TRUE(sameBits(p.virialAll.yy, q.virialAll.yy)) << k;
        EXPECT_TRUE(sameBits(p.dampingPower, q.dampingPower)) << k;
        EXPECT_TRUE(sameBits(p.topForceX, q.topForceX)) << k;
        EXPECT_TRUE(sameBits(p.diskVirialXY, q.diskVirialXY)) << k;
        EXPECT_EQ(p.contacts, q.contacts) << k;
        EXPECT_EQ(p.contactPairs, q.contactPairs) << k;
        EXPECT_EQ(p.contactList, q.contactList) << k;
    }
}

TEST(Determinism, APeriodicRunIsTheSameBitsOnOneAndTwoThreads) {
    // 20,000 disks: four blocks at the default size, and the element-wise loops split too.
    const State s = randomState(20000, 0.85, false, 1.0, 21, 0.05);
    const Trajectory one = run(s, 1, EngineOptions{}.disksPerBlock, 60);
    const Trajectory two = run(s, 2, EngineOptions{}.disksPerBlock, 60);
    EXPECT_GT(one.builds, 1);
    expectSameBits(one, two);
}

TEST(Determinism, AShearedRunIsTheSameBitsOnOneAndTwoThreads) {
    const State s = randomState(3000, 0.85, true, 2.0, 8, 0.05, 0.0);
    const TopDrive drive{TopDrive::Mode::Velocity, 0.05, 0.0};
    const Trajectory one = run(s, 1, 100, 300, drive);
    const Trajectory two = run(s, 2, 100, 300, drive);
    expectSameBits(one, two);
}

TEST(Determinism, BlocksChangeTheRoundingOnly) {
    // The block size decides the summation order, not the physics: forces agree to round-off.
    const State s = randomState(3000, 0.9, true, 1.0, 4);
    for (std::size_t block : {std::size_t{13}, std::size_t{500}}) {
        EngineOptions o;
        o.disksPerBlock = block;
        auto blocked = makeEngine("cells", o);
        auto plain = makeEngine("cells");
        const Result a = evaluateAll(*blocked, s), b = evaluateAll(*plain, s);
        EXPECT_LT(maxForceDifference(a, b), 1e-14);
        EXPECT_NEAR(a.potentialEnergy, b.potentialEnergy, 1e-12 * b.potentialEnergy);
        EXPECT_NEAR(a.virialBulk.xy, b.virialBulk.xy, 1e-12 * std::abs(b.virialAll.xx));
        EXPECT_EQ(a.contactPairs, b.contactPairs);
        EXPECT_EQ(a.contacts, b.contacts);
        EXPECT_EQ(a.contactList, b.contactList);
    }
}

TEST(Determinism, ThePairLoopWithOrWithoutTheContactBranchGivesTheSameBits) {
    // EngineOptions::PairTest: the loop that weighs non-touching pairs by 0, the one that
    // branches past them, and Auto (its first 16 steps try each in turn, the rest run the one its
    // clock chose), on periodic and sheared runs, damped and not, sampled every 7th step (a shear
    // run's sample by either loop, the full tally, which lists the contacts, always branching;
    // the budget's damping power is tallied every step).
    using Loop = EngineOptions::PairTest;
    const TopDrive drive{TopDrive::Mode::Velocity, 0.05, 0.0};
    for (double b : {0.0, 0.0375}) {
        for (bool walled : {false, true}) {
            SCOPED_TRACE(std::string(walled ? "sheared" : "periodic") +
                         ", b = " + std::to_string(b));
            const State s = randomState(3000, 0.85, walled, 1.0, 17, 0.05, 0.0);
            const TopDrive d = walled ? drive : TopDrive{};
            const Trajectory branch = run(s, 2, 500, 200, d, Loop::Branch, b);
            EXPECT_GT(branch.builds, 1);
            expectSameBits(branch, run(s, 2, 500, 200, d, Loop::Weigh, b));
            expectSameBits(branch, run(s, 1, 500, 200, d, Loop::Auto, b));
        }
    }
}

TEST(Determinism, EveryInstructionSetGivesTheSameBits) {
    // EngineOptions::Instructions: the pair loops and the list build compiled for AVX2 round as
    // the baseline's (no FMA), so both loops, damped and not, periodic and sheared, sampled
    // every 7th step, give the same bytes on either set.
    if (!supports(InstructionSet::Avx2)) GTEST_SKIP() << "this CPU has no AVX2: baseline only";
    using Set = EngineOptions::Instructions;
    const TopDrive drive{TopDrive::Mode::Velocity, 0.05, 0.0};
    for (double b : {0.0, 0.0375})
        for (bool walled : {false, true})
            for (auto loop : {EngineOptions::PairTest::Branch, EngineOptions::PairTest::Weigh}) {
                SCOPED_TRACE(std::string(walled ? "sheared" : "periodic") +
                             ", b = " + std::to_string(b) +
                             (loop == EngineOptions::PairTest::Weigh ? ", weigh" : ", branch"));
                const State s = randomState(3000, 0.85, walled, 1.0, 17, 0.05, 0.0);
                const TopDrive d = walled ? drive : TopDrive{};
                const Trajectory base = run(s, 2, 500, 200, d, loop, b, Set::Baseline);
                EXPECT_GT(base.builds, 1);
                expectSameBits(base, run(s, 2, 500, 200, d, loop, b, Set::Avx2));
            }
}

TEST(Determinism, AMinimiserReachesTheSameBitsWithOrWithoutTheContactBranch) {
    // The line searches' energy tally (Tally::Energy) of both pair loops.
    const State start = randomState(2000, 0.85, false, 1.0, 43, 0.0);
    std::vector<State> out;
    std::vector<MinimizeReport> rep;
    for (auto test : {EngineOptions::PairTest::Branch, EngineOptions::PairTest::Weigh}) {
        EngineOptions o;
        o.pairTest = test;
        auto e = makeEngine("cells", o);
        State s = start;
        e->prepare(s, Interaction{});
        MinimizeOptions m;
        m.maxIterations = 200;
        rep.push_back(minimizeConjugateGradient(*e, s, m));
        out.push_back(s);
    }
    EXPECT_EQ(rep[0].iterations, 200);
    EXPECT_EQ(rep[0].energies, rep[1].energies);
    EXPECT_TRUE(sameBits(out[0].x, out[1].x));
    EXPECT_TRUE(sameBits(out[0].y, out[1].y));
}

TEST(Determinism, AnLbfgsQuenchIsTheSameBitsOnOneAndTwoThreads) {
    // 6,000 disks: 12,000 coordinates, two chunks of L-BFGS's algebra and one block.
    const State start = randomState(6000, 0.85, false, 1.0, 41, 0.0);
    State out[2] = {start, start};
    MinimizeReport rep[2];
    const int before = threadCount();
    for (int t = 0; t < 2; ++t) {
        useThreads(t + 1);
        resetLargestTeam();
        auto e = makeEngine("cells");
        e->prepare(out[t], Interaction{});
        MinimizeOptions o;
        o.maxIterations = 150;
        rep[t] = minimizeLbfgs(*e, out[t], o);
        expectTeamOf(t + 1);
    }
    useThreads(before);
    EXPECT_EQ(rep[0].iterations, 150);
    EXPECT_EQ(rep[0].energies, rep[1].energies);
    EXPECT_TRUE(sameBits(out[0].x, out[1].x));
    EXPECT_TRUE(sameBits(out[0].y, out[1].y));
}

} // namespace
} // namespace granshear::test
