#include "check/Check.hpp"
#include "core/Version.hpp"

#include "engine/Engine.hpp"
#include "registry/EngineRegistry.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

namespace granshear {

namespace {
/// Scalar quantities: name, class, and where granshear's value is in a Result.
struct Scalar {
    const char* name;
    const char* cls;
    std::function<double(const Result&)> get;
};

const std::vector<Scalar>& scalars() {
    static const std::vector<Scalar> all = {
        {"energy", "energy", [](const Result& r) { return r.potentialEnergy; }},
        {"virial_xx", "virial", [](const Result& r) { return r.virialAll.xx; }},
        {"virial_xy", "virial", [](const Result& r) { return r.virialAll.xy; }},
        {"virial_yx", "virial", [](const Result& r) { return r.virialAll.yx; }},
        {"virial_yy", "virial", [](const Result& r) { return r.virialAll.yy; }},
        {"bulk_virial_xx", "bulk_virial", [](const Result& r) { return r.virialBulk.xx; }},
        {"bulk_virial_xy", "bulk_virial", [](const Result& r) { return r.virialBulk.xy; }},
        {"bulk_virial_yx", "bulk_virial", [](const Result& r) { return r.virialBulk.yx; }},
        {"bulk_virial_yy", "bulk_virial", [](const Result& r) { return r.virialBulk.yy; }},
        {"top_force_x", "wall_force", [](const Result& r) { return r.topForceX; }},
        {"top_force_y", "wall_force", [](const Result& r) { return r.topForceY; }},
        {"bottom_force_x", "wall_force", [](const Result& r) { return r.bottomForceX; }},
        {"bottom_force_y", "wall_force", [](const Result& r) { return r.bottomForceY; }},
    };
    return all;
}

/// The input checks (issue 22 §2) are quantities too, judged relatively to round-off (a mass
/// from a density, (4π/3) r³ ρ, is good to a few ulps) plus what printing moved the number.
constexpr double kInputRelTolerance = 1e-12;

std::string xmlEscaped(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
        case '&':
            o += "&amp;";
            break;
        case '<':
            o += "&lt;";
            break;
        case '>':
            o += "&gt;";
            break;
        case '"':
            o += "&quot;";
            break;
        default:
            o += c;
        }
    }
    return o;
}

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

bool isInputCheck(const QuantityVerdict& q) {
    return q.engine == "input";
}

std::string describe(const QuantityVerdict& q) {
    char b[512];
    const std::string where =
        q.worstId >= 0 ? " at atom id " + std::to_string(q.worstId) : std::string();
    std::snprintf(b, sizeof b,
                  "%s (%s): max |difference| %.3e > tolerance %.3e%s, step %lld (granshear "
                  "%.17g, other %.17g)",
                  q.quantity.c_str(), q.engine.c_str(), q.maxAbs, q.tolerance, where.c_str(),
                  static_cast<long long>(q.worstStep), q.granshearValue, q.otherValue);
    return b;
}

/// Adds one compared value to a quantity's verdict, which keeps the value closest to failing
/// (largest difference over its tolerance: frames differ in scale). A NaN answer counts as an
/// infinite difference.
void record(QuantityVerdict& q, double mine, double other, double tolerance, double scale,
            std::int64_t id, std::int64_t step) {
    const double d = std::abs(mine - other);
    const double dd = std::isnan(d) ? INFINITY : d;
    ++q.compared;
    if (q.compared > 1 && !(dd / tolerance > q.maxAbs / q.tolerance)) return;
    q.maxAbs = dd;
    q.tolerance = tolerance;
    q.maxRel = dd / scale;
    q.worstId = id;
    q.worstStep = step;
    q.granshearValue = mine;
    q.otherValue = other;
}

