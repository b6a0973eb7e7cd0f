/// `check` against codes with exactly one bug each (issue 22 §1): wherever the verdict's power
/// table says a wrong model is covered, a code with that mistake must be judged `disagree`; at
/// a force-balanced packing, codes the forces cannot tell apart are `not judged`, never agreed.
///
/// The other code here is MODEL.md §1's law written out once more, plainly, with the bug as a
/// switch: it shares nothing with the engines or with WrongModels.cpp.

#include "Support.hpp"
#include "check/Check.hpp"
#include "protocols/TestState.hpp"
#include "registry/EngineRegistry.hpp"
#include "scene/Scene.hpp"

#include <cmath>
#include <optional>

using namespace granshear;

namespace {

struct Answers {
    std::vector<double> fx, fy;
    std::map<std::string, double> values;
};

/// Another code's answers for s (its velocities those the code's damping used).
Answers otherCode(const State& s, std::optional<WrongModel> bug) {
    using M = WrongModel;
    const double eps = 1.0, b0 = 0.0375;
    const std::size_t n = s.size();
    auto is = [&](M m) { return bug && *bug == m; };
    Answers a;
    a.fx.assign(n, 0.0);
    a.fy.assign(n, 0.0);
    double energy = 0.0, w[4] = {0, 0, 0, 0}, wb[4] = {0, 0, 0, 0}, top[2] = {0, 0},
           bottom[2] = {0, 0};
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            const bool bi = s.role[i] != Role::Bulk, bj = s.role[j] != Role::Bulk;
            if (bi && bj && !is(M::BoundaryPairs)) continue;
            double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
            dx -= s.box.Lx * std::round(dx / s.box.Lx);
            if (s.box.periodicY) dy -= s.box.Ly * std::round(dy / s.box.Ly);
            const double r = std::sqrt(dx * dx + dy * dy);
            const bool si = s.diameter[i] < 1.2, sj = s.diameter[j] < 1.2, sl = si != sj;
            double sigma = 0.5 * (s.diameter[i] + s.diameter[j]);
            if (is(M::SigmaGeometric) && sl) sigma = std::sqrt(s.diameter[i] * s.diameter[j]);
            const bool touch = r < sigma || (is(M::ContactAtSigma) && r == sigma);
            if (!touch || r == 0.0) continue;
            double k = eps / (sigma * sigma);
            if (is(M::KGeometric) && sl) k = eps / (s.diameter[i] * s.diameter[j]);
            const bool boundary = bi || bj;
            if (is(M::Epsilon) || (is(M::KSmallSmall) && !boundary && si && sj) ||
                (is(M::KSmallLarge) && !boundary && sl) ||
                (is(M::KLargeLarge) && !boundary && !si && !sj) ||
                (is(M::KBulkBoundary) && boundary && !(bi && bj)))
                k *= 1.001;
            const double b = is(M::NoDamping) ? 0.0 : is(M::HalfDamping) ? 0.5 * b0 : b0;
            const double vn = ((s.vx[i] - s.vx[j]) * dx + (s.vy[i] - s.vy[j]) * dy) / r;
            double F = k * (sigma - r) - b * vn;
            double V = 0.5 * k * (sigma - r) * (sigma - r);
            if (is(M::Zero)) F = V = 0.0;
            if (is(M::Sign)) F = -F;
            const double fx = F * dx / r, fy = F * dy / r;
            a.fx[i] += fx, a.fy[i] += fy, a.fx[j] -= fx, a.fy[j] -= fy;
            energy += V;
            const double pw[4] = {dx * fx, dx * fy, dy * fx, dy * fy};
            const double share = bi && bj ? 0.0 : boundary && !is(M::BulkVirialWhole) ? 0.5 : 1.0;
            for (int c = 0; c < 4; ++c) w[c] += pw[c], wb[c] += share * pw[c];
            for (int side = 0; side < 2; ++side) { // the force on each wall from outside it
                const Role wall = side ? Role::Top : Role::Bottom;
                double* to = side ? top : bottom;
                const double on = (s.role[i] == wall) - (s.role[j] == wall);
                to[0] += on * fx, to[1] += on * fy;
            }
        }
    a.values = {
        {"energy", energy},           {"virial_xx", w[0]},       {"virial_xy", w[1]},
        {"virial_yx", w[2]},          {"virial_yy", w[3]},       {"bulk_virial_xx", wb[0]},
        {"bulk_virial_xy", wb[1]},    {"bulk_virial_yx", wb[2]}, {"bulk_virial_yy", wb[3]},
        {"top_force_x", top[0]},      {"top_force_y", top[1]},   {"bottom_force_x", bottom[0]},
        {"bottom_force_y", bottom[1]}};
    return a;
}

constexpr double kDt = 0.05;

