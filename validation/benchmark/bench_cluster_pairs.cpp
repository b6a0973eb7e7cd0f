// The cluster-pair kernel (clusters/ClusterPairs.hpp) against the cell engine's force evaluation
// (forces only, the kernel of a step that samples nothing) on the same frozen state: periodic,
// φ = 0.85, N = 4096 and 65,536, random placement relaxed by 200 CG iterations, in the cell
// engine's memory order, undamped and damped. Lists are built once, outside the timing; the
// cluster kernel's time includes copying positions into its padded slots. The cluster kernel
// runs on every Highway target the CPU supports.
//
// usage: granshear_bench_clusters [seconds per case (1.0)]
//        granshear_bench_clusters <N> <cells|clusters> <evaluations>
// The second form runs one kernel alone, undamped, after the same set-up: what
// callgrind_clusters.sh counts.

// The same set of targets as the kernel's translation unit compiles.
#define HWY_COMPILE_ALL_ATTAINABLE
#include <hwy/highway.h>

#include "FrozenPacking.hpp"

#include "clusters/ClusterPairs.hpp"
#include "engine/Engine.hpp"
#include "registry/EngineRegistry.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace granshear;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kSkin = 0.3; // EngineOptions' default

State benchState(std::size_t n) {
    State s = bench::frozenPacking(n, 3, 200);
    permute(s, makeEngine("cells")->preferredOrder(s));
    return s;
}

/// Calls `evaluate` for about `seconds` (at least 10 times): ns per atom per call.
template <typename F>
double nsPerAtom(std::size_t n, double seconds, F evaluate) {
    long calls = 0;
    double t = 0.0;
    const auto t0 = Clock::now();
    while (calls < 10 || (t = std::chrono::duration<double>(Clock::now() - t0).count()) < seconds) {
        evaluate();
        ++calls;
    }
    return 1e9 * t / (static_cast<double>(calls) * static_cast<double>(n));
}

} // namespace

int main(int argc, char** argv) {
    if (argc == 4) { // one kernel alone, for callgrind
        const State s = benchState(std::strtoul(argv[1], nullptr, 10));
        const std::string kernel = argv[2];
        const long evaluations = std::strtol(argv[3], nullptr, 10);
        auto cells = makeEngine("cells");
        cells->prepare(s, Interaction{1.0, 0.0});
        Result r;
        cells->evaluate(s, Request::all(), r);
        clusters::ClusterPairs pairs;
        pairs.build(s, kSkin);
        std::printf("N %zu, target %s, contact pairs %ld, listed disk pairs of the clusters %zu\n",
                    s.size(), clusters::ClusterPairs::target(), r.contactPairs, pairs.diskPairs());
        for (long k = 0; k < evaluations; ++k) {
            if (kernel == "cells")
                cells->evaluate(s, Request{}, r);
            else
                pairs.forces(s, cells::SpringDashpot{1.0, 0.0}, r.fx, r.fy);
        }
        return 0;
    }
    const double seconds = argc > 1 ? std::strtod(argv[1], nullptr) : 1.0;
    // The cluster kernel on every target the CPU supports, Highway's dispatch held on each in
    // turn (a static build, as callgrind_clusters.sh makes, has its one target).
#ifdef HWY_COMPILE_ONLY_STATIC
    const std::vector<std::int64_t> targets{HWY_STATIC_TARGET};
#else
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
#endif
    std::printf("# ns per disk and force evaluation; speedup: cells / the first target's\n");
    std::printf("%6s %7s %10s %9s %8s %8s", "N", "damping", "contacts/N", "cpairs/N", "slots/N",
                "cells");
    for (std::int64_t t : targets) std::printf(" %8s", hwy::TargetName(t));
    std::printf(" %8s\n", "speedup");
    for (std::size_t n : {std::size_t{4096}, std::size_t{65536}}) {
        const State s = benchState(n);
        for (double b : {0.0, 0.0375}) {
            auto cells = makeEngine("cells");
            cells->prepare(s, Interaction{1.0, b});
            Result r;
            cells->evaluate(s, Request::all(), r);
            const double perAtom = 1.0 / static_cast<double>(n);
            const double contacts = static_cast<double>(r.contactPairs) * perAtom;
            const double cellsNs = nsPerAtom(n, seconds, [&] { cells->evaluate(s, Request{}, r); });
            clusters::ClusterPairs pairs;
            pairs.build(s, kSkin);
            std::printf("%6zu %7.4f %10.3f %9.3f %8.3f %8.2f", n, b, contacts,
                        static_cast<double>(pairs.clusterPairs()) * perAtom,
                        static_cast<double>(pairs.diskPairs()) * perAtom, cellsNs);
            std::vector<double> fx, fy;
            const cells::SpringDashpot law{1.0, b};
            double firstNs = 0.0;
            for (std::int64_t t : targets) {
#ifndef HWY_COMPILE_ONLY_STATIC
                hwy::SetSupportedTargetsForTest(t);
#endif
                const double ns = nsPerAtom(n, seconds, [&] { pairs.forces(s, law, fx, fy); });
                if (t == targets.front()) firstNs = ns;
                std::printf(" %8.2f", ns);
            }
            std::printf(" %8.2f\n", cellsNs / firstNs);
            std::fflush(stdout);
        }
    }
    return 0;
}
