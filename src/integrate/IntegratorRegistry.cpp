#include "integrate/Gear5.hpp"
#include "integrate/RungeKutta4.hpp"
#include "integrate/VelocityVerlet.hpp"

#include <cmath>
#include <stdexcept>

namespace granshear {

std::vector<std::string> integratorNames() {
    return {"velocity-verlet", "rk4", "gear5"};
}

std::unique_ptr<Integrator> makeIntegrator(const std::string& name, Engine& engine, double dt,
                                           TopDrive drive) {
    if (name == "velocity-verlet") return std::make_unique<VelocityVerlet>(engine, dt, drive);
    if (name == "rk4") return std::make_unique<RungeKutta4>(engine, dt, drive);
    if (name == "gear5") return std::make_unique<Gear5>(engine, dt, drive);
    throw std::invalid_argument("integrator = '" + name +
                                "' is unknown: allowed are velocity-verlet, rk4, gear5");
}

KinematicIntegrator::KinematicIntegrator(const std::string& name, Engine& engine, double dt,
                                         TopDrive drive)
    : name_(name), engine_(engine), dt_(dt), drive_(drive),
      u_(drive.mode == TopDrive::Mode::Velocity ? drive.velocity : 0.0) {
    detail::checkIntegrator(name, dt, drive, false);
}

namespace detail {

void placeBoundary(State& s, const State& start, double u, double h) {
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Bulk) continue;
        const bool top = s.role[i] == Role::Top;
        s.x[i] = start.x[i] + (top ? u * h : 0.0);
        s.imageX[i] = start.imageX[i];
        s.y[i] = start.y[i];
        s.vx[i] = top ? u : 0.0;
        s.vy[i] = 0.0;
    }
}

void checkIntegrator(const std::string& name, double dt, const TopDrive& drive, bool forceOk) {
    if (!(std::isfinite(dt) && dt > 0.0))
        throw std::invalid_argument("dt = " + std::to_string(dt) + " must be finite and > 0");
    if (drive.mode == TopDrive::Mode::Force && !forceOk)
        throw std::invalid_argument("integrator '" + name +
                                    "' moves boundaries kinematically: shear mode force needs "
                                    "velocity-verlet");
}

} // namespace detail
} // namespace granshear