/// A frame after a velocity-Verlet step of a code with `bug`, as `check --half-step-dt` reads
/// it: its half-step rebuild v − (dt/2m) f undone on the velocities the code's damping used.
CheckFrame frameOf(const State& used, std::optional<WrongModel> bug) {
    const bool dynamic = bug && (*bug == WrongModel::DensityMasses || *bug == WrongModel::HalfStep);
    const Answers a = otherCode(used, dynamic ? std::nullopt : bug);
    CheckFrame f;
    f.step = 10;
    f.state = used;
    f.fx = a.fx;
    f.fy = a.fy;
    f.values = a.values;
    f.afterStep = true;
    f.rebuiltDt = kDt;
    for (std::size_t i = 0; i < used.size(); ++i) {
        double per = 0.0; // the velocity check rebuilds, less the one used, per unit force
        if (bug == WrongModel::DensityMasses) { // its dump: v + (dt/2m') f, m' of density 1
            const double r = 0.5 * used.diameter[i];
            per = 0.5 * kDt * (1.0 / (4.0 * M_PI / 3.0 * r * r * r) - 1.0 / used.mass[i]);
        }
        if (bug == WrongModel::HalfStep) per = -0.5 * kDt / used.mass[i]; // forces at v itself
        f.state.vx[i] += per * a.fx[i];
        f.state.vy[i] += per * a.fy[i];
    }
    return f;
}

/// A sheared, moving walled state: every class of pair in contact, boundary disks overlapping.
State movingState() {
    return test::randomState(160, 0.95, true, 1.0, 21, 0.05, 0.02);
}

CheckSettings settings() {
    CheckSettings s;
    s.sceneDt = kDt;
    return s;
}

} // namespace

TEST(CheckPower, TheWrongModelsTableIsInTheEnumsOrder) { // wrongModel(m) indexes it
    ASSERT_EQ(wrongModels().size(), static_cast<std::size_t>(kWrongModels));
    for (int k = 0; k < kWrongModels; ++k)
        EXPECT_EQ(wrongModels()[static_cast<std::size_t>(k)].model, static_cast<WrongModel>(k));
}

TEST(CheckPower, ACorrectCodeAgreesAndEveryWrongModelIsCoveredOnAMovingState) {
    const CheckVerdict v = runCheck({frameOf(movingState(), std::nullopt)}, settings());
    EXPECT_EQ(v.verdict(), "agree") << v.table();
    for (const ModelPower& p : v.power)
        EXPECT_EQ(p.caught, p.model != WrongModel::ContactAtSigma)
            << static_cast<int>(p.model) << ": " << p.reason;
}

TEST(CheckPower, ACodeWithEachBugIsCaughtWhereTheTableSaysItIsCovered) {
    const State s = movingState();
    for (const WrongModelInfo& w : wrongModels()) {
        SCOPED_TRACE(w.name);
        const CheckVerdict v = runCheck({frameOf(s, w.model)}, settings());
        const ModelPower& p = v.power[static_cast<std::size_t>(w.model)];
        if (!p.caught) {
            EXPECT_EQ(w.model, WrongModel::ContactAtSigma) << p.reason; // no pair at r = σ here
            continue;
        }
        EXPECT_EQ(v.verdict(), "disagree") << v.table();
    }
}

TEST(CheckPower, AContactAtExactlySigmaWithADashpotIsCovered) {
    // Two small disks exactly one diameter apart, approaching; a third pair overlapping.
    State s;
    s.box = Box{4.0, 4.0, true};
    s.addDisk(1.0, 1.0, 1.0);
    s.addDisk(2.0, 1.0, 1.0);
    s.addDisk(1.0, 3.0, 1.4);
    s.addDisk(2.2, 3.0, 1.4);
    s.vx = {0.1, -0.1, 0.05, 0.0};
    const CheckVerdict right = runCheck({frameOf(s, std::nullopt)}, settings());
    EXPECT_EQ(right.verdict(), "agree") << right.table();
    EXPECT_TRUE(right.power[static_cast<std::size_t>(WrongModel::ContactAtSigma)].caught);
    const CheckVerdict wrong = runCheck({frameOf(s, WrongModel::ContactAtSigma)}, settings());
    EXPECT_EQ(wrong.verdict(), "disagree") << wrong.table();
}

