#pragma once
/// \file Lanes.hpp
/// Two pairs at once, in GCC's portable vectors of two doubles (SSE2 on x86-64, the baseline;
/// NEON on ARM; plain code elsewhere). Each lane does the operations of the scalar code in its
/// order, under -ffp-contract=off, so it rounds alike: the same bits, half the instructions.
/// Sums over pairs stay sequential (addInOrder): lane 0, then lane 1, as the scalar loop adds.
/// The pair loops are written once over V = double or TwoDoubles with these overloads.

#include <cmath>
#include <cstdint>

namespace granshear::cells {

using TwoDoubles = double __attribute__((vector_size(2 * sizeof(double))));

/// The partners of two pairs of one row.
struct TwoIndices {
    std::uint32_t first, second;
};

inline double gather(const double* p, std::uint32_t j) {
    return p[j];
}
inline TwoDoubles gather(const double* p, TwoIndices j) {
    return TwoDoubles{p[j.first], p[j.second]};
}

inline void addInOrder(double& sum, double v) {
    sum += v;
}
inline void addInOrder(double& sum, TwoDoubles v) {
    sum += v[0];
    sum += v[1];
}

/// p[j] −= v (the two partners of a row differ, so the lanes touch different disks).
inline void subtractAt(double* p, std::uint32_t j, double v) {
    p[j] -= v;
}
inline void subtractAt(double* p, TwoIndices j, TwoDoubles v) {
    p[j.first] -= v[0];
    p[j.second] -= v[1];
}

/// p[j] += v, as subtractAt.
inline void addAt(double* p, std::uint32_t j, double v) {
    p[j] += v;
}
inline void addAt(double* p, TwoIndices j, TwoDoubles v) {
    p[j.first] += v[0];
    p[j.second] += v[1];
}

/// f(k) for the partner k of each lane.
template <class F>
double perPartner(const F& f, std::uint32_t j) {
    return f(j);
}
template <class F>
TwoDoubles perPartner(const F& f, TwoIndices j) {
    return TwoDoubles{f(j.first), f(j.second)};
}

/// How many lanes weigh 1 (`weight`, 1 or 0) and have a partner k with counts(k).
template <class F>
long countWhere(double weight, const F& counts, std::uint32_t j) {
    return static_cast<long>(weight != 0.0) & static_cast<long>(counts(j));
}
template <class F>
long countWhere(TwoDoubles weight, const F& counts, TwoIndices j) {
    return countWhere(weight[0], counts, j.first) + countWhere(weight[1], counts, j.second);
}

inline double squareRoot(double v) {
    return std::sqrt(v);
}
inline TwoDoubles squareRoot(TwoDoubles v) {
    return TwoDoubles{std::sqrt(v[0]), std::sqrt(v[1])};
}

/// 1 where `a < b`, else 0 (a weight).
inline double weightBelow(double a, double b) {
    return a < b ? 1.0 : 0.0;
}
inline TwoDoubles weightBelow(TwoDoubles a, TwoDoubles b) {
    return a < b ? TwoDoubles{1.0, 1.0} : TwoDoubles{0.0, 0.0};
}

/// 1 / v where v > 0, else 0.
inline double inverseIfPositive(double v) {
    return v > 0.0 ? 1.0 / v : 0.0;
}
inline TwoDoubles inverseIfPositive(TwoDoubles v) {
    return v > 0.0 ? 1.0 / v : TwoDoubles{0.0, 0.0};
}

} // namespace granshear::cells