bool finiteResult(const Result& r) {
    auto finite = [](const std::vector<double>& v) {
        return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    return finite(r.fx) && finite(r.fy) &&
           std::isfinite(r.potentialEnergy + r.virialAll.xx + r.virialAll.xy + r.virialAll.yx +
                         r.virialAll.yy + r.virialBulk.xy + r.topForceX + r.topForceY +
                         r.bottomForceX + r.bottomForceY + r.maxPairForce);
}

/// What printing may have moved each quantity of one frame (issue 22 §3), split by the input
/// column it comes from: granshear evaluates at the printed positions and velocities, the other
/// code at its own, and the printed answers are rounded themselves.
struct RoundingBound {
    enum Source { Position, Velocity, Printed, Sources };
    std::array<std::vector<double>, Sources> force; ///< per disk
    std::map<std::string, std::array<double, Sources>> scalar;
};

RoundingBound roundingBound(const CheckFrame& f, const std::vector<FramePair>& pairs,
                            const Interaction& in, const State& s) {
    const std::size_t n = s.size();
    RoundingBound b;
    for (auto& v : b.force) v.assign(n, 0.0);
    for (const Scalar& q : scalars()) b.scalar[q.name] = {};
    auto at = [](const std::vector<double>& v, std::size_t i) { return v.empty() ? 0.0 : v[i]; };
    std::vector<double> dv(n);
    for (std::size_t i = 0; i < n; ++i) {
        dv[i] = at(f.roundVelocity, i);
        if (f.rebuiltDt > 0.0 && f.afterStep)
            dv[i] += 0.5 * f.rebuiltDt / s.mass[i] * at(f.roundForce, i);
        b.force[RoundingBound::Printed][i] = at(f.roundForce, i);
    }
    for (const FramePair& p : pairs) {
        if (p.cls == PairClass::Boundary) continue;
        // How far printing may have moved the separation, and the contact distance (the input's
        // diameters, which granshear replaced by the scene's).
        const double dr = at(f.roundPosition, p.i) + at(f.roundPosition, p.j) +
                          0.5 * (at(f.roundDiameter, p.i) + at(f.roundDiameter, p.j));
        if (!(p.r < p.sigma + dr)) continue;
        if (p.r <= dr) { // printing may have decided the pair's direction: any force it can have
            const double any =
                2.0 * (in.epsilon / p.sigma +
                       in.damping * std::hypot(s.vx[p.i] - s.vx[p.j], s.vy[p.i] - s.vy[p.j]));
            for (std::uint32_t d : {p.i, p.j}) b.force[RoundingBound::Position][d] += any;
            for (auto& [q, a] : b.scalar) a[RoundingBound::Position] += any * (p.sigma + dr);
            continue;
        }
        if (p.r < 1e-300) continue; // exactly coincident, as printed for both: no direction
        const double k = in.epsilon / (p.sigma * p.sigma);
        const double ux = p.dx / p.r, uy = p.dy / p.r;
        const double vx = s.vx[p.i] - s.vx[p.j], vy = s.vy[p.i] - s.vy[p.j];
        const double spring = p.r < p.sigma ? in.epsilon / p.sigma * (1.0 - p.r / p.sigma) : 0.0;
        const double force = std::abs(spring - in.damping * (vx * ux + vy * uy));
        // |δ(F r̂)| ≤ (k + (|F| + b|v_ij|)/r) δr + b δv: the spring's slope, the direction's
        // turn (of F and of v_n), and the dashpot.
        // Within dr of contact the pair may touch for one code and not the other: its dashpot,
        // b|v_n| at contact, may be there or not.
        const double flip =
            std::abs(p.r - p.sigma) <= dr ? in.damping * std::abs(vx * ux + vy * uy) : 0.0;
        const double pos = (k + (force + in.damping * std::hypot(vx, vy)) / p.r) * dr + flip;
        const double vel = in.damping * (dv[p.i] + dv[p.j]);
        for (std::uint32_t d : {p.i, p.j}) {
            b.force[RoundingBound::Position][d] += pos;
            b.force[RoundingBound::Velocity][d] += vel;
        }
        auto add = [&](const char* q, double posPart, double velPart) {
            auto& a = b.scalar[q];
            a[RoundingBound::Position] += posPart;
            a[RoundingBound::Velocity] += velPart;
        };
        add("energy", spring * dr, 0.0);
        const double w = p.cls == PairClass::BulkBoundary ? 0.5 : 1.0;
        for (const char* q : {"virial_xx", "virial_xy", "virial_yx", "virial_yy"})
            add(q, p.r * pos + force * dr, p.r * vel);
        for (const char* q :
             {"bulk_virial_xx", "bulk_virial_xy", "bulk_virial_yx", "bulk_virial_yy"})
            add(q, w * (p.r * pos + force * dr), w * p.r * vel);
        const Role ri = s.role[p.i], rj = s.role[p.j];
        if (ri == Role::Top || rj == Role::Top)
            for (const char* q : {"top_force_x", "top_force_y"}) add(q, pos, vel);
        if (ri == Role::Bottom || rj == Role::Bottom)
            for (const char* q : {"bottom_force_x", "bottom_force_y"}) add(q, pos, vel);
    }
    for (const auto& [q, u] : f.roundValue) b.scalar[q][RoundingBound::Printed] = u;
    return b;
}

/// What a frame's evaluation by one engine leaves for the power and the diagnosis.
struct EngineFrame {
    std::string name;
    std::map<std::string, double> tolerance; ///< per quantity class
    std::vector<double> resX, resY;          ///< other − granshear per compared disk (else 0)
    std::map<std::string, double> residual;  ///< per compared scalar
};

bool comparedDisk(const State& s, std::size_t i) {
    // Wall fixes overwrite boundary disks' forces: those are compared through the wall forces.
    return s.box.periodicY || s.role[i] == Role::Bulk;
}

/// One value a frame compared: its quantity's verdict, tolerance and residual (other − granshear),
/// and where it sits in a Result (a disk's x or y force, or a scalar).
struct Compared {
    QuantityVerdict& q;
    double tolerance, residual;
    std::size_t disk;     ///< per-disk force: the disk
    int component;        ///< 0 fx, 1 fy, −1 a scalar
    const Scalar* scalar; ///< the scalar, else null
    double of(const Result& r) const {
        return component == 0 ? r.fx[disk] : component == 1 ? r.fy[disk] : scalar->get(r);
    }
};

/// Every value one engine's evaluation of a frame compared, in a fixed order: each compared
/// disk's fx then fy, then the scalars in scalars() order.
template <class Slot, class Visit>
void forEachCompared(const EngineFrame& e, const State& s, Slot&& slot, Visit&& visit) {
    if (!e.resX.empty()) {
        QuantityVerdict& q = slot("force", e.name);
        const double tol = e.tolerance.at("force");
        for (std::size_t i = 0; i < s.size(); ++i) {
            if (!comparedDisk(s, i)) continue;
            visit(Compared{q, tol, e.resX[i], i, 0, nullptr});
            visit(Compared{q, tol, e.resY[i], i, 1, nullptr});
        }
    }
    for (const Scalar& sq : scalars()) {
        const auto it = e.residual.find(sq.name);
        if (it == e.residual.end()) continue;
        visit(Compared{slot(sq.name, e.name), e.tolerance.at(sq.cls), it->second, 0, -1, &sq});
    }
}

/// The quantities a wall force needs disks of: a quantity of a wall without disks is not compared.
bool hasWall(const State& s, const std::string& quantity) {
    const Role wall = quantity.rfind("top_", 0) == 0      ? Role::Top
                      : quantity.rfind("bottom_", 0) == 0 ? Role::Bottom
                                                          : Role::Bulk;
    return wall == Role::Bulk || std::find(s.role.begin(), s.role.end(), wall) != s.role.end();
}

std::string roundingSourceName(int source, const std::string& quantity, const PrintedInputs& in) {
    if (source == RoundingBound::Position) return "positions of " + in.state;
    if (source == RoundingBound::Velocity) return "velocities of " + in.state;
    if (quantity == "force") return "forces of " + (in.forces.empty() ? in.state : in.forces);
    return "column " + quantity + " of " + in.values;
}

std::string printFix(const QuantityVerdict& q, const PrintedInputs& in) {
    const int more = static_cast<int>(std::ceil(std::log10(std::max(q.rounding, 1.0)))) + 1;
    std::string how;
    if (q.roundingSource.find(" of " + in.state) != std::string::npos && in.dump)
        how = "dump_modify ID format float %.17g";
    else if (!in.values.empty() && q.roundingSource.find(in.values) != std::string::npos)
        how = "fix ave/time ... format \" %.17g\", or %.17g in your writer";
    else
        how = "write the numbers with %.17g (Python: f\"{x:.17g}\")";
    return q.quantity + ": the " + q.roundingSource + " as printed may move it by up to " +
           fmt("%.3g", q.rounding) + "x its tolerance " + fmt("%.3e", q.tolerance) +
           ": print at least " + std::to_string(more) + " more significant digits (" + how +
           ") or loosen --tol " +
           (quantityClass(q.quantity).empty() ? q.quantity : quantityClass(q.quantity));
}

const std::array<WrongModel, 3> kEssential = {WrongModel::Zero, WrongModel::Sign,
                                              WrongModel::Epsilon};
} // namespace

