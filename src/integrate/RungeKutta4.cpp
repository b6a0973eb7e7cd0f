#include "integrate/RungeKutta4.hpp"

namespace granshear {

void RungeKutta4::start(State& s, const Request& request) {
    detail::placeBoundary(s, s, u_, 0.0);
    engine_.evaluate(s, request, result_);
}

void RungeKutta4::step(State& s, const Request& sample) {
    const State s0 = s;
    const std::size_t n = s.size();
    // Stage slopes: dx/dt = v and dv/dt = F/m; stage 1 is the last result.
    std::vector<double> kx[4], ky[4], kvx[4], kvy[4];
    auto slopes = [&](int k, const State& at, const Result& f) {
        kx[k] = at.vx;
        ky[k] = at.vy;
        kvx[k].resize(n);
        kvy[k].resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            kvx[k][i] = f.fx[i] / at.mass[i];
            kvy[k][i] = f.fy[i] / at.mass[i];
        }
    };
    slopes(0, s0, result_);
    const double c[3] = {0.5 * dt_, 0.5 * dt_, dt_};
    for (int k = 1; k < 4; ++k) {
        for (std::size_t i = 0; i < n; ++i) {
            if (s.role[i] != Role::Bulk) continue;
            s.x[i] = s0.x[i] + c[k - 1] * kx[k - 1][i];
            s.y[i] = s0.y[i] + c[k - 1] * ky[k - 1][i];
            s.vx[i] = s0.vx[i] + c[k - 1] * kvx[k - 1][i];
            s.vy[i] = s0.vy[i] + c[k - 1] * kvy[k - 1][i];
        }
        detail::placeBoundary(s, s0, u_, c[k - 1]);
        engine_.evaluate(s, Request{}, stage_);
        slopes(k, s, stage_);
    }
    const double w = dt_ / 6.0;
    for (std::size_t i = 0; i < n; ++i) {
        if (s.role[i] != Role::Bulk) continue;
        s.x[i] = s0.x[i] + w * (kx[0][i] + 2.0 * kx[1][i] + 2.0 * kx[2][i] + kx[3][i]);
        s.y[i] = s0.y[i] + w * (ky[0][i] + 2.0 * ky[1][i] + 2.0 * ky[2][i] + ky[3][i]);
        s.vx[i] = s0.vx[i] + w * (kvx[0][i] + 2.0 * kvx[1][i] + 2.0 * kvx[2][i] + kvx[3][i]);
        s.vy[i] = s0.vy[i] + w * (kvy[0][i] + 2.0 * kvy[1][i] + 2.0 * kvy[2][i] + kvy[3][i]);
    }
    detail::placeBoundary(s, s0, u_, dt_);
    wrapIntoBox(s);
    engine_.evaluate(s, sample, result_); // first stage of the next step
    ++steps_;
}

} // namespace granshear
