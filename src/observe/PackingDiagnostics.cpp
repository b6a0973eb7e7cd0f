#include "observe/PackingDiagnostics.hpp"

#include <algorithm>
#include <cmath>

namespace granshear {

PackingDiagnostics diagnosePacking(Engine& engine, const State& state) {
    State still = state;
    std::fill(still.vx.begin(), still.vx.end(), 0.0);
    std::fill(still.vy.begin(), still.vy.end(), 0.0);
    Result r;
    engine.evaluate(still, Request::all(), r);

    PackingDiagnostics d;
    d.energy = r.potentialEnergy;
    d.pressure = (r.virialBulk.xx + r.virialBulk.yy) / (2.0 * state.box.Lx * state.box.Ly);
    long contactSum = 0, backbone = 0;
    for (std::size_t i = 0; i < state.size(); ++i) {
        if (state.role[i] != Role::Bulk) continue;
        d.maxForce = std::max(d.maxForce, std::hypot(r.fx[i], r.fy[i]));
        if (r.contacts[i] < 3) {
            ++d.rattlers;
        } else {
            contactSum += r.contacts[i];
            ++backbone;
        }
    }
    d.contactNumber =
        backbone > 0 ? static_cast<double>(contactSum) / static_cast<double>(backbone) : 0.0;
    d.unjammed = d.pressure <= 1e-12 || backbone == 0;
    return d;
}

} // namespace granshear
