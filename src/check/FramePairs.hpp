#pragma once
/// \file FramePairs.hpp
/// Every pair of one checked frame that any model `check` measures against could count
/// (issue 22): the pairs within σ_ij + reach, boundary–boundary pairs included, each with its
/// contact class. An O(N) cell search of its own: the engines' lists leave out exactly the pairs
/// (boundary–boundary, r = σ_ij) whose wrong treatment `check` must be able to see.

#include "core/State.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace granshear {

/// Contact classes: bulk–bulk pairs by size, any pair with one boundary disk, and pairs of two
/// boundary disks (which never interact in the model).
enum class PairClass : std::uint8_t { SmallSmall, SmallLarge, LargeLarge, BulkBoundary, Boundary };
constexpr int kSpringClasses = 4;       ///< the classes with a spring constant of the model
const char* pairClassName(PairClass c); ///< "small-small", ..., "boundary-boundary"

struct FramePair {
    std::uint32_t i = 0, j = 0; ///< disk indices, i < j
    double dx = 0.0, dy = 0.0;  ///< r_i − r_j, minimum image (Engine.hpp's sign convention)
    double r = 0.0;             ///< |r_i − r_j|
    double sigma = 0.0;         ///< σ_ij = (σ_i + σ_j)/2
    double diameters = 0.0;     ///< σ_i σ_j (geometric mixing)
    PairClass cls = PairClass::SmallSmall;
    bool smallLarge = false; ///< one small and one large disk, whatever their roles
};

/// A disk is small when its diameter is nearer the frame's smallest than its largest.
std::vector<bool> smallDisks(const State& s);

/// Every pair with r ≤ σ_ij + reach, ordered by i then j.
std::vector<FramePair> framePairs(const State& s, double reach);

} // namespace granshear