std::map<std::string, double> defaultCheckFactors() {
    return {{"force", 1e-10},
            {"energy", 1e-10},
            {"virial", 1e-10},
            {"bulk_virial", 1e-10},
            {"wall_force", 1e-10}};
}

std::string quantityClass(const std::string& quantity) {
    if (quantity == "force") return "force";
    for (const Scalar& s : scalars())
        if (quantity == s.name) return s.cls;
    return "";
}

std::vector<std::string> scalarQuantities() {
    std::vector<std::string> out;
    for (const Scalar& s : scalars()) out.emplace_back(s.name);
    return out;
}

CheckVerdict runCheck(const std::vector<CheckFrame>& frames, const CheckSettings& settings) {
    if (frames.empty()) throw std::invalid_argument("check: no frames to compare");
    std::map<std::string, double> factor = defaultCheckFactors();
    for (const auto& [k, v] : settings.factor) factor[k] = v;
    CheckVerdict verdict;
    verdict.frames = frames.size();
    verdict.referenceMaxDisks = settings.referenceMaxDisks;
    verdict.printed = settings.printed;
    verdict.sceneDt = settings.sceneDt;
    // One verdict per (quantity, engine), in a fixed order.
    std::map<std::pair<std::string, std::string>, QuantityVerdict> byKey;
    std::vector<std::pair<std::string, std::string>> order;
    auto slot = [&](const std::string& quantity, const std::string& engine) -> QuantityVerdict& {
        const auto key = std::make_pair(quantity, engine);
        auto it = byKey.find(key);
        if (it == byKey.end()) {
            order.push_back(key);
            it = byKey.emplace(key, QuantityVerdict{}).first;
            it->second.quantity = quantity;
            it->second.engine = engine;
            const std::string cls = quantityClass(quantity);
            it->second.factor = cls.empty() ? kInputRelTolerance : factor.at(cls);
        }
        return it->second;
    };
    std::map<std::string, std::string> notCompared; // quantity -> reason
    std::array<std::string, kWrongModels> cannot;   // a model's reason at every frame so far
    std::array<bool, kWrongModels> couldChange{};
    bool referenceRan = false;
    for (const CheckFrame& f : frames) {
        // granshear's model is evaluated with the scene's diameters, each disk's the nearest to
        // its input one (which is judged): a code with other diameters never agrees with itself.
        State s = f.state;
        for (std::size_t i = 0; i < s.size(); ++i) {
            // The input names types in dumps; a data file's disks are named by their role.
            auto label = [&] {
                if (!f.type.empty()) return "type " + std::to_string(f.type[i]);
                return std::string(s.role[i] == Role::Bulk     ? "a bulk disk"
                                   : s.role[i] == Role::Bottom ? "a bottom disk"
                                                               : "a top disk");
            };
            auto printed = [](const std::vector<double>& v, std::size_t k) {
                return v.empty() ? 0.0 : v[k];
            };
            if (!f.givenMass.empty()) {
                QuantityVerdict& q = slot("mass", "input");
                const double tol = q.factor * settings.mass + printed(f.roundMass, i);
                record(q, settings.mass, f.givenMass[i], tol, settings.mass, s.id[i], f.step);
                if (q.worstId == s.id[i] && q.worstStep == f.step) q.roundingSource = label();
            }
            QuantityVerdict& q = slot("diameter", "input");
            double nearest = settings.diameters.front();
            for (double d : settings.diameters)
                if (std::abs(d - s.diameter[i]) < std::abs(nearest - s.diameter[i])) nearest = d;
            record(q, nearest, s.diameter[i], q.factor * nearest + printed(f.roundDiameter, i),
                   nearest, s.id[i], f.step);
            if (q.worstId == s.id[i] && q.worstStep == f.step) q.roundingSource = label();
            s.diameter[i] = nearest;
        }
        std::vector<std::string> engines{"cells"};
        if (s.size() <= settings.referenceMaxDisks) engines.emplace_back("reference");
        referenceRan = referenceRan || engines.size() > 1;
        std::vector<EngineFrame> done;
        for (const std::string& name : engines) {
            EngineOptions eo;
            eo.skin = settings.skin;
            auto engine = makeEngine(name, eo);
            engine->prepare(s, settings.interaction);
            Result r;
            engine->evaluate(s, Request::all(), r);
            const double dMax = largestContactDistance(s);
            const double dMin = *std::min_element(s.diameter.begin(), s.diameter.end());
            const double eps = settings.interaction.epsilon;
            if (!finiteResult(r))
                throw std::invalid_argument(
                    "check: granshear's own evaluation of the frame at step " +
                    std::to_string(f.step) +
                    " is not finite (velocities or positions too large for the model)");
            const double F = std::clamp(r.maxPairForce, 1e-3 * eps / dMax, eps / dMin);
            const double rootP = std::sqrt(std::max(1.0, static_cast<double>(r.contactPairs)));
            EngineFrame e;
            e.name = name;
            const std::map<std::string, double> scale = {{"force", F},
                                                         {"energy", F * dMax * rootP},
                                                         {"virial", F * dMax * rootP},
                                                         {"bulk_virial", F * dMax * rootP},
                                                         {"wall_force", F * rootP}};
            for (const auto& [cls, sc] : scale) e.tolerance[cls] = factor.at(cls) * sc;
            if (!f.fx.empty()) {
                QuantityVerdict& q = slot("force", name);
                const double sc = scale.at("force");
                e.resX.assign(s.size(), 0.0);
                e.resY.assign(s.size(), 0.0);
                for (std::size_t i = 0; i < s.size(); ++i) {
                    if (!comparedDisk(s, i)) continue;
                    record(q, r.fx[i], f.fx[i], q.factor * sc, sc, s.id[i], f.step);
                    record(q, r.fy[i], f.fy[i], q.factor * sc, sc, s.id[i], f.step);
                    e.resX[i] = f.fx[i] - r.fx[i];
                    e.resY[i] = f.fy[i] - r.fy[i];
                }
            }
            for (const Scalar& sq : scalars()) {
                const auto it = f.values.find(sq.name);
                if (it == f.values.end()) continue;
                if (!hasWall(s, sq.name)) { // nothing on one side is never compared with 0
                    notCompared[sq.name] = std::string("no ") +
                                           (sq.name[0] == 't' ? "top" : "bottom") +
                                           " disks in the frame at step " + std::to_string(f.step);
                    continue;
                }
                QuantityVerdict& q = slot(sq.name, name);
                const double sc = scale.at(sq.cls);
                record(q, sq.get(r), it->second, q.factor * sc, sc, -1, f.step);
                e.residual[sq.name] = it->second - sq.get(r);
            }
            done.push_back(std::move(e));
        }
        // The frame's pairs, within reach of what printing may have moved.
        double reach = 0.0;
        for (double u : f.roundPosition) reach = std::max(reach, 2.0 * u);
        const std::vector<FramePair> pairs = framePairs(s, std::min(reach, 1.0));
        // What printing moved, against each compared value's tolerance.
        const RoundingBound bound = roundingBound(f, pairs, settings.interaction, s);
        auto noteRounding = [&](QuantityVerdict& q, const std::array<double, 3>& parts,
                                double tol) {
            const double total = parts[0] + parts[1] + parts[2];
            if (!(total / tol > q.rounding)) return;
            q.rounding = total / tol;
            const int src =
                static_cast<int>(std::max_element(parts.begin(), parts.end()) - parts.begin());
            q.roundingSource = roundingSourceName(src, q.quantity, settings.printed);
        };
        for (const EngineFrame& e : done)
            forEachCompared(e, s, slot, [&](const Compared& c) {
                noteRounding(c.q,
                             c.scalar ? bound.scalar.at(c.scalar->name)
                                      : std::array<double, 3>{bound.force[0][c.disk],
                                                              bound.force[1][c.disk],
                                                              bound.force[2][c.disk]},
                             c.tolerance);
            });
        // The wrong models: how far each moves every compared value, and how well it explains
        // the residual.
        ModelFrame mf;
        mf.state = &s;
        mf.pairs = &pairs;
        mf.interaction = settings.interaction;
        mf.fx = &f.fx;
        mf.fy = &f.fy;
        mf.rebuildDt = f.rebuiltDt;
        mf.sceneDt = settings.sceneDt;
        mf.afterStep = f.afterStep;
        std::array<Result, kSpringClasses + 1> basis; // the classes' springs, the dashpots
        for (const WrongModelInfo& w : wrongModels()) {
            const auto m = static_cast<std::size_t>(w.model);
            const std::string why = cannotChange(w.model, mf);
            if (why.empty())
                couldChange[m] = true;
            else if (cannot[m].empty())
                cannot[m] = why;
            const Result d = modelChange(w.model, mf);
            const int k = static_cast<int>(w.model) - static_cast<int>(WrongModel::KSmallSmall);
            if (k >= 0 && k < kSpringClasses) basis[static_cast<std::size_t>(k)] = d;
            if (w.model == WrongModel::NoDamping) basis[kSpringClasses] = d;
            for (const EngineFrame& e : done)
                forEachCompared(e, s, slot, [&](const Compared& c) {
                    const double change = c.of(d), t2 = c.tolerance * c.tolerance;
                    c.q.power[m] = std::max(c.q.power[m], std::abs(change) / c.tolerance);
                    c.q.diagnosis.modelDot[m] += c.residual * change / t2;
                    c.q.diagnosis.model2[m] += change * change / t2;
                });
        }
        // The residual on the classes' springs and the dashpots (the dashpots' forces are minus
        // what switching them off changes; a class's springs are its ×(1 + 1e-3) change over
        // 1e-3).
        const double unit[kSpringClasses + 1] = {1 / kWrongFactor, 1 / kWrongFactor,
                                                 1 / kWrongFactor, 1 / kWrongFactor, -1.0};
        for (const EngineFrame& e : done) {
            forEachCompared(e, s, slot, [&](const Compared& c) {
                Diagnosis& g = c.q.diagnosis;
                const double tol = c.tolerance;
                g.residual2 += c.residual * c.residual / (tol * tol);
                for (int a = 0; a <= kSpringClasses; ++a) {
                    const double va = c.of(basis[static_cast<std::size_t>(a)]) * unit[a] / tol;
                    g.dot[static_cast<std::size_t>(a)] += c.residual / tol * va;
                    for (int k = 0; k <= kSpringClasses; ++k)
                        g.gram[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)] +=
                            va * c.of(basis[static_cast<std::size_t>(k)]) * unit[k] / tol;
                }
            });
            if (e.resX.empty()) continue;
            // The worst pair of each class: the largest residual along the pair, both disks.
            Diagnosis& g = slot("force", e.name).diagnosis;
            const double tol = e.tolerance.at("force");
            for (const FramePair& p : pairs) {
                const int c = static_cast<int>(p.cls);
                if (c >= kSpringClasses || !(p.r < p.sigma) || p.r <= 0.0) continue;
                const double ux = p.dx / p.r, uy = p.dy / p.r;
                const double score = (std::abs(e.resX[p.i] * ux + e.resY[p.i] * uy) +
                                      std::abs(e.resX[p.j] * ux + e.resY[p.j] * uy)) /
                                     tol;
                const auto cc = static_cast<std::size_t>(c);
                if (score > g.worstPairScore[cc]) {
                    g.worstPairScore[cc] = score;
                    g.worstI[cc] = s.id[p.i];
                    g.worstJ[cc] = s.id[p.j];
                    g.worstPairStep[cc] = f.step;
                }
            }
        }
    }
    bool physics = false;
    for (const auto& key : order) physics = physics || key.second != "input";
    if (!physics) {
        std::string why = "check: nothing to compare: give per-disk forces (fx fy columns or "
                          "--forces) or values (--values)";
        for (const auto& [q, r] : notCompared) why += "; " + q + " not compared: " + r;
        throw std::invalid_argument(why);
    }
    for (const auto& key : order)
        if (byKey.at(key).compared == 0)
            throw std::invalid_argument("check: nothing to compare for " + key.first +
                                        ": every disk of every frame is a boundary disk, whose "
                                        "forces the wall fixes overwrite");
    verdict.engines = {"cells"};
    if (referenceRan) verdict.engines.emplace_back("reference");
    for (const auto& key : order) verdict.quantities.push_back(byKey.at(key));
    for (const auto& [q, r] : notCompared)
        if (!byKey.count({q, "cells"})) verdict.notCompared.emplace_back(q, r);
    // Each wrong model over every compared quantity.
    for (const WrongModelInfo& w : wrongModels()) {
        const auto m = static_cast<std::size_t>(w.model);
        ModelPower p;
        p.model = w.model;
        for (const QuantityVerdict& q : verdict.quantities) {
            if (isInputCheck(q) || !(q.power[m] > p.best)) continue;
            p.best = q.power[m];
            p.bestBy = q.quantity;
        }
        p.caught = p.best >= kCaughtFactor;
        if (!p.caught) {
            if (!couldChange[m])
                p.reason = cannot[m];
            else if (p.best == 0.0)
                p.reason = "changes none of the compared quantities (give the energy or the "
                           "virials with --values)";
            else
                p.reason = "moves " + p.bestBy + " by at most " + fmt("%.3g", p.best) +
                           "x its tolerance (caught needs " + fmt("%g", kCaughtFactor) + "x)";
        }
        verdict.power.push_back(p);
        const int k = static_cast<int>(w.model) - static_cast<int>(WrongModel::KSmallSmall);
        if (k >= 0 && k < kSpringClasses && p.best > 0.0)
            verdict.smallestK[static_cast<std::size_t>(k)] = kWrongFactor * kCaughtFactor / p.best;
    }
    verdict.model = {{"epsilon", settings.interaction.epsilon},
                     {"damping", settings.interaction.damping},
                     {"mass", settings.mass},
                     {"diameters", settings.diameters},
                     {"roles", settings.roles},
                     {"walled", !frames.front().state.box.periodicY},
                     {"tolerance_factors", factor},
                     {"caught_factor", kCaughtFactor}};
    return verdict;
}

