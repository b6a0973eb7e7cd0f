#pragma once
/// \file VelocityVerlet.hpp
/// Velocity Verlet with LAMMPS fix nve semantics (MODEL.md §3): half kick, drift, forces
/// (velocity-dependent damping sees the half-step velocities), half kick.
///
/// Walled scenes: bottom boundary disks stay fixed with zero velocity; the top boundary moves
/// as one rigid body along x, at a set velocity u or under a constant total force F0 with
/// M dU/dt = F0 + Σ_{i∈top} F_x,i (M = total top mass; boundary pairs never interact, so the
/// sum is the force from the bulk). Its y stays fixed.

#include "integrate/Integrator.hpp"

#include <functional>
#include <vector>

namespace granshear {

/// Energy bookkeeping of a run (MODEL.md §3: work = dissipation + ΔE): with E = K_bulk + U,
/// dE/dt = P_damp − U F_top,x, so the top boundary does work W = −∫ U F_top,x dt on the bulk
/// and damping removes D = −∫ P_damp dt ≥ 0. Both by the trapezoid rule over each step.
/// A velocity constraint (the linear profile) also does work: the change of bulk kinetic
/// energy it makes, summed over steps.
struct EnergyBudget {
    double workByTop = 0.0;
    double dissipated = 0.0;
    double workByConstraint = 0.0;
    double workSupplied() const { return workByTop + workByConstraint; }
};

class VelocityVerlet final : public Integrator {
public:
    /// Applied to the state after the final half kick of every step, with the top's velocity.
    using Constraint = std::function<void(State&, double topVelocity)>;

    /// The engine must already be prepared for the state that start() receives.
    VelocityVerlet(Engine& engine, double dt, TopDrive drive = {});

    /// Sets boundary velocities from the drive and computes the forces of the current state.
    std::string name() const override { return "velocity-verlet"; }
    void start(State& state, const Request& request = {}) override;
    /// Advances one step; `sample` is what the force evaluation at the new positions tallies.
    /// The engine is told how far the drift moved the disks at most (Request::movedAtMost), so
    /// between the engine's evaluations the positions must change by step() alone (after any
    /// other move: start(), or the engine's reordered() as a permutation calls it).
    void step(State& state, const Request& sample = {}) override;

    /// Everything besides the state that the next step depends on, for checkpoints: the last
    /// forces (their damping part saw half-step velocities, so they cannot be recomputed from
    /// the state), the top's velocity, the step count and the energy budget.
    struct Memory {
        Result result;
        double topVelocity = 0.0;
        long steps = 0;
        EnergyBudget budget;
    };
    /// Throws std::logic_error while a final half kick is deferred (settle() first).
    Memory memory() const;
    /// Continue from a checkpoint instead of start(): the state must be the one saved with it.
    void resume(const State& state, const Memory& m);

    /// After the caller permuted the disks (permute(state, order)): the last forces follow them.
    void reordered(const State& state, const Permutation& order);

    void setConstraint(Constraint c) { constraint_ = std::move(c); }
    /// Leave each step's final half kick to the next step, which then does it with its own first
    /// half kick and the drift in one pass over the disks instead of three: each disk's operations
    /// and their order are unchanged, so are the bits. Until settle(), the velocities (the top's
    /// too) are the half step's; the forces and positions are the step's.
    void deferFinalKick(bool on) { defer_ = on; }
    /// Does a deferred final half kick (and the constraint after it); nothing when none is due.
    /// Call it before anything reads the velocities, topVelocity(), energyBudget() or memory().
    void settle(State& state);
    /// Track the energy budget: every force evaluation then also tallies the damping power.
    void trackEnergy(bool on) { trackEnergy_ = on; }
    const EnergyBudget& energyBudget() const { return budget_; }

    const Result& result() const override { return result_; }
    double dt() const override { return dt_; }
    long steps() const override { return steps_; }
    double topVelocity() const { return topVelocity_; }

private:
    /// Half kick of the bulk (and of the top in force mode); returns the x force on the top.
    double halfKick(State& state);
    /// The x force on the top from the last evaluation.
    double topForce() const;
    /// The top's half kick under a constant force (nothing in another drive), its disks' vx set.
    void kickTop(State& state, double topForce);
    /// The final half kick of the step and the constraint after it.
    void finalKick(State& state);
    /// The top's mass, its disks, and each disk's half-kick factor (dt/2)/m (0 off the bulk).
    void measure(const State& state);
    Request withBudget(Request r) const {
        r.dissipation = r.dissipation || trackEnergy_;
        return r;
    }

    Engine& engine_;
    double dt_;
    TopDrive drive_;
    Result result_;
    double topVelocity_ = 0.0;
    double topMass_ = 0.0;
    std::vector<double> kick_;
    std::vector<std::size_t> top_;
    Constraint constraint_;
    bool trackEnergy_ = false;
    bool defer_ = false;   ///< deferFinalKick
    bool pending_ = false; ///< a deferred final half kick is due
    EnergyBudget budget_;
    long steps_ = 0;
};

} // namespace granshear
