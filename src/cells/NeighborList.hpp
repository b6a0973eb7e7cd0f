#pragma once
/// \file NeighborList.hpp
/// Cell list + Verlet (half) neighbour list with a skin, O(N) in time and memory.
///
/// At each build the disks are binned into cells at least (σ_ij,max + skin) wide. Each listed
/// pair i < j (the caller's indices) is closer than σ_ij + skin at the build; the list stays valid
/// until some disk has moved more than skin/2 (unwrapped) from where it was then. Pairs of two
/// boundary disks are never listed. The periodic image is not stored: the force loop takes the
/// nearest image of every listed pair, so disks may cross the box edge between builds.

#include "core/State.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace granshear::cells {

class NeighborList {
public:
    void build(const State& state, double skin);
    /// True when some disk has moved more than skin/2 since the last build.
    bool stale(const State& state) const;

    /// CSR list: the partners j > i of disk i are partners[first[i] .. first[i+1]), ascending.
    const std::vector<std::uint32_t>& first() const { return first_; }
    const std::vector<std::uint32_t>& partners() const { return partners_; }
    long builds() const { return builds_; }
    /// The positions (x, y, imageX, imageY per disk) the list was last built from: building
    /// again from them reproduces the list exactly.
    std::vector<double> anchor() const { return anchor_; }
    void resetBuildCount() { builds_ = 0; }
    void setBuildCount(long n) { builds_ = n; }

private:
    std::vector<std::uint32_t> order_, first_, partners_;        // order_: disks sorted by cell
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs_; // build scratch
    std::vector<double> x0_, y0_; // unwrapped positions at the last build (original order)
    std::vector<double> anchor_;
    std::vector<std::uint32_t> cellStart_, cellOf_;
    double skin_ = 0.0;
    long builds_ = 0;
};

} // namespace granshear::cells
