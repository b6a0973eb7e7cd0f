#include "quench/Minimizer.hpp"

#include "core/Interrupt.hpp"
#include "core/Threads.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>

namespace granshear {

namespace {

/// The energy landscape over the bulk disks' coordinates q = (x_0, y_0, x_1, y_1, …).
class Landscape {
public:
    Landscape(Engine& engine, State& state) : engine_(engine), s_(state) {
        for (std::size_t i = 0; i < s_.size(); ++i) {
            s_.vx[i] = s_.vy[i] = 0.0;
            if (s_.role[i] == Role::Bulk) mobile_.push_back(i);
        }
    }
    std::size_t dofs() const { return 2 * mobile_.size(); }
    void get(std::vector<double>& q) const {
        q.resize(dofs());
        for (std::size_t k = 0; k < mobile_.size(); ++k) {
            q[2 * k] = s_.x[mobile_[k]];
            q[2 * k + 1] = s_.y[mobile_[k]];
        }
    }
    void set(const std::vector<double>& q) {
        for (std::size_t k = 0; k < mobile_.size(); ++k) {
            s_.x[mobile_[k]] = q[2 * k];
            s_.y[mobile_[k]] = q[2 * k + 1];
        }
    }
    /// Force f = −∇U at the current positions; returns U.
    double forces(std::vector<double>& f) {
        engine_.evaluate(s_, Request{.energy = true}, result_);
        ++evaluations;
        f.resize(dofs());
        for (std::size_t k = 0; k < mobile_.size(); ++k) {
            f[2 * k] = result_.fx[mobile_[k]];
            f[2 * k + 1] = result_.fy[mobile_[k]];
        }
        return result_.potentialEnergy;
    }
    double mass(std::size_t dof) const { return s_.mass[mobile_[dof / 2]]; }
    long evaluations = 0;

private:
    Engine& engine_;
    State& s_;
    std::vector<std::size_t> mobile_;
    Result result_;
};

double dot(const std::vector<double>& a, const std::vector<double>& b) {
    double sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) sum += a[i] * b[i];
    return sum;
}

/// L-BFGS's vector algebra, over fixed chunks of coordinates (a rule fixed by N): the chunks
/// run on the threads and each pass's dot products sum their chunks' parts in chunk order, so
/// the bits do not depend on the thread count. A chunk (64 KiB) stays in cache between the
/// update and the dot product of one pass. Eigen's segments run several sums at once (one
/// running sum is latency-bound), in an order fixed by the build.
constexpr std::size_t kChunk = 8192;
using Segment = Eigen::Map<Eigen::VectorXd>;
Segment seg(std::vector<double>& v, std::size_t lo, std::size_t len) {
    return {v.data() + lo, static_cast<Eigen::Index>(len)};
}
/// Runs pass(lo, len) -> {a, b} on every chunk [lo, lo + len) and returns the sums of a and b.
template <class Pass>
std::array<double, 2> chunked(std::size_t n, const Pass& pass) {
    const std::size_t chunks = (n + kChunk - 1) / kChunk;
    std::vector<std::array<double, 2>> part(chunks);
    forBlocks(chunks, [&](std::size_t c) {
        const std::size_t lo = c * kChunk;
        part[c] = pass(lo, std::min(kChunk, n - lo));
    });
    std::array<double, 2> sum{0.0, 0.0};
    for (const auto& p : part) sum[0] += p[0], sum[1] += p[1];
    return sum;
}

/// max_i |F_i| over disks, F stored as (x, y) pairs; NaN when a force is not finite (which
/// std::max alone would pass over), so that no test of it reads a divergence as converged.
double maxDiskForce(const std::vector<double>& f) {
    double m2 = 0.0;
    bool finite = true;
    for (std::size_t k = 0; k + 1 < f.size(); k += 2) {
        const double v = f[k] * f[k] + f[k + 1] * f[k + 1];
        m2 = std::max(m2, v);
        finite = finite && std::isfinite(v);
    }
    return finite ? std::sqrt(m2) : std::numeric_limits<double>::quiet_NaN();
}

/// Fills in the end of a report and folds the result into the box.
MinimizeReport finish(MinimizeReport rep, const Landscape& land, double energy,
                      const std::vector<double>& f, const MinimizeOptions& options, State& state) {
    rep.forceEvaluations = land.evaluations;
    rep.energy = energy;
    rep.maxForce = maxDiskForce(f);
    rep.finite = std::isfinite(energy) && std::isfinite(rep.maxForce);
    for (std::size_t i = 0; i < state.size(); ++i)
        rep.finite = rep.finite && std::isfinite(state.x[i]) && std::isfinite(state.y[i]);
    rep.converged = rep.finite && rep.maxForce < options.forceTolerance;
    wrapIntoBox(state);
    return rep;
}

double maxAbs(const std::vector<double>& v) {
    double m = 0.0;
    for (double a : v) m = std::max(m, std::abs(a));
    return m;
}

/// The accepted point of a line search along d: α (0 when no point was allowed), U there, and
/// the forces there in `f`.
struct Step {
    double alpha = 0.0;
    double energy = 0.0;
};

/// Line search on U(q0 + α d) from α = `alpha`, g0 = dU/dα at 0 (< 0): brackets the root of
/// dU/dα, then secant steps, until |dU/dα| <= tolerance·|g0|. U is a sum over many pairs, so
/// differences below 1e-12 U are noise (about 100 ulps, which the sum's round-off reaches):
/// brackets are decided by the sign of dU/dα, which the forces give accurately, and the energy
/// only guards against a rise. `q` and `trial` are scratch, kept by the caller across
/// iterations so that no line search allocates; on return `f` holds the forces at the accepted
/// point and the landscape is left at the last point tried.
Step lineSearch(Landscape& land, const std::vector<double>& q0, const std::vector<double>& d,
                double u0, double g0, double alpha, double tolerance, std::vector<double>& q,
                std::vector<double>& trial, std::vector<double>& f) {
    const double noise = 1e-12 * std::abs(u0);
    double lo = 0.0, gLo = g0, hi = 0.0, gHi = 0.0;
    bool haveHi = false;
    Step best{0.0, u0};
    for (int ls = 0; ls < 60; ++ls) {
        q.resize(q0.size());
        for (std::size_t k = 0; k < q.size(); ++k) q[k] = q0[k] + alpha * d[k];
        land.set(q);
        const double u = land.forces(trial);
        const double g = -dot(trial, d);
        const bool allowed = u <= u0 + noise;
        if (allowed && g < 0.0) {
            lo = alpha;
            gLo = g;
        } else {
            hi = alpha;
            gHi = g;
            haveHi = true;
        }
        if (allowed) { // the point nearest the root of dU/dα so far
            best = {alpha, u};
            f.swap(trial);
        }
        if (allowed && std::abs(g) <= tolerance * std::abs(g0)) break;
        if (!haveHi) {
            // Extrapolate the secant through (0, g0) and (lo, gLo), growing 1.5× to 10×.
            alpha = gLo > g0 ? lo * g0 / (g0 - gLo) : 4.0 * lo;
            alpha = std::clamp(alpha, 1.5 * lo, 10.0 * lo);
        } else {
            const double w = hi - lo;
            if (w <= 1e-15 * hi) break;
            alpha = (gHi > gLo && gHi > 0.0) ? lo - gLo * w / (gHi - gLo) : lo + 0.5 * w;
            alpha = std::clamp(alpha, lo + 0.01 * w, hi - 0.01 * w);
        }
    }
    return best;
}

} // namespace

