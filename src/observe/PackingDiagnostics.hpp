#pragma once
/// \file PackingDiagnostics.hpp
/// What the quench reports about a packing (MODEL.md §2): energy, max force, pressure, mean
/// contact number without rattlers, rattler count, and whether it is jammed at all.

#include "engine/Engine.hpp"

namespace granshear {

struct PackingDiagnostics {
    double energy = 0.0;   ///< potential energy U
    double maxForce = 0.0; ///< max over bulk disks of |F_i|
    /// Static pressure P = (W_xx + W_yy)/(2 Lx Ly) from the bulk virial (MODEL.md §4 counting).
    double pressure = 0.0;
    /// Rattlers (MODEL.md §2): bulk disks with fewer than 3 contacts, removed repeatedly until none
    /// is left (removing one takes a contact from its partners). Boundary disks are held in
    /// place: never rattlers, and contacts with them count.
    long rattlers = 0;
    /// Mean number of contacts per non-rattler bulk disk, counting only contacts with
    /// non-rattlers (bulk or boundary).
    double contactNumber = 0.0;
    /// Set when the packing carries no load: P ≤ 1e-12 ε/σ² (frequent at small N0) or every
    /// disk is a rattler.
    bool unjammed = false;
};

/// Evaluates the state once (engine already prepared) and summarises it. Velocities are
/// ignored: the damping term is left out by evaluating with zero velocities, set for the
/// evaluation and put back after it (not a copy of the state: a million disks are large).
/// `epsilon` (ε of the interaction) scales the pressure below which the packing is unjammed.
PackingDiagnostics diagnosePacking(Engine& engine, State& state, double epsilon = 1.0);

} // namespace granshear
