#pragma once
/// \file MinimumImage.hpp
/// Nearest periodic image of a separation, for the fast engine's inner loops.

namespace granshear {

/// d − L·k with k the integer nearest d/L: the separation to the nearest image.
/// Rounds with the 1.5·2^52 trick (exact for |d/L| < 2^51), which is branch-free and needs no
/// library call; it differs from std::round only at exact half-periods, where no pair can
/// interact in a box at least 2 σ_ij,max long, so the result equals the reference engine's
/// d − L·round(d/L) bit for bit wherever it matters.
inline double nearestImage(double d, double L, double invL) {
    constexpr double magic = 6755399441055744.0; // 1.5 * 2^52
    const double k = (d * invL + magic) - magic;
    return d - L * k;
}

} // namespace granshear