std::string CheckVerdict::notJudgedReason() const {
    std::string why;
    for (const QuantityVerdict& q : quantities)
        if (!q.judgeable()) why += (why.empty() ? "" : "; ") + printFix(q, printed);
    if (!why.empty()) return "input printed with too few digits for the tolerance: " + why;
    std::string missed;
    for (const ModelPower& p : power)
        if (!p.caught &&
            std::find(kEssential.begin(), kEssential.end(), p.model) != kEssential.end())
            missed += std::string(missed.empty() ? "" : ", ") + wrongModel(p.model).name;
    if (missed.empty()) return "";
    return "the comparison would not have caught " + missed +
           ": at this state and these tolerances the compared quantities cannot tell these "
           "forces from zero or from a rescaled law (a force-balanced packing, nothing touching, "
           "or a tolerance above 1e-4 of its scale): pass the virial or energy (--values), use a "
           "perturbed state, or tighten --tol";
}

std::string CheckVerdict::verdict() const {
    // A difference printing cannot explain is a disagreement whatever else holds.
    for (const QuantityVerdict& q : quantities)
        if (!q.ok() && (q.judgeable() || q.maxAbs > q.tolerance * (1.0 + q.rounding)))
            return "disagree";
    return notJudgedReason().empty() && !quantities.empty() ? "agree" : "not_judged";
}

