#include "integrate/VelocityVerlet.hpp"

#include <cmath>
#include <stdexcept>

namespace granshear {

VelocityVerlet::VelocityVerlet(Engine& engine, double dt, TopDrive drive)
    : engine_(engine), dt_(dt), drive_(drive) {
    if (!(std::isfinite(dt) && dt > 0.0))
        throw std::invalid_argument("dt = " + std::to_string(dt) + " must be finite and > 0");
}

void VelocityVerlet::start(State& s, const Request& request) {
    topMass_ = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] == Role::Top) topMass_ += s.mass[i];
    if (drive_.mode == TopDrive::Mode::Force && topMass_ == 0.0)
        throw std::invalid_argument(
            "shear mode force needs top boundary disks: the scene has none");
    topVelocity_ = drive_.mode == TopDrive::Mode::Fixed ? 0.0 : drive_.velocity;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Bulk) continue;
        s.vx[i] = s.role[i] == Role::Top ? topVelocity_ : 0.0;
        s.vy[i] = 0.0;
    }
    engine_.evaluate(s, request, result_);
}

void VelocityVerlet::halfKick(State& s) {
    const double h = 0.5 * dt_;
    double topForce = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Bulk) {
            s.vx[i] += h * result_.fx[i] / s.mass[i];
            s.vy[i] += h * result_.fy[i] / s.mass[i];
        } else if (s.role[i] == Role::Top) {
            topForce += result_.fx[i];
        }
    }
    if (drive_.mode != TopDrive::Mode::Force) return;
    topVelocity_ += h * (drive_.force + topForce) / topMass_;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] == Role::Top) s.vx[i] = topVelocity_;
}

void VelocityVerlet::step(State& s, const Request& sample) {
    halfKick(s);
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Bottom) continue;
        s.x[i] += dt_ * s.vx[i]; // top disks: vx = topVelocity, vy = 0
        s.y[i] += dt_ * s.vy[i];
    }
    wrapIntoBox(s);
    engine_.evaluate(s, sample, result_);
    halfKick(s);
    ++steps_;
}

} // namespace granshear
