#include "integrate/Gear5.hpp"

#include "integrate/RungeKutta4.hpp"

namespace granshear {

void Gear5::start(State& s, const Request& request) {
    detail::placeBoundary(s, s, u_, 0.0);
    alpha0_ = engine_.velocityDependent() ? 3.0 / 20.0 : 3.0 / 16.0;
    const std::size_t n = s.size();
    // Accelerations a_k at t = k dt, k = 0 … 3, along an accurate RK4 run.
    std::vector<double> a[4];
    auto accelerations = [&](const State& at, const Result& f) {
        std::vector<double> acc(2 * n);
        for (std::size_t i = 0; i < n; ++i) {
            acc[2 * i] = f.fx[i] / at.mass[i];
            acc[2 * i + 1] = f.fy[i] / at.mass[i];
        }
        return acc;
    };
    {
        State probe = s;
        RungeKutta4 rk(engine_, dt_ / 8.0, drive_);
        rk.start(probe);
        a[0] = accelerations(probe, rk.result());
        for (int k = 1; k < 4; ++k) {
            for (int sub = 0; sub < 8; ++sub) rk.step(probe);
            a[k] = accelerations(probe, rk.result());
        }
    }
    for (auto& r : r_) r.assign(2 * n, 0.0);
    const double h = dt_;
    for (std::size_t q = 0; q < 2 * n; ++q) {
        const double a0 = a[0][q], a1 = a[1][q], a2 = a[2][q], a3 = a[3][q];
        const double j = (-11.0 * a0 + 18.0 * a1 - 9.0 * a2 + 2.0 * a3) / (6.0 * h); // a'
        const double sn = (2.0 * a0 - 5.0 * a1 + 4.0 * a2 - a3) / (h * h);           // a''
        const double c = (-a0 + 3.0 * a1 - 3.0 * a2 + a3) / (h * h * h);             // a'''
        r_[2][q] = h * h / 2.0 * a0;
        r_[3][q] = h * h * h / 6.0 * j;
        r_[4][q] = h * h * h * h / 24.0 * sn;
        r_[5][q] = h * h * h * h * h / 120.0 * c;
    }
    engine_.evaluate(s, request, result_);
}

void Gear5::step(State& s, const Request& sample) {
    const State s0 = s;
    const std::size_t n = s.size();
    constexpr double a1 = 251.0 / 360.0, a3 = 11.0 / 18.0, a4 = 1.0 / 6.0, a5 = 1.0 / 60.0;
    // Predict (Taylor series, the Pascal triangle on scaled derivatives).
    std::vector<double> r0(2 * n), r1(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
        if (s.role[i] != Role::Bulk) continue;
        for (int c = 0; c < 2; ++c) {
            const std::size_t q = 2 * i + static_cast<std::size_t>(c);
            const double x = c == 0 ? s.x[i] : s.y[i];
            const double v = dt_ * (c == 0 ? s.vx[i] : s.vy[i]);
            const double r2 = r_[2][q], r3 = r_[3][q], r4 = r_[4][q], r5 = r_[5][q];
            r0[q] = x + v + r2 + r3 + r4 + r5;
            r1[q] = v + 2 * r2 + 3 * r3 + 4 * r4 + 5 * r5;
            r_[2][q] = r2 + 3 * r3 + 6 * r4 + 10 * r5;
            r_[3][q] = r3 + 4 * r4 + 10 * r5;
            r_[4][q] = r4 + 5 * r5;
        }
        s.x[i] = r0[2 * i];
        s.y[i] = r0[2 * i + 1];
        s.vx[i] = r1[2 * i] / dt_;
        s.vy[i] = r1[2 * i + 1] / dt_;
    }
    detail::placeBoundary(s, s0, u_, dt_);
    engine_.evaluate(s, Request{}, result_);
    // Correct with the difference between the evaluated and predicted accelerations.
    for (std::size_t i = 0; i < n; ++i) {
        if (s.role[i] != Role::Bulk) continue;
        for (int c = 0; c < 2; ++c) {
            const std::size_t q = 2 * i + static_cast<std::size_t>(c);
            const double f = c == 0 ? result_.fx[i] : result_.fy[i];
            const double delta = 0.5 * dt_ * dt_ * f / s.mass[i] - r_[2][q];
            r0[q] += alpha0_ * delta;
            r1[q] += a1 * delta;
            r_[2][q] += delta;
            r_[3][q] += a3 * delta;
            r_[4][q] += a4 * delta;
            r_[5][q] += a5 * delta;
        }
        s.x[i] = r0[2 * i];
        s.y[i] = r0[2 * i + 1];
        s.vx[i] = r1[2 * i] / dt_;
        s.vy[i] = r1[2 * i + 1] / dt_;
    }
    wrapIntoBox(s);
    // The predictor's evaluation stands as the result unless the step samples the new state.
    if (sample.any()) engine_.evaluate(s, sample, result_);
    ++steps_;
}

} // namespace granshear
