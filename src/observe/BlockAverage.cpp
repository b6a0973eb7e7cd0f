#include "observe/BlockAverage.hpp"

#include <algorithm>
#include <cmath>

namespace granshear {

MeanError blockAverage(const std::vector<double>& series) {
    MeanError out;
    out.samples = static_cast<long>(series.size());
    if (series.empty()) return out;
    double sum = 0.0;
    for (double v : series) sum += v;
    out.mean = sum / static_cast<double>(series.size());
    std::vector<double> blocks = series;
    while (blocks.size() >= 8) {
        const auto n = static_cast<double>(blocks.size());
        double var = 0.0;
        for (double v : blocks) var += (v - out.mean) * (v - out.mean);
        var /= (n - 1.0);
        out.error = std::max(out.error, std::sqrt(var / n));
        std::vector<double> half(blocks.size() / 2);
        for (std::size_t k = 0; k < half.size(); ++k)
            half[k] = 0.5 * (blocks[2 * k] + blocks[2 * k + 1]);
        blocks.swap(half);
    }
    if (series.size() >= 2 && series.size() < 8) { // too short to block: plain estimate
        const auto n = static_cast<double>(series.size());
        double var = 0.0;
        for (double v : series) var += (v - out.mean) * (v - out.mean);
        out.error = std::sqrt(var / (n - 1.0) / n);
    }
    return out;
}

} // namespace granshear
