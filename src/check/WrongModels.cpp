#include "check/WrongModels.hpp"

#include <cmath>

namespace granshear {

const std::vector<WrongModelInfo>& wrongModels() {
    using M = WrongModel;
    static const std::vector<WrongModelInfo> all = {
        {M::Zero, "zero", "all forces zero"},
        {M::Sign, "sign", "every force's sign flipped"},
        {M::Epsilon, "epsilon", "epsilon x(1 + 1e-3), every pair"},
        {M::KSmallSmall, "k_small_small", "k x(1 + 1e-3), small-small pairs"},
        {M::KSmallLarge, "k_small_large", "k x(1 + 1e-3), small-large pairs"},
        {M::KLargeLarge, "k_large_large", "k x(1 + 1e-3), large-large pairs"},
        {M::KBulkBoundary, "k_bulk_boundary", "k x(1 + 1e-3), bulk-boundary pairs"},
        {M::KGeometric, "k_geometric", "small-large k geometric mean (no pair_coeff 1 2)"},
        {M::SigmaGeometric, "sigma_geometric", "small-large sigma_ij geometric mean"},
        {M::NoDamping, "no_damping", "damping off"},
        {M::HalfDamping, "half_damping", "damping x1/2 (damping mass_velocity)"},
        {M::DensityMasses, "density_masses", "masses of density-1 spheres (0.524, 1.437)"},
        {M::HalfStep, "half_step", "half-step velocity rebuild left out (or made)"},
        {M::ContactAtSigma, "contact_at_sigma", "contact test r <= sigma_ij, not r < sigma_ij"},
        {M::BoundaryPairs, "boundary_pairs", "boundary-boundary pairs not excluded"},
        {M::BulkVirialWhole, "bulk_virial_whole", "bulk-boundary pairs whole in the bulk virial"},
    };
    return all;
}

namespace {
/// One pair's answer: the force on i along r̂_ij as its spring and dashpot parts, its energy,
/// and the share of it the bulk virial counts.
struct Answer {
    double spring = 0.0, dashpot = 0.0, energy = 0.0, bulkWeight = 0.0;
    double force() const { return spring + dashpot; }
};

/// MODEL.md §1's law at separation r < σ with spring constant ×kScale; zero force at r = 0.
Answer law(double r, double sigma, double kScale, const Interaction& in, double vn) {
    Answer a;
    const double overlap = 1.0 - r / sigma;
    a.energy = 0.5 * in.epsilon * kScale * overlap * overlap;
    if (r > 0.0) {
        a.spring = in.epsilon * kScale / sigma * overlap;
        a.dashpot = -in.damping * vn;
    }
    return a;
}

double bulkWeight(PairClass c) {
    return c == PairClass::Boundary ? 0.0 : c == PairClass::BulkBoundary ? 0.5 : 1.0;
}

Answer right(const FramePair& p, const Interaction& in, double vn) {
    if (p.cls == PairClass::Boundary || !(p.r < p.sigma)) return {};
    Answer a = law(p.r, p.sigma, 1.0, in, vn);
    a.bulkWeight = bulkWeight(p.cls);
    return a;
}

Answer wrong(WrongModel m, const FramePair& p, const Interaction& in, double vn, double vnWrong) {
    using M = WrongModel;
    Answer a = right(p, in, vn);
    const bool interacts = p.cls != PairClass::Boundary && p.r < p.sigma;
    auto scaleSpring = [&](double f) {
        a.spring *= f;
        a.energy *= f;
    };
    switch (m) {
    case M::Zero:
        a.spring = a.dashpot = a.energy = 0.0;
        break;
    case M::Sign:
        a.spring = -a.spring;
        a.dashpot = -a.dashpot;
        break;
    case M::Epsilon:
        scaleSpring(1.0 + kWrongFactor);
        break;
    case M::KSmallSmall:
    case M::KSmallLarge:
    case M::KLargeLarge:
    case M::KBulkBoundary:
        if (static_cast<int>(p.cls) == static_cast<int>(m) - static_cast<int>(M::KSmallSmall))
            scaleSpring(1.0 + kWrongFactor);
        break;
    case M::KGeometric: // k = ε/(σ_i σ_j) for ε/σ_ij²
        if (p.smallLarge) scaleSpring(p.sigma * p.sigma / p.diameters);
        break;
    case M::SigmaGeometric:
        if (p.smallLarge && p.cls != PairClass::Boundary) {
            const double sigma = std::sqrt(p.diameters);
            const double w = a.bulkWeight;
            a = p.r < sigma ? law(p.r, sigma, 1.0, in, vn) : Answer{};
            a.bulkWeight = w;
        }
        break;
    case M::NoDamping:
        a.dashpot = 0.0;
        break;
    case M::HalfDamping:
        a.dashpot *= 0.5;
        break;
    case M::DensityMasses:
    case M::HalfStep:
        if (interacts && p.r > 0.0) a.dashpot = -in.damping * vnWrong;
        break;
    case M::ContactAtSigma:
        if (p.cls != PairClass::Boundary && p.r == p.sigma) {
            a.dashpot = -in.damping * vn;
            a.bulkWeight = bulkWeight(p.cls);
        }
        break;
    case M::BoundaryPairs:
        if (p.cls == PairClass::Boundary && p.r < p.sigma) a = law(p.r, p.sigma, 1.0, in, vn);
        break;
    case M::BulkVirialWhole:
        if (p.cls == PairClass::BulkBoundary) a.bulkWeight = 1.0;
        break;
    }
    return a;
}

/// The velocity change a velocity model makes to each disk (empty: none).
void velocityChange(WrongModel m, const ModelFrame& f, std::vector<double>& dvx,
                    std::vector<double>& dvy) {
    const State& s = *f.state;
    const bool forces = f.fx && !f.fx->empty();
    if (!f.afterStep || !forces) return;
    // The rebuild is v − (dt/2m) f: the change from taking it away, making it, or making it
    // with other masses, per unit of the other code's force.
    std::vector<double> per(s.size(), 0.0);
    if (m == WrongModel::HalfStep && f.rebuildDt > 0.0)
        for (std::size_t i = 0; i < s.size(); ++i) per[i] = 0.5 * f.rebuildDt / s.mass[i];
    else if (m == WrongModel::HalfStep && f.sceneDt > 0.0)
        for (std::size_t i = 0; i < s.size(); ++i) per[i] = -0.5 * f.sceneDt / s.mass[i];
    else if (m == WrongModel::DensityMasses && f.rebuildDt > 0.0)
        for (std::size_t i = 0; i < s.size(); ++i) {
            const double r = 0.5 * s.diameter[i];
            const double densityOne = 4.0 * M_PI / 3.0 * r * r * r;
            per[i] = 0.5 * f.rebuildDt * (1.0 / s.mass[i] - 1.0 / densityOne);
        }
    else
        return;
    dvx.resize(s.size());
    dvy.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        dvx[i] = per[i] * (*f.fx)[i];
        dvy[i] = per[i] * (*f.fy)[i];
    }
}

bool velocityModel(WrongModel m) {
    return m == WrongModel::DensityMasses || m == WrongModel::HalfStep;
}
} // namespace

