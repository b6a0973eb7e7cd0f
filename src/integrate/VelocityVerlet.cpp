#include "integrate/VelocityVerlet.hpp"

#include <cmath>
#include <stdexcept>

namespace granshear {

VelocityVerlet::VelocityVerlet(Engine& engine, double dt, TopDrive drive)
    : engine_(engine), dt_(dt), drive_(drive) {
    detail::checkIntegrator(name(), dt, drive, true);
}

void VelocityVerlet::measureTop(const State& s) {
    topMass_ = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] == Role::Top) topMass_ += s.mass[i];
    if (drive_.mode == TopDrive::Mode::Force && topMass_ == 0.0)
        throw std::invalid_argument(
            "shear mode force needs top boundary disks: the scene has none");
}

void VelocityVerlet::resume(const State& s, const Memory& m) {
    measureTop(s);
    result_ = m.result;
    topVelocity_ = m.topVelocity;
    steps_ = m.steps;
    budget_ = m.budget;
}

void VelocityVerlet::start(State& s, const Request& request) {
    measureTop(s);
    topVelocity_ = drive_.mode == TopDrive::Mode::Fixed ? 0.0 : drive_.velocity;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Bulk) continue;
        s.vx[i] = s.role[i] == Role::Top ? topVelocity_ : 0.0;
        s.vy[i] = 0.0;
    }
    engine_.evaluate(s, withBudget(request), result_);
}

double VelocityVerlet::halfKick(State& s) {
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
    if (drive_.mode != TopDrive::Mode::Force) return topForce;
    topVelocity_ += h * (drive_.force + topForce) / topMass_;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] == Role::Top) s.vx[i] = topVelocity_;
    return topForce;
}

void VelocityVerlet::step(State& s, const Request& sample) {
    const double power0 = result_.dampingPower;
    const double topForce0 = halfKick(s);
    const double u = topVelocity_; // the top moves at this velocity during the drift
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Bottom) continue;
        s.x[i] += dt_ * s.vx[i]; // top disks: vx = topVelocity, vy = 0
        s.y[i] += dt_ * s.vy[i];
    }
    wrapIntoBox(s);
    engine_.evaluate(s, withBudget(sample), result_);
    const double topForce1 = halfKick(s);
    if (constraint_) {
        auto bulkKinetic = [&s] {
            double k = 0.0;
            for (std::size_t i = 0; i < s.size(); ++i)
                if (s.role[i] == Role::Bulk)
                    k += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
            return k;
        };
        const double before = trackEnergy_ ? bulkKinetic() : 0.0;
        constraint_(s, topVelocity_);
        if (trackEnergy_) budget_.workByConstraint += bulkKinetic() - before;
    }
    if (trackEnergy_) {
        budget_.workByTop -= u * dt_ * 0.5 * (topForce0 + topForce1);
        budget_.dissipated -= dt_ * 0.5 * (power0 + result_.dampingPower);
    }
    ++steps_;
}

} // namespace granshear
