#pragma once
/// \file Minimizer.hpp
/// Energy minimisation of the bulk disks (boundary disks stay put): conjugate gradient
/// (Polak–Ribière with a line search, as the paper), L-BFGS and FIRE. Each zeroes all velocities
/// first, so that the damping force plays no part, and leaves them zero.
/// The engine must already be prepared for the state.

#include "engine/Engine.hpp"

#include <string>
#include <vector>

namespace granshear {

struct MinimizeOptions {
    /// Converged when max_i |F_i| over bulk disks is below this (force units ε/σ).
    double forceTolerance = 1e-12;
    long maxIterations = 1000000;
    /// FIRE's time steps are in this unit: the stiffest contact's τ = √(m_min d_min² / ε), so
    /// that a stiff scene does not fling its disks on the first step.
    double timeUnit = 1.0;
};

struct MinimizeReport {
    std::string method;
    bool converged = false;
    long iterations = 0; ///< CG: line searches; FIRE: MD steps
    long forceEvaluations = 0;
    double seconds = 0.0;  ///< wall clock (set by the preparation protocol)
    double energy = 0.0;   ///< final potential energy
    double maxForce = 0.0; ///< final max_i |F_i| over bulk disks (NaN when one is not finite)
    /// Energy, forces and positions finite at the end; false: the minimiser diverged.
    bool finite = true;
    /// CG only: the energy after each accepted step (energies[0] is the start). Each is at most
    /// its predecessor plus 1e-12 of it, the allowance for round-off in a sum over pairs.
    std::vector<double> energies;
};

/// Both stop on SIGINT/SIGTERM/SIGHUP once catchInterrupts() is installed, throwing
/// Interrupted (core/Interrupt.hpp): a half-quenched packing is of no use to anyone.
MinimizeReport minimizeConjugateGradient(Engine& engine, State& state,
                                         const MinimizeOptions& options = {});
MinimizeReport minimizeFire(Engine& engine, State& state, const MinimizeOptions& options = {});
MinimizeReport minimizeLbfgs(Engine& engine, State& state, const MinimizeOptions& options = {});

} // namespace granshear