MinimizeReport minimizeConjugateGradient(Engine& engine, State& state,
                                         const MinimizeOptions& options) {
    MinimizeReport rep;
    rep.method = "conjugate-gradient";
    Landscape land(engine, state);
    std::vector<double> q0, q, trial, f0, fBest, d;
    land.get(q0);
    double u0 = land.forces(f0);
    rep.energies.push_back(u0);
    d = f0;
    // First trial step moves the fastest coordinate by 0.1 σ.
    double alphaGuess = maxAbs(d) > 0.0 ? 0.1 / maxAbs(d) : 1.0;
    bool steepest = true;

    while (rep.iterations < options.maxIterations) {
        if (!(maxDiskForce(f0) >= options.forceTolerance)) break; // converged, or NaN
        if (const int sig = interruptSignal()) throw Interrupted{sig, "the quench"};
        double g0 = -dot(f0, d); // dU/dα at α = 0
        if (!(g0 < 0.0)) {
            d = f0;
            steepest = true;
            g0 = -dot(f0, f0);
        }
        const Step step = lineSearch(land, q0, d, u0, g0, alphaGuess, 1e-2, q, trial, fBest);
        const double best = step.alpha, uBest = step.energy;
        ++rep.iterations;
        if (best == 0.0) {
            land.set(q0);
            if (steepest) break; // no descent even along the force: round-off floor reached
            d = f0;
            steepest = true;
            continue;
        }
        for (std::size_t k = 0; k < q0.size(); ++k) q0[k] += best * d[k];
        land.set(q0);
        u0 = uBest;
        rep.energies.push_back(u0);
        // Polak–Ribière, clipped at zero (restarts along the force when it turns negative).
        const double beta = std::max(0.0, (dot(fBest, fBest) - dot(fBest, f0)) / dot(f0, f0));
        for (std::size_t k = 0; k < d.size(); ++k) d[k] = fBest[k] + beta * d[k];
        f0.swap(fBest);
        steepest = beta == 0.0;
        alphaGuess = best;
    }
    return finish(std::move(rep), land, u0, f0, options, state);
}

