#pragma once
/// \file VelocityVerlet.hpp
/// Velocity Verlet with LAMMPS fix nve semantics (SPEC §3): half kick, drift, forces
/// (velocity-dependent damping sees the half-step velocities), half kick.
///
/// Walled scenes: bottom boundary disks stay fixed with zero velocity; the top boundary moves
/// as one rigid body along x, at a set velocity u or under a constant total force F0 with
/// M dU/dt = F0 + Σ_{i∈top} F_x,i (M = total top mass; boundary pairs never interact, so the
/// sum is the force from the bulk). Its y stays fixed.

#include "engine/Engine.hpp"

namespace granshear {

/// How the top boundary of a walled scene moves.
struct TopDrive {
    enum class Mode { Fixed, Velocity, Force };
    Mode mode = Mode::Fixed;
    double velocity = 0.0; ///< u (Velocity mode); the starting velocity in Force mode
    double force = 0.0;    ///< F0, total x force applied to the top boundary (Force mode)
};

class VelocityVerlet {
public:
    /// The engine must already be prepared for the state that start() receives.
    VelocityVerlet(Engine& engine, double dt, TopDrive drive = {});

    /// Sets boundary velocities from the drive and computes the forces of the current state.
    void start(State& state, const Request& request = {});
    /// Advances one step; `sample` is what the force evaluation at the new positions tallies.
    void step(State& state, const Request& sample = {});

    const Result& result() const { return result_; }
    double dt() const { return dt_; }
    double time() const { return static_cast<double>(steps_) * dt_; }
    long steps() const { return steps_; }
    double topVelocity() const { return topVelocity_; }

private:
    void halfKick(State& state);

    Engine& engine_;
    double dt_;
    TopDrive drive_;
    Result result_;
    double topVelocity_ = 0.0;
    double topMass_ = 0.0;
    long steps_ = 0;
};

} // namespace granshear
