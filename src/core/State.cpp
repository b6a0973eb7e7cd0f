#include "core/State.hpp"

#include "core/MinimumImage.hpp"
#include "core/Threads.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace granshear {

void wrapIntoBox(State& s) {
    forRanges(s.size(), kDisksPerRange, [&s](std::size_t lo, std::size_t hi) {
        for (std::size_t i = lo; i < hi; ++i) {
            wrapAxis(s.x[i], s.imageX[i], s.box.Lx);
            if (s.box.periodicY) wrapAxis(s.y[i], s.imageY[i], s.box.Ly);
        }
    });
}

double maxDisplacement(const State& a, const State& b) {
    double d = 0.0;
    const Separation sep(a.box);
    for (std::size_t i = 0; i < a.size(); ++i)
        d = std::max({d, std::abs(sep.dx(a.x[i] - b.x[i])), std::abs(sep.dy(a.y[i] - b.y[i]))});
    return d;
}

Permutation inverse(const Permutation& p) {
    Permutation inv(p.size(), static_cast<std::uint32_t>(p.size()));
    for (std::size_t k = 0; k < p.size(); ++k) {
        if (p[k] >= p.size() || inv[p[k]] != p.size())
            throw std::invalid_argument("not a permutation of 0.." + std::to_string(p.size()) +
                                        " - 1: entry " + std::to_string(k) + " is " +
                                        std::to_string(p[k]));
        inv[p[k]] = static_cast<std::uint32_t>(k);
    }
    return inv;
}

namespace {

/// Calls f(&State::member) for each per-disk array: the one list of them that reorderings use.
template <class F>
void forEachDiskArray(F f) {
    f(&State::x), f(&State::y), f(&State::imageX), f(&State::imageY), f(&State::vx), f(&State::vy);
    f(&State::diameter), f(&State::mass), f(&State::role), f(&State::id);
}

void checkPermutationOf(const State& s, const Permutation& order) {
    if (order.size() != s.size())
        throw std::invalid_argument("permutation of " + std::to_string(order.size()) +
                                    " entries for " + std::to_string(s.size()) + " disks");
    inverse(order); // checks it is one
}

} // namespace

State permuted(const State& s, const Permutation& order) {
    checkPermutationOf(s, order);
    State out;
    out.box = s.box;
    forEachDiskArray([&](auto member) { out.*member = permuted(s.*member, order); });
    return out;
}

void permute(State& s, const Permutation& order) {
    checkPermutationOf(s, order);
    // One array at a time: a reordering holds one array's copy, not the whole state's.
    forEachDiskArray([&](auto member) { s.*member = permuted(s.*member, order); });
}

Permutation idOrder(const State& s) {
    Permutation order(s.size());
    std::iota(order.begin(), order.end(), std::uint32_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return s.id[a] < s.id[b]; });
    return order;
}

double largestContactDistance(const State& s) {
    return s.diameter.empty() ? 0.0 : *std::max_element(s.diameter.begin(), s.diameter.end());
}

} // namespace granshear
