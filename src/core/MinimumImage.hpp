#pragma once
/// \file MinimumImage.hpp
/// The separation rule of a box, written once for the fast code: x always periodic, y periodic
/// unless the box is walled (then the plain difference). Used by the cell engine, its neighbour
/// list, the CVODE reference and State; reference/ keeps its own d − L·round(d/L) on purpose,
/// as the independent check, and both are tested against a search over the 9 images.

#include "core/InstructionSet.hpp"
#include "core/State.hpp"

namespace granshear {

/// d − L·k with k the integer nearest d/L: the separation to the nearest image.
/// Rounds with the 1.5·2^52 trick (exact for |d/L| < 2^51), which is branch-free and needs no
/// library call; it differs from std::round only at exact half-periods, where no pair can
/// interact in a box at least 2 σ_ij,max long, so the result equals the reference engine's
/// d − L·round(d/L) bit for bit wherever it matters.
/// V is a double or a GCC vector of doubles (each lane rounded alike, the same bits). Always
/// inlined, as are Separation's: a vector of four doubles passed to an out-of-line copy compiled
/// without AVX would cross an AVX2 caller's call in another ABI (the sanitizer build's -O1 does
/// not inline on its own).
template <class V>
GRANSHEAR_INLINE inline V nearestImage(V d, double L, double invL) {
    constexpr double magic = 6755399441055744.0; // 1.5 * 2^52
    const V k = (d * invL + magic) - magic;
    return d - L * k;
}

/// r_i − r_j to the nearest image of a box (differences of positions in, separations out).
class Separation {
public:
    explicit Separation(const Box& box)
        : Lx_(box.Lx), Ly_(box.Ly), invLx_(1.0 / box.Lx), invLy_(1.0 / box.Ly),
          periodicY_(box.periodicY) {}
    template <class V>
    GRANSHEAR_INLINE V dx(V d) const {
        return nearestImage(d, Lx_, invLx_);
    }
    double dy(double d) const { return periodicY_ ? nearestImage(d, Ly_, invLy_) : d; }
    /// dy with the y rule fixed at compile time, for pair loops specialised on it.
    template <bool Walled, class V>
    GRANSHEAR_INLINE V dyFor(V d) const {
        if constexpr (Walled)
            return d;
        else
            return nearestImage(d, Ly_, invLy_);
    }

private:
    double Lx_, Ly_, invLx_, invLy_;
    bool periodicY_;
};

} // namespace granshear
