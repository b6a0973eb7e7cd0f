#pragma once
/// \file RungeKutta4.hpp
/// The classical fourth-order Runge–Kutta method on (x, v) of the bulk disks: four force
/// evaluations a step, the last one (at the new state) reused as the first of the next step.
/// Damping sees each stage's own velocities, so the scheme stays fourth order for smooth motion.

#include "integrate/Integrator.hpp"

namespace granshear {

class RungeKutta4 final : public KinematicIntegrator {
public:
    RungeKutta4(Engine& engine, double dt, TopDrive drive)
        : KinematicIntegrator("rk4", engine, dt, drive) {}
    void start(State& state, const Request& request = {}) override;
    void step(State& state, const Request& sample = {}) override;

private:
    Result stage_;
};

} // namespace granshear
