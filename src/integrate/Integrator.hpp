#pragma once
/// \file Integrator.hpp
/// One interface for every time integrator, each usable with any engine. Velocity Verlet is the
/// integrator of record (MODEL.md §3); the others exist for the work–precision study (issue 4).
///
/// Boundary disks are kinematic in every integrator: the bottom stays fixed and the top moves
/// at the drive's velocity. The force-driven top (a dynamic rigid body) is velocity Verlet's
/// alone; the others refuse it.

#include "engine/Engine.hpp"

#include <memory>
#include <string>
#include <vector>

namespace granshear {

/// How the top boundary of a walled scene moves.
struct TopDrive {
    enum class Mode { Fixed, Velocity, Force };
    Mode mode = Mode::Fixed;
    double velocity = 0.0; ///< u (Velocity mode); the starting velocity in Force mode
    double force = 0.0;    ///< F0, total x force applied to the top boundary (Force mode)
};

class Integrator {
public:
    virtual ~Integrator() = default;
    virtual std::string name() const = 0;
    /// Sets boundary velocities from the drive and computes the forces of the current state.
    virtual void start(State& state, const Request& request = {}) = 0;
    /// Advances one step; `sample` is what the result at the new state must tally.
    virtual void step(State& state, const Request& sample = {}) = 0;
    /// The last evaluation; after a step that sampled, it is the evaluation at the new state.
    virtual const Result& result() const = 0;
    virtual double dt() const = 0;
    virtual long steps() const = 0;
    double time() const { return static_cast<double>(steps()) * dt(); }
};

/// Common ground of the integrators that move boundaries kinematically (RK4, Gear): the
/// engine, the step, the top's velocity, the last result and the step count.
class KinematicIntegrator : public Integrator {
public:
    std::string name() const override { return name_; }
    const Result& result() const override { return result_; }
    double dt() const override { return dt_; }
    long steps() const override { return steps_; }

protected:
    KinematicIntegrator(const std::string& name, Engine& engine, double dt, TopDrive drive);
    std::string name_;
    Engine& engine_;
    double dt_;
    TopDrive drive_;
    double u_; ///< top velocity (0 unless the drive is Velocity)
    Result result_;
    long steps_ = 0;
};

/// "velocity-verlet", "rk4" or "gear5"; the engine must already be prepared.
std::unique_ptr<Integrator> makeIntegrator(const std::string& name, Engine& engine, double dt,
                                           TopDrive drive = {});
std::vector<std::string> integratorNames();

namespace detail {
/// Boundary disks at time offset h from `start`: top x advanced by u h (velocity u), bottom
/// fixed, both with zero y velocity. Shared by the multi-stage integrators.
void placeBoundary(State& s, const State& start, double u, double h);
/// Throws unless dt is finite and positive and the drive is kinematic (or velocity Verlet's).
void checkIntegrator(const std::string& name, double dt, const TopDrive& drive, bool forceOk);
} // namespace detail

} // namespace granshear
