#pragma once
/// \file FrozenPacking.hpp
/// The frozen state of the benchmarks' kernel tables (bench_engines.cpp, bench_cluster_pairs.cpp):
/// n disks at φ = 0.85 in a periodic square box, placed at random from `seed` and relaxed by CG on
/// the cell engine to max force 1e-6, or for `maxIterations` iterations if that comes first.

#include "engine/Engine.hpp"
#include "quench/Minimizer.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"

#include <cstdint>

namespace granshear::bench {

inline State frozenPacking(std::size_t n, std::uint64_t seed,
                           long maxIterations = MinimizeOptions{}.maxIterations) {
    const double L = squareSideFor(n, 0.85, 1.4);
    State s = randomPlacement(n, Box{L, L, true}, seed);
    auto cells = makeEngine("cells");
    cells->prepare(s, Interaction{});
    MinimizeOptions opt;
    opt.forceTolerance = 1e-6;
    opt.maxIterations = maxIterations;
    minimizeConjugateGradient(*cells, s, opt);
    return s;
}

} // namespace granshear::bench
