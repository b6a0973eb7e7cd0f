#pragma once
/// \file PairLaw.hpp
/// The physics of one pair, written once for the fast engine (HOOMD-style evaluator).
/// The neighbour loop in CellEngine.cpp owns traversal, images and tallies; this owns the law.
///
/// MODEL.md §1, for r < σ_ij, force on i along r̂_ij = (r_i − r_j)/r:
///   f(r, v_n) = (ε/σ_ij)(1 − r/σ_ij) − b v_n,   v_n = (v_i − v_j)·r̂_ij,
///   V(r)      = (ε/2)(1 − r/σ_ij)².

namespace granshear::cells {

struct SpringDashpot {
    double epsilon; ///< ε
    double damping; ///< b

    // V: a double, or a vector of them (cells/Lanes.hpp) for pairs taken two at a time.

    /// Conservative force magnitude along r̂ (> 0 pushes the disks apart).
    template <class V>
    V spring(V r, V invSigma) const {
        return epsilon * invSigma * (1.0 - r * invSigma);
    }
    /// Damping force along r̂ for normal relative velocity vn.
    template <class V>
    V dashpot(V vn) const {
        return -damping * vn;
    }
    template <class V>
    V energy(V r, V invSigma) const {
        const V overlap = 1.0 - r * invSigma;
        return 0.5 * epsilon * overlap * overlap;
    }
};

} // namespace granshear::cells
