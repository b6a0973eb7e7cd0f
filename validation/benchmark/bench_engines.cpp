// Engine throughput: atom-steps per second of both engines on periodic packings at φ = 0.85,
// N = 256 … 65,536, with random velocities (r.m.s. 0.05) so that neighbour lists rebuild,
// damped (b = 0.0375) and undamped. Packings are quenched by CG first (to 1e-12 below N = 4096,
// to 1e-8 from there on). Each case runs for about `seconds` of wall clock.
//
// A second table isolates what the cell engine leaves out: repeated evaluations of one frozen
// state (no list rebuilds) by the undamped kernel, the damped kernel, and the damped kernel
// tallying everything (a sampling step), each with the pair loop that branches on contact, the
// one that weighs non-touching pairs by 0, and the engine's timed choice of the two
// (EngineOptions::PairTest; a frozen state lets the branch predictor learn its contacts).
//
// usage: granshear_bench [max N (65536)] [seconds per case (1.0)] [reference max N (4096)]

#include "FrozenPacking.hpp"

#include "core/Random.hpp"
#include "engine/Engine.hpp"
#include "integrate/VelocityVerlet.hpp"
#include "quench/Minimizer.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <utility>

using namespace granshear;
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}
} // namespace

int main(int argc, char** argv) {
    const std::size_t maxN = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 65536;
    const double budget = argc > 2 ? std::strtod(argv[2], nullptr) : 1.0;
    const std::size_t maxReferenceN = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 4096;

    std::printf("%8s %10s %9s %8s %10s %12s %10s\n", "N", "engine", "damping", "steps", "seconds",
                "atom-steps/s", "rebuilds");
    for (std::size_t n = 256; n <= maxN; n *= 4) {
        const double L = squareSideFor(n, 0.85, 1.4);
        State packing = randomPlacement(n, Box{L, L, true}, 1);
        {
            auto cells = makeEngine("cells");
            cells->prepare(packing, Interaction{});
            MinimizeOptions opt;
            opt.forceTolerance = n >= 4096 ? 1e-8 : 1e-12;
            const auto t0 = Clock::now();
            const MinimizeReport q = minimizeConjugateGradient(*cells, packing, opt);
            std::printf("# N = %zu quench: %s to %.0e in %ld iterations, %.2f s\n", n,
                        q.converged ? "converged" : "NOT converged", opt.forceTolerance,
                        q.iterations, since(t0));
        }
        randomVelocities(packing, 0.05, 2);
        for (const char* name : {"reference", "cells"}) {
            if (std::string(name) == "reference" && n > maxReferenceN) continue;
            for (double b : {0.0, 0.0375}) {
                State s = packing;
                auto engine = makeEngine(name);
                engine->prepare(s, Interaction{1.0, b});
                VelocityVerlet vv(*engine, 0.05);
                vv.start(s);
                long steps = 0;
                const auto t0 = Clock::now();
                double t = 0.0;
                while (steps < 10 || (t = since(t0)) < budget) {
                    vv.step(s);
                    ++steps;
                }
                std::printf("%8zu %10s %9.4f %8ld %10.3f %12.4e %10ld\n", n, name, b, steps, t,
                            static_cast<double>(steps) * static_cast<double>(n) / t,
                            engine->rebuildCount());
                std::fflush(stdout);
            }
        }
    }

    std::printf("\n# kernel specialisation: cells engine, frozen periodic packing, phi = 0.85\n");
    std::printf("%8s %-36s %-7s %14s %12s\n", "N", "kernel", "loop", "evaluations/s", "ns/atom");
    for (std::size_t n : {std::size_t{4096}, std::size_t{16384}}) {
        if (n > maxN) break;
        State s = bench::frozenPacking(n, 3);
        randomVelocities(s, 0.05, 4);
        struct Case {
            const char* name;
            double damping;
            Request request;
        };
        for (const Case& c :
             {Case{"undamped, forces only", 0.0, Request{}},
              Case{"damped, forces only", 0.0375, Request{}},
              Case{"damped, power only (energy budget)", 0.0375, Request{.dissipation = true}},
              Case{"damped, full tally (sampling step)", 0.0375,
                   Request{.energy = true,
                   .virial = true,
                   .dissipation = true,
                   .contacts = true,
                   .diskVirial = true}}}) {
            for (auto [test, loop] : {std::pair{EngineOptions::PairTest::Branch, "branch"},
                                      {EngineOptions::PairTest::Weigh, "weigh"},
                                      {EngineOptions::PairTest::Auto, "auto"}}) {
                EngineOptions o;
                o.pairTest = test;
                auto engine = makeEngine("cells", o);
                engine->prepare(s, Interaction{1.0, c.damping});
                Result r;
                long evals = 0;
                const auto t0 = Clock::now();
                double t = 0.0;
                while (evals < 10 || (t = since(t0)) < budget) {
                    engine->evaluate(s, c.request, r);
                    ++evals;
                }
                std::printf("%8zu %-36s %-7s %14.1f %12.2f\n", n, c.name, loop,
                            static_cast<double>(evals) / t,
                            1e9 * t / (static_cast<double>(evals) * static_cast<double>(n)));
            }
        }
    }
    return 0;
}
