#pragma once
/// Shared test support: the engine list every engine test is instantiated over, a rapidcheck
/// generator of states, and small helpers.

#include "engine/Engine.hpp"
#include "registry/EngineRegistry.hpp"

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace granshear {
struct PreparedPacking;
}

namespace granshear::test {

/// Engine kinds for typed tests: each engine test body is written once and runs on both.
struct ReferenceKind {
    static std::unique_ptr<Engine> make() { return makeEngine("reference"); }
};
struct CellsKind {
    static std::unique_ptr<Engine> make() { return makeEngine("cells"); }
};
/// The cell engine cut into blocks of 7 disks, so that even the smallest test states run the
/// blocked loop (pairs across blocks computed from both sides) on every thread; with the pair
/// loop that weighs non-touching pairs by 0 (EngineOptions::PairTest), where the default engine
/// (CellsKind) starts on the branching one and short tests keep it; and on the baseline
/// instruction set, where the default engine takes the widest the CPU has (AVX2 here).
struct CellsBlockedKind {
    static std::unique_ptr<Engine> make() {
        EngineOptions o;
        o.disksPerBlock = 7;
        o.pairTest = EngineOptions::PairTest::Weigh;
        o.instructions = EngineOptions::Instructions::Baseline;
        return makeEngine("cells", o);
    }
};
using EngineKinds = ::testing::Types<ReferenceKind, CellsKind, CellsBlockedKind>;

struct EngineKindNames {
    template <typename T>
    static std::string GetName(int) {
        return std::is_same_v<T, ReferenceKind> ? "reference"
               : std::is_same_v<T, CellsKind>   ? "cells"
                                                : "cells_blocks7_weigh_baseline";
    }
};

/// The bytes of the file at `p` ("" when it cannot be read).
std::string readFile(const std::filesystem::path& p);
/// `bytes` as the whole file at `p`.
void writeFile(const std::filesystem::path& p, const std::string& bytes);
/// An empty directory of the running test's own: <temp>/<group>/<test name>.
std::filesystem::path freshTestDirectory(const std::string& group);

/// Whether two numbers, or two arrays of them, have the same bits (NaNs and signed zeros too).
inline bool sameBits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}
inline bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// Smallest periodic length any engine accepts for disks up to diameter dMax.
inline double minimumPeriod(double dMax) {
    return 2.0 * (dMax + EngineOptions{}.skin);
}

/// A state of n disks (half σ = 1, half σ = 1.4) at packing fraction about phi, positions and
/// velocities uniform from the seed. Walled states have open y and put the lowest and highest
/// disks (y within 1.2 of either edge) in the bottom and top boundary, with the top moving at
/// topVelocity. Box lengths never fall below minimumPeriod.
State randomState(std::size_t n, double phi, bool walled, double aspect, std::uint64_t seed,
                  double velocityScale = 0.1, double topVelocity = 0.05);

/// rapidcheck generator over the ranges of the issue: N 2…300, φ 0.05…1.3, both box kinds.
rc::Gen<State> genState();

/// A periodic packing of n disks quenched by CG to the default tolerance with engine e.
State quenchedPacking(std::size_t n, double phi, std::uint64_t seed, Engine& e);

/// Expects the scene `text` (read as bad.toml) refused with a message naming the file and
/// `mustMention`.
void expectRefusal(const std::string& text, const std::string& mustMention);

/// A small walled packing (the default scene at N0 = 150, seed 9), prepared once.
const PreparedPacking& smallPacking();

/// A permutation of 0 … n−1, shuffled from the seed.
Permutation shuffled(std::size_t n, std::uint64_t seed);

/// A uniform double in [lo, hi) from rapidcheck (it generates integers in a range).
double uniform(double lo, double hi);

/// Distance of r_i − r_j to its nearest image by brute force: every one of the 9 images (3
/// with walls, x only), positions in the primary box.
double nearestOfTheImages(double dx, double dy, const Box& b);

/// Evaluate everything for a state on a freshly prepared engine.
Result evaluateAll(Engine& e, const State& s, const Interaction& in = {});

/// max over disks of the largest component difference of the forces.
double maxForceDifference(const Result& a, const Result& b);

} // namespace granshear::test
