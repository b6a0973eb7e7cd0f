#pragma once
/// \file CvodeReference.hpp
/// Ground truth for the integrators: the exact equations of motion of a small system (damping
/// with the true velocities) solved by SUNDIALS CVODE (BDF, dense Newton) to tight tolerance.
///
/// The force is not smooth where a contact opens or closes, so every pair (except boundary
/// pairs) contributes a root function g_ij = r_ij² − σ_ij²; CVODE stops at each root and is
/// restarted there, so that no step straddles a kink. Boundary disks are kinematic: bottom
/// fixed, top moving at topVelocity. Meant for up to a few tens of disks (all pairs are roots).

#include "engine/Engine.hpp"

namespace granshear {

struct CvodeOptions {
    double relativeTolerance = 1e-12;
    double absoluteTolerance = 1e-14;
    bool restartAtContacts = true; ///< false: integrate straight through the kinks
};

struct CvodeReport {
    long steps = 0;
    long rhsEvaluations = 0;
    long contactEvents = 0;
};

/// Advances `state` by time T with CVODE. The engine must be prepared for the state.
CvodeReport integrateWithCvode(Engine& engine, State& state, double T, double topVelocity = 0.0,
                               const CvodeOptions& options = {});

} // namespace granshear
