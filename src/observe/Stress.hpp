#pragma once
/// \file Stress.hpp
/// The bulk stress of MODEL.md §4 and the wall stresses, from one evaluation with the virial.
///
/// Σ = −(1/(L_x L_y)) [ Σ_i m δv_x,i δv_y,i + W_xy ], i over bulk disks, δv_i the velocity minus
/// its stress bin's mean, W the bulk virial (bulk–boundary pairs count half). Σ > 0 when the top
/// moves in +x. Top wall stress = −F_x(top, from bulk)/L_x, bottom = +F_x(bottom, from bulk)/L_x.

#include "core/StressBins.hpp"
#include "engine/Engine.hpp"

#include <string>
#include <vector>

namespace granshear {

struct StressSample {
    double sigma = 0.0;      ///< bulk shear stress Σ (MODEL.md §4)
    double sigmaYX = 0.0;    ///< the same with W_yx (must equal Σ)
    double pressure = 0.0;   ///< (K_xx + K_yy + W_xx + W_yy)/(2 L_x L_y), profile-subtracted K
    double topWall = 0.0;    ///< −F_x(top from bulk)/L_x
    double bottomWall = 0.0; ///< +F_x(bottom from bulk)/L_x
    double kinetic = 0.0;    ///< Σ_bulk ½ m v² (not profile-subtracted)
    double potential = 0.0;
    long contacts = 0;
};

/// `r` must come from an evaluation of `s` that requested the virial and energy.
StressSample measureStress(const State& s, const Result& r, const StressBins& bins);
/// The same with the bins' means of `s` at hand (bulkBinMeans(s, bins)).
StressSample measureStress(const State& s, const Result& r, const BinMeans& means);

/// Mean unwrapped x of the top boundary's disks (σ): its displacement / L_y is the strain.
double topBoundaryX(const State& s);
/// Σ_bulk ½ m v² (ε), not profile-subtracted.
double bulkKinetic(const State& s);

/// Time averages per stress bin over the sampled window: ⟨v_x⟩(y), φ(y) (disk areas by centre)
/// and σ_xy(y) = −(Σ_{i∈b} m δv_x δv_y + W_i,xy)/(L_x w_b).
class ProfileAccumulator {
public:
    explicit ProfileAccumulator(const StressBins& bins);
    /// `r` must carry diskVirialXY; `means` is bulkBinMeans(s, bins).
    void add(const State& s, const Result& r, const BinMeans& means);
    long samples() const { return samples_; }
    std::string csv() const;
    /// The running sums and the sample count, for checkpoints; restore() takes them back and
    /// throws std::invalid_argument when they are not this accumulator's.
    std::vector<double> save() const;
    void restore(const std::vector<double>& saved);

private:
    std::vector<double> vx, phi, sigmaXY; ///< running sums
    StressBins bins_;
    long samples_ = 0;
};

} // namespace granshear