TEST(CheckPower, TheSmallestDetectableKFactorIsWhatTheComparisonDetects) {
    const State s = movingState();
    CheckFrame f = frameOf(s, std::nullopt);
    f.values.clear();
    const CheckVerdict v = runCheck({f}, settings());
    const double d = v.smallestK[static_cast<std::size_t>(PairClass::SmallLarge)];
    ASSERT_GT(d, 0.0);
    // The small-large springs scaled by 1 + 3d (well beyond: caught) and by 1 + d/30 (within).
    auto scaled = [&](double by) {
        const Answers one = otherCode(s, std::nullopt),
                      more = otherCode(s, WrongModel::KSmallLarge);
        CheckFrame g = f;
        for (std::size_t i = 0; i < s.size(); ++i) {
            g.fx[i] = one.fx[i] + (more.fx[i] - one.fx[i]) * by / 1e-3;
            g.fy[i] = one.fy[i] + (more.fy[i] - one.fy[i]) * by / 1e-3;
        }
        return runCheck({g}, settings()).verdict();
    };
    EXPECT_EQ(scaled(3.0 * d), "disagree");
    EXPECT_EQ(scaled(d / 30.0), "agree");
}

TEST(CheckPower, AtAForceBalancedPackingZeroSignAndEpsilonAreNotJudged) {
    auto engine = makeEngine("cells");
    const State s = test::quenchedPacking(200, 0.9, 4, *engine);
    CheckFrame right = frameOf(s, std::nullopt);
    right.values.clear(); // per-disk forces only
    right.afterStep = false;
    right.rebuiltDt = 0.0;
    for (auto bug : {std::optional<WrongModel>{}, std::optional(WrongModel::Zero),
                     std::optional(WrongModel::Sign), std::optional(WrongModel::Epsilon)}) {
        CheckFrame f = right;
        const Answers a = otherCode(s, bug);
        f.fx = a.fx, f.fy = a.fy;
        const CheckVerdict v = runCheck({f}, settings());
        EXPECT_EQ(v.verdict(), "not_judged") << v.table();
        EXPECT_NE(v.notJudgedReason().find("force-balanced"), std::string::npos);
        EXPECT_EQ(v.exitCode(), 2);
        EXPECT_NE(v.junit().find("<error message=\"not judged"), std::string::npos);
    }
    // With the virial given, the same packing is judged: the right code agrees.
    const Answers a = otherCode(s, std::nullopt);
    right.values["virial_xy"] = a.values.at("virial_xy");
    right.values["virial_xx"] = a.values.at("virial_xx");
    const CheckVerdict v = runCheck({right}, settings());
    EXPECT_EQ(v.verdict(), "agree") << v.table();
    const auto j = v.json();
    EXPECT_TRUE(j["power"][0]["caught"].get<bool>());
    EXPECT_EQ(j["power"][9]["not_covered_because"], "relative normal velocities are zero");
    EXPECT_NE(v.junit().find("<skipped message=\"not covered: relative normal velocities"),
              std::string::npos);
}

TEST(CheckPower, ADisagreementSaysWhereToLook) {
    const State s = movingState();
    CheckFrame f = frameOf(s, WrongModel::KGeometric);
    f.values.clear();
    const CheckVerdict v = runCheck({f}, settings());
    ASSERT_EQ(v.verdict(), "disagree");
    const std::string t = v.table();
    EXPECT_NE(t.find("small-large x1.028"), std::string::npos) << t;
    EXPECT_NE(t.find("explained by the wrong model k_geometric"), std::string::npos) << t;
    EXPECT_NE(t.find("worst pair"), std::string::npos) << t;
    const CheckVerdict h = runCheck({frameOf(s, WrongModel::HalfStep)}, settings());
    EXPECT_NE(h.table().find("try --half-step-dt 0.05"), std::string::npos) << h.table();
    const auto j = v.json();
    EXPECT_EQ(j["model"]["damping"], 0.0375);
    EXPECT_NEAR(j["quantities"][2]["diagnosis"]["force_scales"]["small-large"].get<double>(),
                1.44 / 1.4, 1e-4);
}

TEST(CheckPower, ATestStateShowsEveryForceLawBugInItsPerDiskForces) {
    // The scene's quenched packing cannot tell these codes apart by forces; its test state can.
    const Scene sc = parseScene("[packing]\nN0 = 128\n", "test");
    const TestState t = discriminatingState(sc, TestStateOptions{});
    const State& s = t.packing.state;
    for (WrongModel m : t.mustCatch) {
        SCOPED_TRACE(wrongModel(m).name);
        CheckFrame f;
        f.state = s;
        const Answers a = otherCode(s, m);
        f.fx = a.fx, f.fy = a.fy;
        EXPECT_EQ(runCheck({f}, settings()).verdict(), "disagree");
    }
    CheckFrame right;
    right.state = s;
    const Answers a = otherCode(s, std::nullopt);
    right.fx = a.fx, right.fy = a.fy;
    EXPECT_EQ(runCheck({right}, settings()).verdict(), "agree");
    // A few pairs sit within 1e-12 of contact.
    int near = 0;
    for (const FramePair& p : framePairs(s, 0.0)) near += p.r < p.sigma && p.sigma - p.r < 1e-11;
    EXPECT_GE(near, 4);
    EXPECT_THROW(discriminatingState(sc, TestStateOptions{0.0}), std::invalid_argument);
}
