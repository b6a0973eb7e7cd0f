// The integrator study of issue 4, against CVODE ground truth.
//
// 1. Work–precision: for each case and damping b ∈ {0.0375, 1}, each integrator and a ladder
//    of dt, the error at time T (max position difference from CVODE at rtol 1e-12) against the
//    wall-clock time the run took. Writes work_precision.csv.
// 2. Stability: for stiff and extreme cases, the largest dt (on a ladder of factor 2^(1/4))
//    at which each integrator keeps the run finite and its energy from growing, beside the
//    bound of MODEL.md §3 the run-time check uses. Writes stability.csv and stability.md.
//
// usage: study_integrators OUTPUT_DIR

#include "core/MinimumImage.hpp"
#include "core/Random.hpp"
#include "engine/Engine.hpp"
#include "integrate/CvodeReference.hpp"
#include "integrate/Integrator.hpp"
#include "protocols/ShearRun.hpp"
#include "quench/Minimizer.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

using namespace granshear;
using Clock = std::chrono::steady_clock;

namespace {

struct Case {
    std::string name;
    State state;
    double T;
};

State headOn() {
    State s;
    s.box = Box{10.0, 10.0, true};
    s.addDisk(4.0, 5.0, 1.0);
    s.addDisk(5.2, 5.0, 1.0);
    s.vx = {0.1, -0.1};
    return s;
}

State periodicGas(std::size_t n, double phi, std::uint64_t seed, double v) {
    const double L = std::max(3.5, squareSideFor(n, phi, 1.4));
    State s = randomPlacement(n, Box{L, L, true}, seed);
    randomVelocities(s, v, seed + 100);
    return s;
}

State compressed(std::size_t n, double phi, double v, double scale = 1.0) {
    const double L = std::max(3.5 * scale, squareSideFor(n, phi, 1.4) * scale);
    State s = randomPlacement(n, Box{L, L, true}, 7);
    for (double& d : s.diameter) d *= scale;
    auto e = makeEngine("reference");
    e->prepare(s, Interaction{});
    MinimizeOptions o;
    o.forceTolerance = 1e-10;
    minimizeConjugateGradient(*e, s, o);
    randomVelocities(s, v, 8);
    return s;
}

double energy(Engine& e, const State& s) {
    Result r;
    e.evaluate(s, Request{.energy = true}, r);
    double k = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
        k += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
    return k + r.potentialEnergy;
}

/// Runs for time T; returns (final state, seconds per run, stable?).
struct RunOut {
    State s;
    double seconds;
    bool stable;
};
RunOut run(Engine& e, const std::string& name, State s, double dt, double T, bool timeIt) {
    const double e0 = energy(e, s);
    const long n = std::max(1L, std::lround(T / dt));
    auto once = [&](State& st) {
        auto integ = makeIntegrator(name, e, dt);
        integ->start(st);
        bool ok = true;
        for (long k = 0; k < n && ok; ++k) {
            integ->step(st);
            if (k % 16 == 0 || k + 1 == n)
                for (std::size_t i = 0; i < st.size(); ++i)
                    if (!std::isfinite(st.x[i]) || !std::isfinite(st.vx[i]) ||
                        std::abs(st.vx[i]) > 1e6) {
                        ok = false;
                        break;
                    }
        }
        return ok;
    };
    State first = s;
    bool stable = once(first);
    double seconds = 0.0;
    if (timeIt && stable) {
        long reps = 0;
        const auto t0 = Clock::now();
        do {
            State again = s;
            once(again);
            ++reps;
            seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        } while (seconds < 0.02);
        seconds /= static_cast<double>(reps);
    }
    // No energy source here: total energy may not grow (beyond 1% of itself plus round-off).
    if (stable) stable = energy(e, first) <= e0 * 1.01 + 1e-12;
    return {first, seconds, stable};
}

/// Opens an output file or stops with a message naming it (never a crash on a bad directory).
std::FILE* create(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) {
        std::fprintf(stderr,
                     "granshear_study_integrators: cannot write %s (does the output "
                     "directory exist?)\n",
                     path.c_str());
        std::exit(2);
    }
    return f;
}

} // namespace

