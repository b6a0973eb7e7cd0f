#pragma once
/// \file TestState.hpp
/// A state that discriminates (issue 23 §2): a scene's packing made into a state on which
/// per-disk forces alone catch every force-law wrong model of `check` (check/WrongModels.hpp).
/// A quenched packing cannot: its net forces are round-off under granshear's law and under any
/// law that differs from it by a factor. So the packing's positions are jittered by a stated
/// fraction of the small diameter (unbalancing every disk), velocities of a stated r.m.s. are
/// drawn (so damping shows), and a few touching pairs are set within 1e-12 of contact (where a
/// code's contact test and its rounding near σ_ij show). The state is then judged with its own
/// forces, and refused if any force-law model would go uncaught on it.
///
/// Masses and the half-step rebuild show only in a frame after a step, and roles only through
/// the wall forces: those need the other code's own step (src/check/README.md).

#include "check/Check.hpp"
#include "protocols/Preparation.hpp"

#include <cstdint>

namespace granshear {

struct TestStateOptions {
    double jitter = 0.05;   ///< positions move uniformly within this × σ_small
    double speed = 0.01;    ///< r.m.s. of each bulk velocity component (σ/τ)
    std::uint64_t seed = 1; ///< jitter, velocities and the near-contact pairs
    int nearContact = 4;    ///< touching pairs set to r = σ_ij (1 − 1e-12)
};

struct TestState {
    PreparedPacking packing;           ///< the state (velocities set) and its geometry
    CheckVerdict power;                ///< the state judged with its own per-disk forces
    std::vector<WrongModel> mustCatch; ///< the force-law models it was required to catch
};

/// The force-law wrong models per-disk forces must catch on a scene's state: every model but
/// those that need a frame after a step (masses, half step), values (boundary pairs, the bulk
/// virial's weight) or an exact contact; damping only where the scene is damped, bulk-boundary
/// springs only where it is walled.
std::vector<WrongModel> forceLawModels(const Scene& scene);

/// Throws std::invalid_argument naming the first option outside its allowed range.
void checkTestStateOptions(const TestStateOptions& options);

/// Throws std::invalid_argument naming the option and its allowed range, or, when a force-law
/// model would go uncaught, the model and what to change (more jitter, more speed).
TestState discriminatingState(const Scene& scene, const TestStateOptions& options);

} // namespace granshear