int CheckVerdict::exitCode() const {
    const std::string v = verdict();
    return v == "agree" ? 0 : v == "disagree" ? 1 : 2;
}

namespace {
/// A failing quantity's diagnosis (issue 22 §4): each class's best-fitting force scale, the
/// worst pair of each class, and the wrong models that leave the least of the residual.
struct Explained {
    std::array<double, kSpringClasses + 1> scale{};    ///< 1 + α per basis (NaN: no such forces)
    double explained = 0.0;                            ///< share of the residual² the fit explains
    std::vector<std::pair<WrongModel, double>> models; ///< (model, share of residual² left)
};

Explained explain(const Diagnosis& g) {
    Explained x;
    x.scale.fill(NAN);
    if (!(g.residual2 > 0.0)) return x;
    std::vector<int> used;
    for (int a = 0; a <= kSpringClasses; ++a)
        if (g.gram[static_cast<std::size_t>(a)][static_cast<std::size_t>(a)] > 0.0)
            used.push_back(a);
    if (!used.empty()) {
        const auto n = static_cast<Eigen::Index>(used.size());
        Eigen::MatrixXd G(n, n);
        Eigen::VectorXd b(n);
        for (Eigen::Index r = 0; r < n; ++r) {
            const auto ur = static_cast<std::size_t>(used[static_cast<std::size_t>(r)]);
            b(r) = g.dot[ur];
            for (Eigen::Index c = 0; c < n; ++c)
                G(r, c) = g.gram[ur][static_cast<std::size_t>(used[static_cast<std::size_t>(c)])];
        }
        const Eigen::VectorXd alpha = G.completeOrthogonalDecomposition().solve(b);
        for (Eigen::Index r = 0; r < n; ++r)
            x.scale[static_cast<std::size_t>(used[static_cast<std::size_t>(r)])] = 1.0 + alpha(r);
        x.explained = std::clamp(alpha.dot(b) / g.residual2, 0.0, 1.0);
    }
    for (const WrongModelInfo& w : wrongModels()) {
        const auto m = static_cast<std::size_t>(w.model);
        if (!(g.model2[m] > 0.0)) continue;
        const double left =
            (g.residual2 - 2.0 * g.modelDot[m] + g.model2[m]) / g.residual2; // |res − Δ|²/|res|²
        if (left < 0.25) x.models.emplace_back(w.model, std::max(left, 0.0));
    }
    std::sort(x.models.begin(), x.models.end(),
              [](const auto& a, const auto& b) { return a.second < b.second; });
    return x;
}

std::string diagnosisText(const QuantityVerdict& q, double sceneDt) {
    if (isInputCheck(q))
        return q.quantity + ": atom id " + std::to_string(q.worstId) + " (" + q.roundingSource +
               ") has " + fmt("%.17g", q.otherValue) + ", the scene's " + q.quantity + " is " +
               fmt("%.17g", q.granshearValue) +
               (q.quantity == "mass" ? " (a dump's masses are judged, never adopted)" : "") + "\n";
    const Explained x = explain(q.diagnosis);
    std::string o;
    std::string classes;
    for (int c = 0; c <= kSpringClasses; ++c) {
        const double sc = x.scale[static_cast<std::size_t>(c)];
        if (std::isnan(sc)) continue;
        classes += std::string(classes.empty() ? "" : ", ") +
                   (c < kSpringClasses ? pairClassName(static_cast<PairClass>(c)) : "damping") +
                   " x" + fmt("%.6g", sc);
        if (c < kSpringClasses && q.diagnosis.worstPairScore[static_cast<std::size_t>(c)] > 0.0)
            classes += " (worst pair " +
                       std::to_string(q.diagnosis.worstI[static_cast<std::size_t>(c)]) + "-" +
                       std::to_string(q.diagnosis.worstJ[static_cast<std::size_t>(c)]) + ", step " +
                       std::to_string(q.diagnosis.worstPairStep[static_cast<std::size_t>(c)]) + ")";
    }
    if (!classes.empty())
        o += "  best-fitting force scales: " + classes + "; they explain " +
             fmt("%.1f", 100.0 * x.explained) + "% of the residual\n";
    for (const auto& [m, left] : x.models) {
        o += "  explained by the wrong model " + std::string(wrongModel(m).name) + " (" +
             wrongModel(m).description + "): leaves " + fmt("%.2g", 100.0 * left) +
             "% of the residual";
        if (m == WrongModel::HalfStep || m == WrongModel::DensityMasses)
            o += "; frames after step 0 only: masses or half-step velocities; try "
                 "--half-step-dt " +
                 fmt("%g", sceneDt);
        if (m == WrongModel::KGeometric) o += "; give pair_coeff 1 2 explicitly";
        o += "\n";
    }
    return o;
}

/// A row's result: a difference printing may explain is not judged either way.
const char* rowResult(const QuantityVerdict& q) {
    if (q.ok()) return q.judgeable() ? "agree" : "unjudged";
    return q.judgeable() || q.maxAbs > q.tolerance * (1.0 + q.rounding) ? "DISAGREE" : "unjudged";
}

nlohmann::json finiteJson(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json("inf");
}
} // namespace

