#include "constraints/LinearProfile.hpp"

#include <vector>

namespace granshear {

void enforceLinearProfile(State& s, const StressBins& bins, double u) {
    const BinMeans m = bulkBinMeans(s, bins);
    std::vector<double> shift(m.vx.size());
    for (std::size_t b = 0; b < shift.size(); ++b) shift[b] = u * m.y[b] / s.box.Ly - m.vx[b];
    for (std::size_t i = 0; i < s.size(); ++i)
        if (m.binOfDisk[i] >= 0) s.vx[i] += shift[static_cast<std::size_t>(m.binOfDisk[i])];
}

} // namespace granshear
