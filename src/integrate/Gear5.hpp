#pragma once
/// \file Gear5.hpp
/// Gear's predictor–corrector for second-order equations with six values (position and its
/// first five scaled derivatives r_k = dt^k/k! d^k x/dt^k), one force evaluation a step.
/// Corrector coefficients (Gear 1971; Allen & Tildesley, table E.2):
/// α = (α0, 251/360, 1, 11/18, 1/6, 1/60) with α0 = 3/16, or 3/20 when forces depend on
/// velocity (damped scenes), as granular codes use.
///
/// Start-up: r3 … r5 are not set to zero (which would leave an O(dt²) global error, the common
/// MD shortcut) but taken from the accelerations at dt, 2dt, 3dt along an RK4 run with steps
/// dt/8, by one-sided differences accurate enough that each r_k is good to O(dt⁶).

#include "integrate/Integrator.hpp"

namespace granshear {

class Gear5 final : public KinematicIntegrator {
public:
    Gear5(Engine& engine, double dt, TopDrive drive)
        : KinematicIntegrator("gear5", engine, dt, drive) {}
    void start(State& state, const Request& request = {}) override;
    void step(State& state, const Request& sample = {}) override;

private:
    double alpha0_ = 3.0 / 16.0;
    /// r[k][2i] and r[k][2i+1]: x and y of disk i, k = 2 … 5 (r0 and r1 live in the state).
    std::vector<double> r_[6];
};

} // namespace granshear