nlohmann::json CheckVerdict::json() const {
    nlohmann::json qs = nlohmann::json::array();
    for (const QuantityVerdict& q : quantities) {
        nlohmann::json moves = nlohmann::json::object(), caught = nlohmann::json::array();
        if (!isInputCheck(q))
            for (const WrongModelInfo& w : wrongModels()) {
                const double p = q.power[static_cast<std::size_t>(w.model)];
                moves[w.name] = finiteJson(p);
                if (q.caught(w.model)) caught.push_back(w.name);
            }
        nlohmann::json entry = {
            {"quantity", q.quantity},
            {"class", isInputCheck(q) ? "input" : quantityClass(q.quantity)},
            {"engine", q.engine},
            {"ok", q.ok()},
            {"judged", q.judgeable()},
            {"max_abs_difference", finiteJson(q.maxAbs)},
            {"max_relative_difference", finiteJson(q.maxRel)},
            {"tolerance", q.tolerance},
            {"tolerance_factor", q.factor},
            {"worst_atom_id", q.worstId >= 0 ? nlohmann::json(q.worstId) : nlohmann::json(nullptr)},
            {"worst_step", q.worstStep},
            {"granshear_value", finiteJson(q.granshearValue)},
            {"other_value", finiteJson(q.otherValue)},
            {"compared", q.compared}};
        if (!isInputCheck(q)) {
            entry["rounding_over_tolerance"] = finiteJson(q.rounding);
            entry["rounding_from"] = q.roundingSource;
            entry["power_over_tolerance"] = moves;
            entry["caught"] = caught;
        }
        if (!q.ok()) {
            const Explained x = explain(q.diagnosis);
            nlohmann::json scales = nlohmann::json::object(), models = nlohmann::json::array();
            for (int c = 0; c <= kSpringClasses; ++c)
                if (!std::isnan(x.scale[static_cast<std::size_t>(c)]))
                    scales[c < kSpringClasses ? pairClassName(static_cast<PairClass>(c))
                                              : "damping"] = x.scale[static_cast<std::size_t>(c)];
            for (const auto& [m, left] : x.models)
                models.push_back({{"model", wrongModel(m).name}, {"residual_left", left}});
            entry["diagnosis"] = {{"text", diagnosisText(q, sceneDt)},
                                  {"force_scales", scales},
                                  {"explained", x.explained},
                                  {"wrong_models", models}};
        }
        qs.push_back(entry);
    }
    nlohmann::json pw = nlohmann::json::array();
    for (const ModelPower& p : power)
        pw.push_back({{"model", wrongModel(p.model).name},
                      {"description", wrongModel(p.model).description},
                      {"caught", p.caught},
                      {"largest_move_over_tolerance", finiteJson(p.best)},
                      {"by", p.bestBy},
                      {"not_covered_because",
                       p.caught ? nlohmann::json(nullptr) : nlohmann::json(p.reason)}});
    nlohmann::json k = nlohmann::json::object();
    for (int c = 0; c < kSpringClasses; ++c) {
        const double d = smallestK[static_cast<std::size_t>(c)];
        k[pairClassName(static_cast<PairClass>(c))] = d > 0.0 ? nlohmann::json(d) : nullptr;
    }
    nlohmann::json nc = nlohmann::json::array();
    for (const auto& [q, why] : notCompared) nc.push_back({{"quantity", q}, {"reason", why}});
    const std::string v = verdict();
    return {{"verdict", v},
            {"not_judged_because",
             v == "not_judged" ? nlohmann::json(notJudgedReason()) : nlohmann::json(nullptr)},
            {"granshear", {{"version", GRANSHEAR_VERSION}, {"commit", gitCommit()}}},
            {"model", model},
            {"engines", engines},
            {"reference_max_disks", referenceMaxDisks},
            {"frames", frames},
            {"quantities", qs},
            {"not_compared", nc},
            {"power", pw},
            {"smallest_detectable_k_factor", k}};
}