MinimizeReport minimizeLbfgs(Engine& engine, State& state, const MinimizeOptions& options) {
    // Limited-memory BFGS (Nocedal & Wright, Numerical Optimization, algorithm 7.4): the
    // direction is H f with H from the last kMemory steps s and gradient changes y (two-loop
    // recursion), scaled by s·y / y·y; the line search stops at |dU/dα| <= 0.9 |g0|.
    constexpr std::size_t kMemory = 8;
    MinimizeReport rep;
    rep.method = "l-bfgs";
    Landscape land(engine, state);
    std::vector<double> q0, q, trial, f0, f1, d;
    land.get(q0);
    double u0 = land.forces(f0);
    rep.energies.push_back(u0);
    std::deque<std::vector<double>> S, Y; // newest last
    std::deque<double> rho, yy;           // 1 / s·y and y·y of each pair
    std::vector<double> a(kMemory);
    while (rep.iterations < options.maxIterations) {
        if (!(maxDiskForce(f0) >= options.forceTolerance)) break; // converged, or NaN
        if (const int sig = interruptSignal()) throw Interrupted{sig, "the quench"};
        // d = H f0 (the gradient is −f), each pass updating d and taking the next dot product.
        const std::size_t n = f0.size(), top = S.size();
        d.resize(n);
        std::size_t m = top;
        double next = chunked(n, [&](std::size_t lo, std::size_t len) {
            seg(d, lo, len) = seg(f0, lo, len);
            return std::array{m > 0 ? seg(S[m - 1], lo, len).dot(seg(d, lo, len)) : 0.0, 0.0};
        })[0];
        for (; m-- > 0;) { // newest to oldest
            a[m] = rho[m] * next;
            next = chunked(n, [&](std::size_t lo, std::size_t len) {
                seg(d, lo, len) -= a[m] * seg(Y[m], lo, len);
                return std::array{m > 0 ? seg(S[m - 1], lo, len).dot(seg(d, lo, len)) : 0.0, 0.0};
            })[0];
        }
        // Scaled by s·y / y·y of the newest pair, and the first dot product of the second loop.
        const double gamma = top ? 1.0 / (rho[top - 1] * yy.back()) : 1.0;
        next = chunked(n, [&](std::size_t lo, std::size_t len) {
            seg(d, lo, len) *= gamma;
            return std::array{top ? seg(Y[0], lo, len).dot(seg(d, lo, len)) : 0.0, 0.0};
        })[0];
        double g0 = 0.0;
        for (m = 0; m < top; ++m) { // oldest to newest; the last pass takes g0 = −f0·d
            const double c = a[m] - rho[m] * next;
            const auto sums = chunked(n, [&](std::size_t lo, std::size_t len) {
                seg(d, lo, len) += c * seg(S[m], lo, len);
                return std::array{m + 1 < top ? seg(Y[m + 1], lo, len).dot(seg(d, lo, len)) : 0.0,
                                  m + 1 == top ? seg(f0, lo, len).dot(seg(d, lo, len)) : 0.0};
            });
            next = sums[0];
            g0 = -sums[1];
        }
        if (!top) g0 = -dot(f0, d);
        if (!(g0 < 0.0)) { // not downhill: forget the curvature, go along the force
            S.clear(), Y.clear(), rho.clear(), yy.clear();
            d = f0;
            g0 = -dot(f0, f0);
        }
        // A quasi-Newton step is tried whole (α = 1), but no coordinate moves more than 0.1 σ.
        const double alpha = S.empty() ? 0.1 / maxAbs(d) : std::min(1.0, 0.1 / maxAbs(d));
        const Step step = lineSearch(land, q0, d, u0, g0, alpha, 0.9, q, trial, f1);
        ++rep.iterations;
        if (step.alpha == 0.0) {
            land.set(q0);
            if (S.empty()) break; // no descent even along the force: round-off floor reached
            S.clear(), Y.clear(), rho.clear(), yy.clear();
            continue;
        }
        // The oldest pair's storage is reused: no allocation per iteration.
        std::vector<double> s, y;
        if (S.size() == kMemory) {
            s = std::move(S.front()), y = std::move(Y.front());
            S.pop_front(), Y.pop_front(), rho.pop_front(), yy.pop_front();
        }
        s.resize(d.size());
        y.resize(d.size());
        const auto [sy, y2] = chunked(d.size(), [&](std::size_t lo, std::size_t len) {
            seg(s, lo, len) = step.alpha * seg(d, lo, len);
            seg(q0, lo, len) += seg(s, lo, len);
            seg(y, lo, len) = seg(f0, lo, len) - seg(f1, lo, len); // change of the gradient −f
            return std::array{seg(s, lo, len).dot(seg(y, lo, len)), seg(y, lo, len).squaredNorm()};
        });
        land.set(q0);
        u0 = step.energy;
        rep.energies.push_back(u0);
        f0.swap(f1);
        if (sy > 0.0) { // keep only pairs with positive curvature, so H stays positive
            S.push_back(std::move(s));
            Y.push_back(std::move(y));
            rho.push_back(1.0 / sy);
            yy.push_back(y2);
        }
    }
    return finish(std::move(rep), land, u0, f0, options, state);
}

