#include "constraints/LinearProfile.hpp"

#include <vector>

namespace granshear {

void enforceLinearProfile(State& s, const StressBins& bins, double u) {
    const auto n = static_cast<std::size_t>(bins.count());
    std::vector<double> sumVx(n, 0.0), sumY(n, 0.0);
    std::vector<long> count(n, 0);
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] != Role::Bulk) continue;
        const auto b = static_cast<std::size_t>(bins.binOf(s.y[i]));
        sumVx[b] += s.vx[i];
        sumY[b] += s.y[i];
        ++count[b];
    }
    std::vector<double> shift(n, 0.0);
    for (std::size_t b = 0; b < n; ++b)
        if (count[b] > 0) shift[b] = (u * sumY[b] / s.box.Ly - sumVx[b]) / count[b];
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] == Role::Bulk) s.vx[i] += shift[static_cast<std::size_t>(bins.binOf(s.y[i]))];
}

} // namespace granshear
