#pragma once
/// \file Random.hpp
/// Seeded random numbers that are identical on every platform and standard library.
/// std::uniform_real_distribution is implementation-defined (MODEL.md §2), so the conversion
/// from bits to doubles is written here: xoshiro256** seeded through splitmix64.

#include <cstdint>

namespace granshear {

class Random {
public:
    explicit Random(std::uint64_t seed);

    std::uint64_t nextU64();
    /// Uniform double in [0, 1): the top 53 bits scaled by 2^-53, so every value is exact.
    double uniform() { return static_cast<double>(nextU64() >> 11) * 0x1.0p-53; }
    /// Uniform double in [lo, hi).
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    /// Standard normal deviate by the Box–Muller transform (deterministic: no cached pair).
    double normal();

private:
    std::uint64_t s_[4];
};

} // namespace granshear
