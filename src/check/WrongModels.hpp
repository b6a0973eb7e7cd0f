#pragma once
/// \file WrongModels.hpp
/// The wrong models `check` measures its own power with (issue 22 §1): mutation testing of the
/// gate. Each is granshear's model with one mistake another code could make; evaluated on the
/// same frames, the change it makes to each compared quantity says whether the comparison, at
/// its tolerances, would have caught a code with exactly that mistake.
///
/// The model (MODEL.md §1): force on i from j along r̂_ij, for r < σ_ij,
///   F = (ε/σ_ij)(1 − r/σ_ij) − b v_n = k_ij (σ_ij − r) − b v_n,  k_ij = ε/σ_ij²,
///   V = (ε/2)(1 − r/σ_ij)²,  v_n = (v_i − v_j)·r̂_ij,
/// boundary–boundary pairs excluded, bulk–boundary pairs counted half in the bulk virial.
/// Here it is written out a third time, per pair and plainly, with each mistake as a switch:
/// only the differences between a wrong model and this right one are used.

#include "check/FramePairs.hpp"
#include "engine/Engine.hpp"

#include <string>
#include <vector>

namespace granshear {

enum class WrongModel {
    Zero,           ///< every force zero (and the energy)
    Sign,           ///< every force's sign flipped
    Epsilon,        ///< ε ×(1 + 1e-3) for every pair
    KSmallSmall,    ///< k ×(1 + 1e-3) for small–small bulk pairs
    KSmallLarge,    ///< ... small–large bulk pairs
    KLargeLarge,    ///< ... large–large bulk pairs
    KBulkBoundary,  ///< ... bulk–boundary pairs
    KGeometric,     ///< small–large k = √(k_ss k_ll): LAMMPS's mixing without `pair_coeff 1 2`
    SigmaGeometric, ///< small–large σ_ij = √(σ_s σ_l)
    NoDamping,      ///< b = 0
    HalfDamping,    ///< b/2 (LAMMPS `damping mass_velocity` with unit masses)
    DensityMasses,  ///< the half-step rebuild with masses of density-1 spheres, (4π/3)(d/2)³
    HalfStep,       ///< the half-step velocity rebuild left out (or, without one, made)
    ContactAtSigma, ///< a contact test r ≤ σ_ij instead of r < σ_ij
    BoundaryPairs,  ///< boundary–boundary pairs not excluded
    BulkVirialWhole ///< bulk–boundary pairs counted whole in the bulk virial
};
constexpr int kWrongModels = 16;

struct WrongModelInfo {
    WrongModel model;
    const char* name;        ///< JSON key: "zero", "sign", ...
    const char* description; ///< for the table
};
const std::vector<WrongModelInfo>& wrongModels(); ///< in the enum's order
/// One model's entry of wrongModels().
inline const WrongModelInfo& wrongModel(WrongModel m) {
    return wrongModels()[static_cast<std::size_t>(m)];
}

/// The springs of class c scaled by (1 + kWrongFactor) is WrongModel KSmallSmall + c.
constexpr double kWrongFactor = 1e-3;

/// What the wrong models need to know about one frame.
struct ModelFrame {
    const State* state = nullptr; ///< as granshear evaluated it (velocities the forces saw)
    const std::vector<FramePair>* pairs = nullptr;
    Interaction interaction;
    /// The other code's per-disk forces the half-step rebuild used (empty: none given).
    const std::vector<double>* fx = nullptr;
    const std::vector<double>* fy = nullptr;
    double rebuildDt = 0.0; ///< dt of the half-step rebuild made for this frame (0: none)
    double sceneDt = 0.0;   ///< dt of the rebuild HalfStep makes where none was made
    bool afterStep = false; ///< the velocities come after a step (a rebuild applies to them)
};

/// The wrong model's answer minus the right model's, for every quantity `check` compares, in a
/// Result's fields (fx, fy, potentialEnergy, virialAll, virialBulk, the wall forces).
Result modelChange(WrongModel m, const ModelFrame& f);

/// Why a wrong model cannot change anything at this frame, whatever is compared ("" when it can).
std::string cannotChange(WrongModel m, const ModelFrame& f);

} // namespace granshear
