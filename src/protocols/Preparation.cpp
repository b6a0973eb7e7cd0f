#include "protocols/Preparation.hpp"
#include "protocols/ShearRun.hpp"

#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"
#include "scene/SceneSchema.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace granshear {

namespace {
double diskArea(double d) {
    return 0.25 * std::numbers::pi * d * d;
}
} // namespace

PreparedPacking describePacking(State state, double h) {
    PreparedPacking p;
    p.state = std::move(state);
    const State& s = p.state;
    p.L = s.box.Lx;
    p.h = s.box.periodicY ? 0.0 : h;
    double bulkArea = 0.0, allArea = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        allArea += diskArea(s.diameter[i]);
        switch (s.role[i]) {
        case Role::Bulk:
            ++p.nBulk, bulkArea += diskArea(s.diameter[i]);
            break;
        case Role::Top:
            ++p.nTop;
            break;
        case Role::Bottom:
            ++p.nBottom;
            break;
        }
    }
    p.phiQuench = allArea / (s.box.Lx * (s.box.Ly + 2.0 * p.h));
    p.phiBulk = bulkArea / (s.box.Lx * s.box.Ly);
    return p;
}

PackingGeometry packingGeometry(const Scene& sc) {
    const PackingSpec& ps = sc.packing;
    const double abar = meanDiskArea(sc.sizeRatio);
    PackingGeometry g;
    g.L = std::sqrt(static_cast<double>(ps.N0) * abar / ps.phi);
    g.h = ps.walls ? ps.boundaryThickness : 0.0;
    const double half = ps.phi * g.L * (g.L + 2.0 * g.h) / (2 * abar); // disks per half-box
    // A box too large to count (phi near the smallest double, or boundary layers of 1e300)
    // must not reach llround: its result would be unspecified and doubling it overflow.
    if (ps.walls && !(half < 0x1p60))
        throw SceneError(sc.source + ": [packing] phi = " + shortestReal(ps.phi) +
                         " with boundary_thickness = " + shortestReal(g.h) +
                         " makes a box of more than 2^61 disks: allowed fewer (a larger phi, a "
                         "thinner boundary)");
    g.disks = ps.walls ? 2 * std::llround(half) : ps.N0;
    return g;
}

PreparedPacking preparePacking(const Scene& sc) {
    const PackingSpec& ps = sc.packing;
    const PackingGeometry g = packingGeometry(sc);
    const double L = g.L, h = g.h, Lq = L + 2.0 * h;
    const auto nTotal = static_cast<std::size_t>(g.disks);
    if (nTotal < 2) throw SceneError(sc.source + ": [packing] N0 and phi give fewer than 2 disks");

    State s = randomPlacement(nTotal, Box{L, Lq, true}, ps.seed, sc.sizeRatio);
    for (double& m : s.mass) m = sc.mass;
    auto engine = makeEngine(sc.run.engine, sc.run.engineOptions());
    try {
        engine->prepare(s, sc.interaction);
    } catch (const std::invalid_argument& e) {
        throw SceneError(sc.source + ": [packing] N0 = " + std::to_string(ps.N0) +
                         " is too small for this box: " + e.what());
    }
    PreparedPacking p;
    if (ps.minimizer == "none") {
        // The random placement itself, overlaps and all: the start another code's quench is
        // compared from (the LAMMPS oracle's CG).
        p.quench.method = "none";
    } else {
        MinimizeOptions mo;
        mo.forceTolerance = ps.forceTolerance * sc.interaction.epsilon; // given in ε/σ, σ = 1
        const double dMin = std::min(1.0, sc.sizeRatio);
        mo.timeUnit = std::sqrt(sc.mass * dMin * dMin / sc.interaction.epsilon);
        const auto t0 = std::chrono::steady_clock::now();
        p.quench = ps.minimizer == "fire"    ? minimizeFire(*engine, s, mo)
                   : ps.minimizer == "lbfgs" ? minimizeLbfgs(*engine, s, mo)
                                             : minimizeConjugateGradient(*engine, s, mo);
        p.quench.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!p.quench.finite)
            throw RunFailure(sc.source + ": the quench (" + p.quench.method + ") diverged after " +
                             std::to_string(p.quench.iterations) +
                             " iterations: its energy, forces or positions are not finite");
    }
    p.diagnostics = diagnosePacking(*engine, s, sc.interaction.epsilon);
    if (ps.walls) {
        // Quench box y ∈ [0, L + 2h) becomes [−h, L + h); then y stops being periodic.
        for (std::size_t i = 0; i < s.size(); ++i) {
            s.y[i] -= h;
            s.imageY[i] = 0;
            s.role[i] = s.y[i] > L ? Role::Top : s.y[i] < 0.0 ? Role::Bottom : Role::Bulk;
        }
        s.box = Box{L, L, false};
    }
    PreparedPacking d = describePacking(std::move(s), h);
    d.quench = std::move(p.quench);
    d.diagnostics = p.diagnostics;
    d.seed = ps.seed;
    return d;
}

std::string packingRecord(const PreparedPacking& pk, long N0target) {
    const auto orNull = [](const std::string& t) {
        return t.empty() ? nlohmann::json(nullptr) : nlohmann::json(t);
    };
    const PackingDiagnostics& d = pk.diagnostics;
    return nlohmann::json{
        {"provenance",
         {{"from", orNull(pk.from)},
          {"sha256", orNull(pk.sha256)},
          {"seed", pk.seed ? nlohmann::json(*pk.seed) : nlohmann::json(nullptr)}}},
        {"geometry",
         {{"N0_target", N0target},
          {"N_bulk", pk.nBulk},
          {"N_top", pk.nTop},
          {"N_bottom", pk.nBottom},
          {"Lx", pk.state.box.Lx},
          {"Ly", pk.state.box.Ly},
          {"h", pk.h},
          {"phi_quench_box", pk.phiQuench},
          {"phi_bulk", pk.phiBulk}}},
        {"quench",
         {{"method", pk.quench.method},
          {"converged", pk.quench.converged},
          {"iterations", pk.quench.iterations},
          {"force_evaluations", pk.quench.forceEvaluations},
          {"seconds", pk.quench.seconds},
          {"energy", d.energy},
          {"max_force", d.maxForce},
          {"pressure", d.pressure},
          {"contact_number", d.contactNumber},
          {"rattlers", d.rattlers},
          {"unjammed", d.unjammed}}}}
        .dump();
}

} // namespace granshear
