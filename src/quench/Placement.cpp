#include "quench/Placement.hpp"

#include "core/Random.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace granshear {

double meanDiskArea(double sizeRatio) {
    return 0.25 * std::numbers::pi * 0.5 * (1.0 + sizeRatio * sizeRatio);
}

double squareSideFor(std::size_t n, double phi, double sizeRatio) {
    if (!(std::isfinite(phi) && phi > 0.0))
        throw std::invalid_argument("phi = " + std::to_string(phi) + " must be finite and > 0");
    return std::sqrt(static_cast<double>(n) * meanDiskArea(sizeRatio) / phi);
}

State randomPlacement(std::size_t n, const Box& box, std::uint64_t seed, double sizeRatio) {
    if (n < 2) throw std::invalid_argument("N = " + std::to_string(n) + " must be >= 2");
    if (!(std::isfinite(sizeRatio) && sizeRatio >= 1.0))
        throw std::invalid_argument("size_ratio = " + std::to_string(sizeRatio) +
                                    " must be finite and >= 1");
    Random rng(seed);
    std::vector<double> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = rng.uniform(0.0, box.Lx);
        y[i] = rng.uniform(0.0, box.Ly);
    }
    // Stored so that memory order follows space: strips 16 wide in x, each in bands of
    // height 2 from the bottom up, by x within a band. A disk's neighbours are then a few dozen
    // disks away in memory whatever the box size (within a strip), which keeps the pair loop
    // in the first-level cache.
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    const auto key = [&](std::size_t i) {
        return std::pair{std::floor(x[i] / 16.0), std::floor(y[i] / 2.0)};
    };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return key(a) != key(b) ? key(a) < key(b) : x[a] < x[b];
    });
    State s;
    s.box = box;
    for (std::size_t i : order) s.addDisk(x[i], y[i], i < n / 2 ? 1.0 : sizeRatio);
    return s;
}

void randomVelocities(State& s, double rms, std::uint64_t seed) {
    Random rng(seed);
    for (std::size_t i = 0; i < s.size(); ++i) {
        s.vx[i] = rms * rng.normal();
        s.vy[i] = rms * rng.normal();
    }
}

double packingFraction(const State& s) {
    double area = 0.0;
    for (double d : s.diameter) area += 0.25 * std::numbers::pi * d * d;
    return area / (s.box.Lx * s.box.Ly);
}

} // namespace granshear
