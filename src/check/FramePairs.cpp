#include "check/FramePairs.hpp"

#include "cells/CellGrid.hpp"
#include "core/MinimumImage.hpp"

#include <algorithm>
#include <cmath>

namespace granshear {

const char* pairClassName(PairClass c) {
    switch (c) {
    case PairClass::SmallSmall:
        return "small-small";
    case PairClass::SmallLarge:
        return "small-large";
    case PairClass::LargeLarge:
        return "large-large";
    case PairClass::BulkBoundary:
        return "bulk-boundary";
    case PairClass::Boundary:
        break;
    }
    return "boundary-boundary";
}

std::vector<bool> smallDisks(const State& s) {
    std::vector<bool> small(s.size(), true);
    if (s.size() == 0) return small;
    const auto [lo, hi] = std::minmax_element(s.diameter.begin(), s.diameter.end());
    const double middle = 0.5 * (*lo + *hi);
    for (std::size_t i = 0; i < s.size(); ++i) small[i] = s.diameter[i] <= middle;
    return small;
}

std::vector<FramePair> framePairs(const State& s, double reach) {
    const std::size_t n = s.size();
    std::vector<FramePair> out;
    if (n < 2) return out;
    const double width = largestContactDistance(s) + std::max(reach, 0.0);
    const cells::CellGrid g = cells::CellGrid::over(s, width);
    // Disks by cell (counting sort), then each disk against the 3 × 3 cells around its own.
    std::vector<std::uint32_t> cellOf(n), start(g.cells() + 1, 0), order(n);
    for (std::size_t i = 0; i < n; ++i) ++start[(cellOf[i] = g.cellOf(s.x[i], s.y[i])) + 1];
    for (std::size_t c = 0; c < g.cells(); ++c) start[c + 1] += start[c];
    {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t i = 0; i < n; ++i)
            order[fill[cellOf[i]]++] = static_cast<std::uint32_t>(i);
    }
    const std::vector<bool> small = smallDisks(s);
    const Separation sep(s.box);
    std::vector<std::uint32_t> around;
    for (std::size_t i = 0; i < n; ++i) {
        const int cx = static_cast<int>(cellOf[i] % static_cast<std::uint32_t>(g.nx));
        const int cy = static_cast<int>(cellOf[i] / static_cast<std::uint32_t>(g.nx));
        around.clear();
        for (int oy = -1; oy <= 1; ++oy) {
            int y = cy + oy;
            if (g.periodicY) y = (y + g.ny) % g.ny;
            if (y < 0 || y >= g.ny) continue;
            for (int ox = -1; ox <= 1; ++ox)
                around.push_back(static_cast<std::uint32_t>(y * g.nx + (cx + ox + g.nx) % g.nx));
        }
        std::sort(around.begin(), around.end()); // a narrow grid repeats cells
        around.erase(std::unique(around.begin(), around.end()), around.end());
        for (std::uint32_t c : around)
            for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
                const std::uint32_t j = order[k];
                if (j <= i) continue;
                FramePair p;
                p.i = static_cast<std::uint32_t>(i);
                p.j = j;
                p.dx = sep.dx(s.x[i] - s.x[j]);
                p.dy = sep.dy(s.y[i] - s.y[j]);
                p.r = std::sqrt(p.dx * p.dx + p.dy * p.dy);
                p.sigma = 0.5 * (s.diameter[i] + s.diameter[j]);
                p.diameters = s.diameter[i] * s.diameter[j];
                if (!(p.r <= p.sigma + reach)) continue;
                const bool bi = s.role[i] != Role::Bulk, bj = s.role[j] != Role::Bulk;
                p.smallLarge = small[i] != small[j];
                p.cls = bi && bj       ? PairClass::Boundary
                        : bi || bj     ? PairClass::BulkBoundary
                        : p.smallLarge ? PairClass::SmallLarge
                        : small[i]     ? PairClass::SmallSmall
                                       : PairClass::LargeLarge;
                out.push_back(p);
            }
    }
    std::sort(out.begin(), out.end(), [](const FramePair& a, const FramePair& b) {
        return a.i != b.i ? a.i < b.i : a.j < b.j;
    });
    return out;
}

} // namespace granshear