Result modelChange(WrongModel m, const ModelFrame& f) {
    const State& s = *f.state;
    const std::size_t n = s.size();
    Result d;
    d.fx.assign(n, 0.0);
    d.fy.assign(n, 0.0);
    std::vector<double> dvx, dvy;
    if (velocityModel(m)) velocityChange(m, f, dvx, dvy);
    for (const FramePair& p : *f.pairs) {
        double ux = 0.0, uy = 0.0, vn = 0.0, vnWrong = 0.0;
        if (p.r > 0.0) {
            ux = p.dx / p.r;
            uy = p.dy / p.r;
            vn = (s.vx[p.i] - s.vx[p.j]) * ux + (s.vy[p.i] - s.vy[p.j]) * uy;
            vnWrong = vn;
            if (!dvx.empty()) vnWrong += (dvx[p.i] - dvx[p.j]) * ux + (dvy[p.i] - dvy[p.j]) * uy;
        }
        const Answer a = right(p, f.interaction, vn);
        const Answer b = wrong(m, p, f.interaction, vn, vnWrong);
        const double dF = b.force() - a.force();
        const double dB = b.bulkWeight * b.force() - a.bulkWeight * a.force();
        d.potentialEnergy += b.energy - a.energy;
        if (dF == 0.0 && dB == 0.0) continue;
        const double fx = dF * ux, fy = dF * uy; // on i; on j the opposite
        d.fx[p.i] += fx;
        d.fy[p.i] += fy;
        d.fx[p.j] -= fx;
        d.fy[p.j] -= fy;
        d.virialAll.xx += p.dx * fx;
        d.virialAll.xy += p.dx * fy;
        d.virialAll.yx += p.dy * fx;
        d.virialAll.yy += p.dy * fy;
        d.virialBulk.xx += p.dx * dB * ux;
        d.virialBulk.xy += p.dx * dB * uy;
        d.virialBulk.yx += p.dy * dB * ux;
        d.virialBulk.yy += p.dy * dB * uy;
        // A boundary's force from everything outside it (pairs inside it cancel).
        const Role ri = s.role[p.i], rj = s.role[p.j];
        auto onWall = [&](Role wall, double on) { // on: +1 the force on i, −1 on j
            if (wall == Role::Top) {
                d.topForceX += on * fx;
                d.topForceY += on * fy;
            } else if (wall == Role::Bottom) {
                d.bottomForceX += on * fx;
                d.bottomForceY += on * fy;
            }
        };
        if (ri != rj) {
            onWall(ri, 1.0);
            onWall(rj, -1.0);
        }
    }
    return d;
}