MinimizeReport minimizeFire(Engine& engine, State& state, const MinimizeOptions& options) {
    // FIRE 2.0 (Guénolé et al., Comput. Mater. Sci. 175, 109584 (2020)), semi-implicit Euler.
    const double dt0 = 0.05 * options.timeUnit, dtMax = 0.25 * options.timeUnit,
                 dtMin = 1e-3 * options.timeUnit;
    constexpr double fInc = 1.1, fDec = 0.5, alpha0 = 0.1, fAlpha = 0.99;
    constexpr int nDelay = 5;

    MinimizeReport rep;
    rep.method = "fire";
    Landscape land(engine, state);
    std::vector<double> q, f, v;
    land.get(q);
    double u = land.forces(f);
    v.assign(q.size(), 0.0);
    double dt = dt0, alpha = alpha0;
    int positive = 0;
    while (rep.iterations < options.maxIterations && maxDiskForce(f) >= options.forceTolerance) {
        if (const int sig = interruptSignal()) throw Interrupted{sig, "the quench"};
        const double power = dot(f, v);
        if (power > 0.0) {
            if (++positive > nDelay) {
                dt = std::min(dt * fInc, dtMax);
                alpha *= fAlpha;
            }
        } else {
            positive = 0;
            dt = std::max(dt * fDec, dtMin);
            alpha = alpha0;
            for (std::size_t k = 0; k < q.size(); ++k) q[k] -= 0.5 * dt * v[k];
            std::fill(v.begin(), v.end(), 0.0);
        }
        for (std::size_t k = 0; k < q.size(); ++k) v[k] += dt * f[k] / land.mass(k);
        const double vNorm = std::sqrt(dot(v, v));
        const double fNorm = std::sqrt(dot(f, f));
        if (fNorm > 0.0)
            for (std::size_t k = 0; k < q.size(); ++k)
                v[k] = (1.0 - alpha) * v[k] + alpha * vNorm * f[k] / fNorm;
        for (std::size_t k = 0; k < q.size(); ++k) q[k] += dt * v[k];
        land.set(q);
        u = land.forces(f);
        ++rep.iterations;
    }
    return finish(std::move(rep), land, u, f, options, state);
}

} // namespace granshear
