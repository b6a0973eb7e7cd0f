#include "protocols/RunHealth.hpp"

#include "core/InstructionSet.hpp"
#include "core/Reach.hpp"
#include "observe/Stress.hpp"

#include <cmath>
#include <cstdio>

namespace granshear {

std::string RunHealth::likelyCause() const {
    if (scene_.run.dt > dtBound_) return "likely cause: dt above the stability bound";
    // Random placement's overlaps are up to a diameter deep: their forces throw disks out of the
    // box at the same simulated time for any dt, so the time step is not to blame.
    if (scene_.packing.from.empty() && scene_.packing.minimizer == "none")
        return "likely cause: the packing was not quenched ([packing] minimizer = \"none\"): "
               "random placement's overlaps push disks apart faster than any wall holds them, "
               "whatever the time step; quench it (minimizer = \"cg\") or start from a quenched "
               "packing file";
    return "likely cause: the time step is too large for this scene's deepest overlaps or "
           "damping";
}

namespace {

/// Whether every disk passes failure()'s tests of a disk (finite, in the walled box, within
/// reach), in passes without branches: a healthy sample, the rule, pays one read of the arrays,
/// and the loops that name the first disk to fail run only when one does.
GRANSHEAR_CLONES_AVX2 bool everyDiskWell(const double* __restrict x, const double* __restrict y,
                                         const double* __restrict vx, const double* __restrict vy,
                                         const int* __restrict imageX, const int* __restrict imageY,
                                         const Role* __restrict role, bool walled, double lo,
                                         double hi, std::size_t n) {
    int sick = 0;
    for (std::size_t i = 0; i < n; ++i)
        sick |= !std::isfinite(x[i]) | !std::isfinite(y[i]) | !std::isfinite(vx[i]) |
                !std::isfinite(vy[i]);
    for (std::size_t i = 0; i < n; ++i)
        sick |= !imageWithinReach(imageX[i]) | !imageWithinReach(imageY[i]);
    if (walled)
        for (std::size_t i = 0; i < n; ++i)
            sick |= (role[i] == Role::Bulk) & !((y[i] >= lo) & (y[i] <= hi));
    return sick == 0;
}

} // namespace

std::string RunHealth::failure(const State& s, long step, const EnergyAccount& energy) const {
    char msg[512];
    const double dt = scene_.run.dt;
    const double lo = -h_, hi = s.box.Ly + h_;
    // The disks to search for the first that fails: none when every disk is well.
    const bool well =
        everyDiskWell(s.x.data(), s.y.data(), s.vx.data(), s.vy.data(), s.imageX.data(),
                      s.imageY.data(), s.role.data(), !s.box.periodicY, lo, hi, s.size());
    const std::size_t n = well ? 0 : s.size();
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.vx[i]) ||
            !std::isfinite(s.vy[i])) {
            std::snprintf(msg, sizeof msg,
                          "unstable at step %ld: disk id %lld has a non-finite position or "
                          "velocity (dt = %g, stability bound %.4g); %s",
                          step, static_cast<long long>(s.id[i]), dt, dtBound_,
                          likelyCause().c_str());
            return msg;
        }
    // A disk that tunnels through a boundary layer, or crosses more periods than an image count
    // (and a data file) holds, has left the scene even if every number is finite.
    for (std::size_t i = 0; i < n; ++i) {
        const bool escaped =
            !s.box.periodicY && s.role[i] == Role::Bulk && !(s.y[i] >= lo && s.y[i] <= hi);
        if (escaped || !imageWithinReach(s.imageX[i]) || !imageWithinReach(s.imageY[i])) {
            std::snprintf(msg, sizeof msg,
                          "unstable at step %ld: disk id %lld %s (dt = %g, stability bound %.4g); "
                          "%s",
                          step, static_cast<long long>(s.id[i]),
                          escaped ? "left the walled box (bulk y outside [-h, L_y + h])"
                                  : "crossed more than 2^20 periods",
                          dt, dtBound_, likelyCause().c_str());
            return msg;
        }
    }
    const double grown = energy.now - energy.start - energy.supplied;
    const double scale = std::abs(energy.start) + std::abs(energy.supplied) + 1e-12;
    if (grown > 0.1 * scale || !std::isfinite(grown)) {
        std::size_t fastest = 0;
        double v2 = -1.0;
        for (std::size_t i = 0; i < s.size(); ++i) {
            const double w = s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i];
            if (w > v2) v2 = w, fastest = i;
        }
        // Not "grew by -inf ... (inf)": an energy beyond any double is said so.
        char by[64] = "beyond any finite value";
        if (std::isfinite(grown) && std::isfinite(energy.supplied))
            std::snprintf(by, sizeof by, "by %.3e beyond the work supplied (%.3e)", grown,
                          energy.supplied);
        char speed[32] = "beyond any finite value";
        if (std::isfinite(v2)) std::snprintf(speed, sizeof speed, "%.3e", std::sqrt(v2));
        std::snprintf(msg, sizeof msg,
                      "unstable at step %ld: total energy grew %s; fastest disk id %lld at speed "
                      "%s (dt = %g, stability bound %.4g); %s",
                      step, by, static_cast<long long>(s.id[fastest]), speed, dt, dtBound_,
                      likelyCause().c_str());
        return msg;
    }
    return {};
}

std::string RunHealth::failureBeforeAnyStep(Engine& engine, const State& s, long step, double start,
                                            double supplied) const {
    Result now;
    engine.evaluate(s, Request{.energy = true}, now);
    const std::string sick =
        failure(s, step, {bulkKinetic(s) + now.potentialEnergy, start, supplied});
    return sick.substr(0, sick.find(" (dt ="));
}

bool storable(const State& s) {
    for (std::size_t i = 0; i < s.size(); ++i)
        if (!(withinReach(s.x[i], s.y[i], s.box) && std::isfinite(s.vx[i]) &&
              std::isfinite(s.vy[i]) && imageWithinReach(s.imageX[i]) &&
              imageWithinReach(s.imageY[i])))
            return false;
    return true;
}

} // namespace granshear