int main(int argc, char** argv) {
    const std::string out = argc > 1 ? argv[1] : ".";
    auto engine = makeEngine("reference");

    // --- 1. work–precision
    std::FILE* wp = create(out + "/work_precision.csv");
    std::fprintf(
        wp, "case,damping,integrator,dt,error,seconds,cvode_seconds,cvode_rhs,contact_events\n");
    const std::vector<Case> cases = {
        {"head-on collision", headOn(), 10.0},
        {"4 disks periodic", periodicGas(4, 0.3, 1, 0.2), 5.0},
        {"16 disks periodic", periodicGas(16, 0.6, 2, 0.1), 5.0},
        {"compressed cluster phi=1.1", compressed(16, 1.1, 0.01), 20.0}};
    for (const Case& c : cases) {
        for (double b : {0.0375, 1.0}) {
            const Interaction in{1.0, b};
            State ref = c.state;
            engine->prepare(ref, in);
            const auto t0 = Clock::now();
            const CvodeReport rep = integrateWithCvode(*engine, ref, c.T);
            const double cvodeSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
            for (const std::string& name : integratorNames()) {
                for (double dt = 0.2; dt >= 0.2 / 256.0; dt /= 2.0) {
                    const RunOut r = run(*engine, name, c.state, dt, c.T, true);
                    if (!r.stable) continue;
                    std::fprintf(wp, "%s,%g,%s,%g,%.6e,%.6e,%.6e,%ld,%ld\n", c.name.c_str(), b,
                                 name.c_str(), dt, maxDisplacement(ref, r.s), r.seconds,
                                 cvodeSeconds, rep.rhsEvaluations, rep.contactEvents);
                }
            }
            std::printf("work-precision: %s, b = %g done (%ld contact events)\n", c.name.c_str(), b,
                        rep.contactEvents);
            std::fflush(stdout);
        }
    }
    std::fclose(wp);

    // --- 2. stability
    struct StabilityCase {
        std::string name;
        State state;
        Interaction in;
        double dMin;
    };
    State nearCoincident;
    nearCoincident.box = Box{10.0, 10.0, true};
    nearCoincident.addDisk(5.0, 5.0, 1.0);
    nearCoincident.addDisk(5.0 + 1e-12, 5.0, 1.0);
    const std::vector<StabilityCase> sc = {
        {"default (phi 1.1, b 0.0375)", compressed(16, 1.1, 0.01), {1.0, 0.0375}, 1.0},
        {"stiff springs eps = 100", compressed(16, 1.1, 0.01), {100.0, 0.0375}, 1.0},
        {"stiff springs eps = 1e4", compressed(16, 1.1, 0.01), {1e4, 0.0375}, 1.0},
        {"strong damping b = 1", compressed(16, 1.1, 0.01), {1.0, 1.0}, 1.0},
        {"overdamped b = 10", compressed(16, 1.1, 0.01), {1.0, 10.0}, 1.0},
        {"deep compression phi 1.5", compressed(16, 1.5, 0.01), {1.0, 0.0375}, 1.0},
        {"small disks sigma 0.1", compressed(16, 1.1, 0.001, 0.1), {1.0, 0.0375}, 0.1},
        {"near-coincident r = 1e-12", nearCoincident, {1.0, 0.0375}, 1.0},
        {"fast approach speed 10", headOn(), {1.0, 0.0375}, 1.0}};
    std::FILE* st = create(out + "/stability.csv");
    std::FILE* md = create(out + "/stability.md");
    std::fprintf(st, "case,integrator,largest_stable_dt,spec_bound\n");
    std::fprintf(md, "| case | MODEL.md §3 bound | velocity-verlet | rk4 | gear5 |\n"
                     "|---|---:|---:|---:|---:|\n");
    for (StabilityCase c : sc) {
        if (c.name.rfind("fast approach", 0) == 0) c.state.vx = {5.0, -5.0};
        const double bound = stableTimeStep(c.in, c.dMin, 1.0);
        std::fprintf(md, "| %s | %.4g |", c.name.c_str(), bound);
        engine->prepare(c.state, c.in);
        const double period =
            2.0 * 3.14159265358979 / std::sqrt(2.0 * 6.0 * c.in.epsilon / (c.dMin * c.dMin));
        for (const std::string& name : integratorNames()) {
            double best = 0.0;
            const double top = 4.0 * bound; // ladder top: stable there means "at least"
            for (double dt = top; dt >= bound / 64.0; dt /= std::pow(2.0, 0.25)) {
                const double T = std::max(200.0 * period, 100.0 * dt);
                if (run(*engine, name, c.state, dt, T, false).stable) {
                    best = dt;
                    break;
                }
            }
            std::fprintf(st, "%s,%s,%.6g,%.6g\n", c.name.c_str(), name.c_str(), best, bound);
            std::fprintf(md, " %s%.4g (%.2f×) |", best == top ? "≥ " : "", best, best / bound);
        }
        std::fprintf(md, "\n");
        std::printf("stability: %s done\n", c.name.c_str());
        std::fflush(stdout);
    }
    std::fclose(st);
    std::fclose(md);
    return 0;
}
