#include "observe/PackingDiagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace granshear {

PackingDiagnostics diagnosePacking(Engine& engine, State& state, double epsilon) {
    Result r;
    {
        std::vector<double> vx(state.size(), 0.0), vy(state.size(), 0.0);
        state.vx.swap(vx);
        state.vy.swap(vy);
        struct PutBack { // also when evaluate throws
            State& s;
            std::vector<double>&vx, &vy;
            ~PutBack() {
                s.vx.swap(vx);
                s.vy.swap(vy);
            }
        } putBack{state, vx, vy};
        engine.evaluate(state, Request::all(), r);
    }

    PackingDiagnostics d;
    d.energy = r.potentialEnergy;
    d.pressure = (r.virialBulk.xx + r.virialBulk.yy) / (2.0 * state.box.Lx * state.box.Ly);
    const std::size_t n = state.size();
    for (std::size_t i = 0; i < n; ++i)
        if (state.role[i] == Role::Bulk)
            d.maxForce = std::max(d.maxForce, std::hypot(r.fx[i], r.fy[i]));

    // The contact network as partner lists (CSR).
    std::vector<std::size_t> first(n + 1, 0);
    for (const auto& [i, j] : r.contactList) ++first[i + 1], ++first[j + 1];
    std::partial_sum(first.begin(), first.end(), first.begin());
    std::vector<std::size_t> partner(first[n]), next(first.begin(), first.end() - 1);
    for (const auto& [i, j] : r.contactList) partner[next[i]++] = j, partner[next[j]++] = i;

    // Rattlers (MODEL.md §2): a bulk disk with fewer than 3 contacts is removed, which takes a
    // contact from each partner, which may make it one in turn; repeated until none is left.
    // Boundary disks are held in place, so never rattlers, and their contacts count.
    std::vector<int> z(n);
    for (std::size_t i = 0; i < n; ++i) z[i] = static_cast<int>(first[i + 1] - first[i]);
    std::vector<char> rattler(n, 0);
    std::vector<std::size_t> pending; // rattlers whose contacts are still to be taken away
    auto markIfRattler = [&](std::size_t i) {
        if (state.role[i] != Role::Bulk || rattler[i] || z[i] >= 3) return;
        rattler[i] = 1;
        pending.push_back(i);
    };
    for (std::size_t i = 0; i < n; ++i) markIfRattler(i);
    while (!pending.empty()) {
        const std::size_t i = pending.back();
        pending.pop_back();
        for (std::size_t k = first[i]; k < first[i + 1]; ++k) {
            --z[partner[k]];
            markIfRattler(partner[k]);
        }
    }

    long contactSum = 0, backbone = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (state.role[i] != Role::Bulk) continue;
        if (rattler[i]) {
            ++d.rattlers;
        } else {
            contactSum += z[i]; // contacts with non-rattlers only
            ++backbone;
        }
    }
    d.contactNumber =
        backbone > 0 ? static_cast<double>(contactSum) / static_cast<double>(backbone) : 0.0;
    d.unjammed = d.pressure <= 1e-12 * epsilon || backbone == 0; // 1e-12 ε/σ²
    return d;
}

} // namespace granshear
