#include "ReferenceEngine.hpp"

#include <algorithm>
#include <cmath>

namespace granshear {

void ReferenceEngine::prepare(const State& state, const Interaction& interaction) {
    validateForEngine(state, interaction, minimumPeriod(largestContactDistance(state)), name());
    interaction_ = interaction;
}

void ReferenceEngine::evaluate(const State& s, const Request& request, Result& out) {
    const std::size_t n = s.size();
    const double eps = interaction_.epsilon;
    const double b = interaction_.damping;
    const double Lx = s.box.Lx;
    const double Ly = s.box.Ly;

    out = Result{};
    out.fx.assign(n, 0.0);
    out.fy.assign(n, 0.0);
    if (request.contacts) out.contacts.assign(n, 0);
    if (request.diskVirial) out.diskVirialXY.assign(n, 0.0);

    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < n; ++j) {
            const bool iBulk = s.role[i] == Role::Bulk;
            const bool jBulk = s.role[j] == Role::Bulk;
            if (!iBulk && !jBulk) continue; // boundary disks never see each other

            // r_ij = r_i - r_j, nearest periodic image.
            double xij = s.x[i] - s.x[j];
            double yij = s.y[i] - s.y[j];
            xij -= Lx * std::round(xij / Lx);
            if (s.box.periodicY) yij -= Ly * std::round(yij / Ly);

            const double rij = std::sqrt(xij * xij + yij * yij);
            const double sigma_ij = 0.5 * (s.diameter[i] + s.diameter[j]);
            if (rij >= sigma_ij) continue;

            // Unit vector r̂_ij; at r_ij = 0 it is undefined and the pair gets no force.
            double nx = 0.0;
            double ny = 0.0;
            if (rij > 0.0) {
                nx = xij / rij;
                ny = yij / rij;
            }

            // Normal relative velocity (v_i - v_j)·r̂_ij.
            const double vn = (s.vx[i] - s.vx[j]) * nx + (s.vy[i] - s.vy[j]) * ny;

            // F_ij = [ (ε/σ_ij)(1 - r_ij/σ_ij) - b (v_i - v_j)·r̂_ij ] r̂_ij
            const double spring = (eps / sigma_ij) * (1.0 - rij / sigma_ij);
            const double dashpot = -b * vn;
            const double Fx = (spring + dashpot) * nx;
            const double Fy = (spring + dashpot) * ny;

            out.fx[i] += Fx;
            out.fy[i] += Fy;
            out.fx[j] -= Fx;
            out.fy[j] -= Fy;

            if (request.energy) {
                const double overlap = 1.0 - rij / sigma_ij;
                out.potentialEnergy += 0.5 * eps * overlap * overlap;
            }
            if (request.dissipation) out.dampingPower += dashpot * vn;
            if (request.contacts) {
                out.contacts[i] += 1;
                out.contacts[j] += 1;
            }
            if (request.contactCount) out.contactPairs += 1;
            if (request.contactList)
                out.contactList.emplace_back(static_cast<std::uint32_t>(i),
                                             static_cast<std::uint32_t>(j));
            if (request.diskVirial) {
                out.diskVirialXY[i] += 0.5 * xij * Fy;
                out.diskVirialXY[j] += 0.5 * xij * Fy;
            }
            if (request.virial) {
                out.maxPairForce = std::max(out.maxPairForce, std::hypot(Fx, Fy));
                out.virialAll.xx += xij * Fx;
                out.virialAll.xy += xij * Fy;
                out.virialAll.yx += yij * Fx;
                out.virialAll.yy += yij * Fy;
            }
            if (request.bulkVirial) {
                // Bulk stress: a bulk-bulk pair once, a bulk-boundary pair half (MODEL.md §4).
                const double w = (iBulk && jBulk) ? 1.0 : 0.5;
                out.virialBulk.xx += w * xij * Fx;
                out.virialBulk.xy += w * xij * Fy;
                out.virialBulk.yx += w * yij * Fx;
                out.virialBulk.yy += w * yij * Fy;

                // Forces on the walls from bulk disks.
                if (s.role[i] == Role::Top) {
                    out.topForceX += Fx;
                    out.topForceY += Fy;
                }
                if (s.role[j] == Role::Top) {
                    out.topForceX -= Fx;
                    out.topForceY -= Fy;
                }
                if (s.role[i] == Role::Bottom) {
                    out.bottomForceX += Fx;
                    out.bottomForceY += Fy;
                }
                if (s.role[j] == Role::Bottom) {
                    out.bottomForceX -= Fx;
                    out.bottomForceY -= Fy;
                }
            }
        }
    }
}

} // namespace granshear