std::string CheckVerdict::junit() const {
    long failures = 0, skipped = 0;
    for (const QuantityVerdict& q : quantities) failures += !q.ok();
    for (const ModelPower& p : power) skipped += !p.caught;
    const std::string why = notJudgedReason();
    const bool error = verdict() == "not_judged";
    const std::size_t tests = quantities.size() + power.size() + (error ? 1 : 0);
    std::string o = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n"
                    "  <testsuite name=\"granshear check\" tests=\"" +
                    std::to_string(tests) + "\" failures=\"" + std::to_string(failures) +
                    "\" errors=\"" + (error ? "1" : "0") + "\" skipped=\"" +
                    std::to_string(skipped) + "\">\n";
    for (const QuantityVerdict& q : quantities) {
        o += "    <testcase classname=\"granshear.check." + xmlEscaped(q.engine) + "\" name=\"" +
             xmlEscaped(q.quantity) + "\">\n";
        if (!isInputCheck(q)) {
            std::string caught;
            for (const WrongModelInfo& w : wrongModels())
                if (q.caught(w.model)) caught += std::string(caught.empty() ? "" : " ") + w.name;
            o += "      <properties>\n        <property name=\"caught\" value=\"" + caught +
                 "\"/>\n        <property name=\"rounding_over_tolerance\" value=\"" +
                 fmt("%.3g", q.rounding) + "\"/>\n      </properties>\n";
        }
        if (!q.ok())
            o += "      <failure message=\"" + xmlEscaped(describe(q)) + "\">" +
                 xmlEscaped(diagnosisText(q, sceneDt)) + "</failure>\n";
        o += "    </testcase>\n";
    }
    for (const ModelPower& p : power) {
        o += "    <testcase classname=\"granshear.check.power\" name=\"" +
             xmlEscaped(wrongModel(p.model).name) + "\"";
        o += p.caught ? "/>\n"
                      : ">\n      <skipped message=\"not covered: " + xmlEscaped(p.reason) +
                            "\"/>\n    </testcase>\n";
    }
    if (error)
        o += "    <testcase classname=\"granshear.check\" name=\"judged\">\n      <error "
             "message=\"not judged: " +
             xmlEscaped(why) + "\"/>\n    </testcase>\n";
    return o + "  </testsuite>\n</testsuites>\n";
}

