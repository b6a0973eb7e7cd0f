// The cluster-pair kernel (clusters/ClusterPairs.hpp) against the cell engine's force evaluation
// (forces only, the kernel of a step that samples nothing) on the same frozen state: periodic,
// φ = 0.85, N = 4096 and 65,536, random placement relaxed by 200 CG iterations, in the cell
// engine's memory order, undamped and damped. Lists are built once, outside the timing; the
// cluster kernel's time includes copying positions into its padded slots and forces out.
//
// usage: granshear_bench_clusters [seconds per case (1.0)]
//        granshear_bench_clusters <N> <cells|clusters> <evaluations>
// The second form runs one kernel alone, undamped, for callgrind:
//   valgrind --tool=callgrind --toggle-collect='*CellEngine::kernel*' ... 4096 cells 50
//   valgrind --tool=callgrind --toggle-collect='*clusterForces*' ... 4096 clusters 50

#include "clusters/ClusterPairs.hpp"
#include "engine/Engine.hpp"
#include "quench/Minimizer.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace granshear;
using Clock = std::chrono::steady_clock;

namespace {

constexpr double kSkin = 0.3; // EngineOptions' default

State benchState(std::size_t n) {
    const double L = squareSideFor(n, 0.85, 1.4);
    State s = randomPlacement(n, Box{L, L, true}, 3);
    auto cells = makeEngine("cells");
    cells->prepare(s, Interaction{});
    MinimizeOptions opt;
    opt.forceTolerance = 1e-6;
    opt.maxIterations = 200;
    minimizeConjugateGradient(*cells, s, opt);
    permute(s, cells->preferredOrder(s));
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
    std::printf("# cluster kernel on target %s\n", clusters::ClusterPairs::target());
    std::printf("%8s %9s %12s %14s %14s %14s %12s %12s\n", "N", "damping", "contacts/N",
                "clusterpairs/N", "diskpairs/N", "cells ns/atom", "clusters ns", "speedup");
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
            std::vector<double> fx, fy;
            const cells::SpringDashpot law{1.0, b};
            const double clusterNs = nsPerAtom(n, seconds, [&] { pairs.forces(s, law, fx, fy); });
            std::printf("%8zu %9.4f %12.3f %14.3f %14.3f %14.2f %12.2f %12.2f\n", n, b, contacts,
                        static_cast<double>(pairs.clusterPairs()) * perAtom,
                        static_cast<double>(pairs.diskPairs()) * perAtom, cellsNs, clusterNs,
                        cellsNs / clusterNs);
            std::fflush(stdout);
        }
    }
    return 0;
}
