#include "core/StressBins.hpp"

#include "core/InstructionSet.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace granshear {

StressBins::StressBins(double Ly, double width) : Ly_(Ly), w_(width) {
    if (!(width > 0.0 && std::isfinite(width)))
        throw std::invalid_argument("bin_width must be finite and > 0");
    if (width < minWidth(Ly)) {
        char msg[160];
        std::snprintf(msg, sizeof msg,
                      "bin_width = %.6g makes more than 1e6 stress bins over L_y = %.6g: allowed "
                      "bin_width >= L_y/1e6 = %.6g",
                      width, Ly, minWidth(Ly));
        throw std::invalid_argument(msg);
    }
    n_ = std::max(1, static_cast<int>(std::ceil(Ly / width)));
}

BinMeans bulkBinMeans(const State& s, const StressBins& bins) {
    BinMeans m;
    bulkBinMeans(s, bins, m);
    return m;
}

// Cloned for AVX2, whose rounding instruction takes binOf's floor in one step.
GRANSHEAR_CLONES_AVX2 void bulkBinMeans(const State& s, const StressBins& bins, BinMeans& m) {
    const auto n = static_cast<std::size_t>(bins.count());
    m.vx.assign(n, 0.0);
    m.vy.assign(n, 0.0);
    m.y.assign(n, 0.0);
    m.count.assign(n, 0);
    m.binOfDisk.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] != Role::Bulk) {
            m.binOfDisk[i] = -1;
            continue;
        }
        const int bin = bins.binOf(s.y[i]);
        m.binOfDisk[i] = bin;
        const auto b = static_cast<std::size_t>(bin);
        m.vx[b] += s.vx[i];
        m.vy[b] += s.vy[i];
        m.y[b] += s.y[i];
        ++m.count[b];
    }
    for (std::size_t b = 0; b < n; ++b) {
        if (m.count[b] == 0) continue;
        const auto c = static_cast<double>(m.count[b]);
        m.vx[b] /= c, m.vy[b] /= c, m.y[b] /= c;
    }
}

} // namespace granshear