std::string cannotChange(WrongModel m, const ModelFrame& f) {
    using M = WrongModel;
    const State& s = *f.state;
    bool contact = false, cls[5] = {}, smallLarge = false, atSigma = false, boundary = false;
    bool moving = false;
    for (const FramePair& p : *f.pairs) {
        const bool touching = p.r < p.sigma;
        if (touching) cls[static_cast<int>(p.cls)] = true;
        if (p.cls == PairClass::Boundary) {
            boundary = boundary || touching;
            continue;
        }
        contact = contact || touching;
        smallLarge = smallLarge || (touching && p.smallLarge);
        atSigma = atSigma || p.r == p.sigma;
        if ((touching || p.r == p.sigma) && p.r > 0.0)
            moving = moving || (s.vx[p.i] - s.vx[p.j]) * p.dx + (s.vy[p.i] - s.vy[p.j]) * p.dy != 0;
    }
    const bool damped = f.interaction.damping > 0.0;
    const bool forces = f.fx && !f.fx->empty();
    switch (m) {
    case M::Zero:
    case M::Sign:
    case M::Epsilon:
        return contact ? "" : "no two disks touch";
    case M::KSmallSmall:
    case M::KSmallLarge:
    case M::KLargeLarge:
    case M::KBulkBoundary: {
        const auto c =
            static_cast<PairClass>(static_cast<int>(m) - static_cast<int>(M::KSmallSmall));
        return cls[static_cast<int>(c)] ? "" : std::string("no ") + pairClassName(c) + " contacts";
    }
    case M::KGeometric:
    case M::SigmaGeometric:
        return smallLarge ? "" : "no small-large contacts";
    case M::NoDamping:
    case M::HalfDamping:
        if (!damped) return "the scene has no damping (b = 0)";
        return moving ? "" : "relative normal velocities are zero";
    case M::DensityMasses:
    case M::HalfStep:
        if (!f.afterStep) return "frames at step 0 only: no half step to rebuild";
        if (!forces) return "no per-disk forces to rebuild half-step velocities from";
        if (m == M::DensityMasses && !(f.rebuildDt > 0.0))
            return "no --half-step-dt: the masses do not enter the forces";
        return damped ? "" : "the scene has no damping (b = 0)";
    case M::ContactAtSigma:
        if (!atSigma) return "no pair at exactly r = sigma_ij";
        return damped && moving ? "" : "no damping force at r = sigma_ij";
    case M::BoundaryPairs:
        if (s.box.periodicY) return "no boundary disks (periodic scene)";
        return boundary ? "" : "no two boundary disks overlap";
    case M::BulkVirialWhole:
        return cls[static_cast<int>(PairClass::BulkBoundary)] ? "" : "no bulk-boundary contacts";
    }
    return "";
}

} // namespace granshear
