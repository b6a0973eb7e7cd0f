#pragma once
/// \file Reach.hpp
/// The farthest a disk may be from the box: 2^20 periods (MODEL.md §2b). Image counts are ints
/// and the cell index and the image arithmetic work in box lengths, so a disk farther away is
/// no packing but a corrupt number, and a run that carries one there has failed.
///
/// One rule for both coordinates and both kinds of box: |x| < 2^20 L_x and |y| < 2^20 L_y, and
/// image counts within ±2^20. In a walled box y has no periods, and a bulk disk outside
/// [−h, L_y + h] has left the scene long before (the run's health check and the data-file
/// reader refuse it with their own, nearer bounds); the reach only keeps every number the cell
/// index and the image counts take in range.

#include "core/State.hpp"

#include <cmath>

namespace granshear {

/// Periods a disk may lie or travel away from the box.
inline constexpr int kReachPeriods = 1 << 20;

/// True when an image count (or a whole number of periods) is within the reach.
inline bool imageWithinReach(double k) {
    return std::abs(k) <= kReachPeriods;
}

/// True when the position (x, y) of a state in `box` is within the reach; false for NaN.
inline bool withinReach(double x, double y, const Box& box) {
    return std::abs(x) < kReachPeriods * box.Lx && std::abs(y) < kReachPeriods * box.Ly;
}

} // namespace granshear
