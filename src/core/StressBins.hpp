#pragma once
/// \file StressBins.hpp
/// The horizontal bins of the bulk (MODEL.md §4, width w = bin_width), in the layer below both of
/// their users: the stress (velocities relative to a bin's mean) and the linear-profile
/// constraint (a bin's mean v_x set to the linear profile).

#include "core/State.hpp"

#include <cmath>
#include <cstdint>

#include <vector>

namespace granshear {

/// Horizontal bins of width w over [0, L_y): n = ⌈L_y/w⌉, the last one narrower. A bulk disk
/// outside [0, L_y) counts in the nearest bin.
class StressBins {
public:
    /// At most this many bins: a narrower w would make profiles of empty bins (and ⌈L_y/w⌉
    /// can overflow an int).
    static constexpr double kMaxBins = 1e6;
    static double minWidth(double Ly) { return Ly / kMaxBins; }
    StressBins(double Ly, double width); // throws std::invalid_argument beyond kMaxBins
    int count() const { return n_; }
    int binOf(double y) const {
        // Compared as a double: a disk far outside [0, L_y) must not overflow the int, and a NaN
        // (a run about to be failed) lands in bin 0.
        const double b = std::floor(y / w_);
        return b > 0.0 ? (b < n_ - 1 ? static_cast<int>(b) : n_ - 1) : 0;
    }
    double lower(int b) const { return b * w_; }
    double height(int b) const { return b + 1 < n_ ? w_ : Ly_ - (n_ - 1) * w_; }

private:
    double Ly_, w_;
    int n_;
};

/// Means over the bulk disks of each bin (zero for an empty bin), and each disk's bin: a sample's
/// passes over the bins reuse it rather than divide again.
struct BinMeans {
    std::vector<double> vx, vy, y;
    std::vector<long> count;
    std::vector<std::int32_t> binOfDisk; ///< per disk: its bin if bulk, else -1
};
BinMeans bulkBinMeans(const State& s, const StressBins& bins);
/// The same into `out`, whose buffers are reused (a run samples thousands of times).
void bulkBinMeans(const State& s, const StressBins& bins, BinMeans& out);

} // namespace granshear
