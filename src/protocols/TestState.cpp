#include "protocols/TestState.hpp"

#include "check/CheckInput.hpp"
#include "core/MinimumImage.hpp"
#include "core/Random.hpp"
#include "registry/EngineRegistry.hpp"
#include "scene/SceneSchema.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace granshear {

std::vector<WrongModel> forceLawModels(const Scene& scene) {
    using M = WrongModel;
    std::vector<WrongModel> out = {M::Zero,        M::Sign,          M::Epsilon,
                                   M::KSmallSmall, M::KSmallLarge,   M::KLargeLarge,
                                   M::KGeometric,  M::SigmaGeometric};
    if (scene.packing.walls) out.push_back(M::KBulkBoundary);
    if (scene.interaction.damping > 0.0) {
        out.push_back(M::NoDamping);
        out.push_back(M::HalfDamping);
    }
    return out;
}

void checkTestStateOptions(const TestStateOptions& o) {
    if (!(o.jitter > 0.0 && o.jitter <= 0.5))
        throw std::invalid_argument("--jitter " + shortestReal(o.jitter) +
                                    ": allowed (0, 0.5] small diameters");
    if (!(o.speed >= 0.0 && o.speed <= 1.0))
        throw std::invalid_argument("--speed " + shortestReal(o.speed) +
                                    ": allowed [0, 1] (r.m.s. velocity, sigma/tau)");
    if (o.nearContact < 0 || o.nearContact > 1000)
        throw std::invalid_argument("--near-contact " + std::to_string(o.nearContact) +
                                    ": allowed 0 ... 1000 pairs");
}

TestState discriminatingState(const Scene& scene, const TestStateOptions& o) {
    checkTestStateOptions(o);
    TestState t;
    t.packing = preparePacking(scene);
    State& s = t.packing.state;
    Random rng(o.seed);
    const double smallest = *std::min_element(s.diameter.begin(), s.diameter.end());
    const double topVelocity =
        scene.shear.mode == ShearSpec::Mode::Velocity ? scene.shear.rate * s.box.Ly : 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        // Uniform within a disk of radius jitter·σ_small: every disk, so every net force moves.
        const double r = o.jitter * smallest * std::sqrt(rng.uniform());
        const double a = 2.0 * M_PI * rng.uniform();
        s.x[i] += r * std::cos(a);
        s.y[i] += r * std::sin(a);
        // Normal velocities by Box–Muller; boundary disks move as their walls do.
        const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
        const double g = std::sqrt(-2.0 * std::log(u1));
        if (s.role[i] == Role::Bulk) {
            s.vx[i] = o.speed * g * std::cos(2.0 * M_PI * u2);
            s.vy[i] = o.speed * g * std::sin(2.0 * M_PI * u2);
        } else {
            s.vx[i] = s.role[i] == Role::Top ? topVelocity : 0.0;
            s.vy[i] = 0.0;
        }
    }
    wrapIntoBox(s);
    // The touching bulk pairs of smallest overlap, each set to r = σ_ij(1 − 1e-12) by moving its
    // second disk along the pair's line (pairs sharing a disk are skipped).
    const std::vector<FramePair> pairs = framePairs(s, 0.0);
    std::vector<const FramePair*> touching;
    for (const FramePair& p : pairs)
        if (p.r < p.sigma && p.r > 0.0 && p.cls != PairClass::Boundary &&
            p.cls != PairClass::BulkBoundary)
            touching.push_back(&p);
    std::sort(touching.begin(), touching.end(), [](const FramePair* a, const FramePair* b) {
        return a->r / a->sigma > b->r / b->sigma;
    });
    std::vector<bool> moved(s.size(), false);
    int made = 0;
    for (const FramePair* p : touching) {
        if (made == o.nearContact) break;
        if (moved[p->i] || moved[p->j]) continue;
        const double target = p->sigma * (1.0 - 1e-12);
        const double shift = p->r - target; // r_i − r_j along r̂: j moves by shift·r̂
        s.x[p->j] += shift * p->dx / p->r;
        s.y[p->j] += shift * p->dy / p->r;
        moved[p->i] = moved[p->j] = true;
        ++made;
    }
    wrapIntoBox(s);
    // Judged with its own per-disk forces: every force-law model must be caught.
    auto engine = makeEngine("cells", scene.run.engineOptions());
    engine->prepare(s, scene.interaction);
    Result r;
    engine->evaluate(s, Request::all(), r);
    CheckFrame f;
    f.state = s;
    f.fx = r.fx;
    f.fy = r.fy;
    // The cell engine alone: this is granshear against itself.
    t.power = runCheck({f}, checkSettings(scene, {}, 0));
    t.mustCatch = forceLawModels(scene);
    for (WrongModel m : t.mustCatch) {
        const ModelPower& p = t.power.power[static_cast<std::size_t>(m)];
        if (!p.caught)
            throw std::invalid_argument(std::string("the state would not show the wrong model ") +
                                        wrongModel(m).name + " in its per-disk forces (" +
                                        p.reason +
                                        "): raise --jitter or --speed, or use a larger N0");
    }
    return t;
}

} // namespace granshear