std::string junitForError(const std::string& why) {
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n"
           "  <testsuite name=\"granshear check\" tests=\"1\" failures=\"0\" errors=\"1\">\n"
           "    <testcase classname=\"granshear.check\" name=\"input\">\n"
           "      <error message=\"" +
           xmlEscaped(why) + "\"/>\n    </testcase>\n  </testsuite>\n</testsuites>\n";
}

std::string CheckVerdict::table() const {
    std::string o;
    char b[640];
    std::snprintf(b, sizeof b, "%-16s %-10s %12s %12s %10s %9s %9s %7s  %s\n", "quantity", "engine",
                  "max |diff|", "tolerance", "compared", "worst id", "rounding", "caught",
                  "result");
    o += b;
    for (const QuantityVerdict& q : quantities) {
        int caught = 0;
        for (const WrongModelInfo& w : wrongModels()) caught += q.caught(w.model);
        const std::string c =
            isInputCheck(q) ? "-" : std::to_string(caught) + "/" + std::to_string(kWrongModels);
        std::snprintf(b, sizeof b, "%-16s %-10s %12.3e %12.3e %10ld %9s %9s %7s  %s\n",
                      q.quantity.c_str(), q.engine.c_str(), q.maxAbs, q.tolerance, q.compared,
                      q.worstId >= 0 ? std::to_string(q.worstId).c_str() : "-",
                      isInputCheck(q) ? "-" : fmt("%.2g", q.rounding).c_str(), c.c_str(),
                      rowResult(q));
        o += b;
    }
    for (const auto& [q, why] : notCompared) o += q + ": not compared (" + why + ")\n";
    o += "power: would the comparison have caught a code with this mistake? (a move of >= " +
         fmt("%g", kCaughtFactor) + "x the tolerance)\n";
    for (const ModelPower& p : power) {
        std::snprintf(b, sizeof b, "  %-18s %-50s %s\n", wrongModel(p.model).name,
                      wrongModel(p.model).description,
                      p.caught ? ("caught (" + p.bestBy + ", " + fmt("%.3g", p.best) + "x)").c_str()
                               : ("NOT COVERED: " + p.reason).c_str());
        o += b;
    }
    o += "smallest detectable k factor:";
    for (int c = 0; c < kSpringClasses; ++c) {
        const double d = smallestK[static_cast<std::size_t>(c)];
        o += std::string(c ? "," : "") + " " + pairClassName(static_cast<PairClass>(c)) + " " +
             (d > 0.0 ? "1 +- " + fmt("%.2g", d) : std::string("(no pairs)"));
    }
    o += "\n";
    for (const QuantityVerdict& q : quantities)
        if (!q.ok()) o += "disagreement: " + describe(q) + "\n" + diagnosisText(q, sceneDt);
    const std::string v = verdict();
    std::snprintf(b, sizeof b, "verdict: %s (%zu frames; engines: %s%s)\n",
                  v == "not_judged" ? "not judged" : v.c_str(), frames, engines[0].c_str(),
                  engines.size() > 1 ? ", reference" : " (reference skipped: frames too large)");
    o += b;
    if (v == "not_judged") o += "not judged: " + notJudgedReason() + "\n";
    return o;
}

} // namespace granshear
