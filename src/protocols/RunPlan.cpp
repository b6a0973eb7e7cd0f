#include "protocols/RunPlan.hpp"

#include "core/StressBins.hpp"
#include "engine/Engine.hpp"
#include "protocols/Preparation.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"
#include "scene/SceneSchema.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string_view>
#include <utility>

namespace granshear {

namespace {
constexpr double kMaxContacts = 6.0; // largest contact number of a disk in 2D

/// ln γ and ln ω of the stability bound (γ = z b/m, ω = √(2 z ε/(σ² m))), finite whatever the
/// magnitudes; ln γ = −∞ without damping.
std::pair<double, double> logRates(const Interaction& in, double dMin, double mMin) {
    const double z = kMaxContacts;
    const double logGamma = in.damping > 0.0 ? std::log(z) + std::log(in.damping) - std::log(mMin)
                                             : -std::numeric_limits<double>::infinity();
    const double logOmega =
        0.5 * (std::log(2.0 * z) + std::log(in.epsilon) - std::log(mMin)) - std::log(dMin);
    return {logGamma, logOmega};
}
} // namespace

double stableTimeStep(const Interaction& in, double dMin, double mMin) {
    constexpr double z = kMaxContacts;
    const double kMax = in.epsilon / (dMin * dMin);
    const double omega2 = 2.0 * z * kMax / mMin;
    const double gamma = z * in.damping / mMin;
    if (gamma < 1e150 && omega2 < 1e300) return 2.0 / (gamma + std::sqrt(gamma * gamma + omega2));
    // The same in logarithms, scaled by the larger of γ and ω, so that nothing overflows: damping
    // 1e200 made the bound 0, damping 1e308 or a mass of 5e-324 made γ infinite and it NaN.
    const auto [logGamma, logOmega] = logRates(in, dMin, mMin);
    const double top = std::max(logGamma, logOmega);
    const double g = std::exp(logGamma - top), w = std::exp(logOmega - top);
    return 2.0 * std::exp(-top) / (g + std::sqrt(g * g + w * w));
}

namespace {

[[noreturn]] void refuse(const Scene& sc, const std::string& what) {
    throw SceneError(sc.source + ": " + what);
}

std::string num(double v) {
    return shortestReal(v);
}

/// Four digits; a count or length beyond the doubles is said so, never "inf".
std::string approx(double v) {
    if (std::isinf(v)) return v > 0 ? "over 1e308" : "below -1e308";
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
}

std::string bytesText(double b) {
    char t[32];
    if (b >= 1e9)
        std::snprintf(t, sizeof t, "%.1f GB", b / 1e9);
    else
        std::snprintf(t, sizeof t, "%.0f MB", std::ceil(b / 1e6));
    return t;
}

std::string secondsText(double s) {
    char t[32];
    if (s < 120.0)
        std::snprintf(t, sizeof t, "%.0f s", std::ceil(s));
    else if (s < 7200.0)
        std::snprintf(t, sizeof t, "%.0f min", s / 60.0);
    else if (s < 172800.0)
        std::snprintf(t, sizeof t, "%.1f h", s / 3600.0);
    else
        std::snprintf(t, sizeof t, "%.1f days", s / 86400.0);
    return t;
}

/// Whether `v` lies strictly inside the range of the scene key [table] name: a bound offered
/// in a refusal must be one the key can take.
bool insideRange(const char* table, const char* name, double v) {
    for (const SceneKey& k : sceneSchema())
        if (k.table == std::string_view(table) && k.name == std::string_view(name))
            return v > k.lo && v < k.hi;
    return false;
}

/// A number from a file of the form "KEY value" or a lone value; -1 when absent.
double readNumber(const std::string& path, const std::string& key) {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        std::string k;
        if (key.empty()) {
            double v;
            return (ls >> v) ? v : -1.0;
        }
        double v;
        if ((ls >> k) && k == key && (ls >> v)) return v;
    }
    return -1.0;
}

} // namespace

double checkTimeStep(const Scene& sc, double dMin, double mMin, bool warn) {
    const double bound = stableTimeStep(sc.interaction, dMin, mMin);
    if (sc.run.dt > bound) {
        // The key to blame: the damping where its rate γ sets the bound, else the stiffest
        // contact's frequency ω (ε over the smallest diameter and mass).
        const auto [logGamma, logOmega] = logRates(sc.interaction, dMin, mMin);
        // The scene's own mass is named as its key (mass = 5e-324 is the cause, not the damping).
        const std::string mass = mMin == sc.mass ? "[interaction] mass = " + num(mMin)
                                                 : "the lightest disk's mass " + num(mMin);
        const std::string cause =
            logGamma > logOmega
                ? "the damping: [interaction] damping = " + num(sc.interaction.damping) + " on " +
                      mass + " (rate 6 b/m)"
                : "the stiffest contact: [interaction] epsilon = " + num(sc.interaction.epsilon) +
                      " between the smallest disks (diameter " + num(dMin) + ", " + mass + ")";
        const std::string msg = bound > 0.0 ? "[run] dt = " + num(sc.run.dt) +
                                                  " exceeds the stability bound set by " + cause +
                                                  ": allowed (0, " + num(bound) + "]"
                                            : "no time step is stable: the bound set by " + cause +
                                                  " is below the smallest double";
        if (!sc.run.allowUnstableDt) refuse(sc, msg + " (or set allow_unstable_dt = true)");
        if (warn)
            std::fprintf(stderr, "granshear: warning: %s; running anyway (allow_unstable_dt)\n",
                         msg.c_str());
    }
    return bound;
}

double topBoundaryMass(const State& s) {
    double m = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] == Role::Top) m += s.mass[i];
    return m;
}

void checkTopDrive(const Scene& sc, double topMass, double Lx, double dMin) {
    if (sc.shear.mode != ShearSpec::Mode::Force || !(topMass > 0.0)) return;
    // The top boundary's displacement per step from the applied force alone, a·dt² with
    // a = Σ L_x / M_top: beyond a tenth of the smallest diameter no contact can hold it.
    const double kickPerStress = Lx / topMass * sc.run.dt * sc.run.dt;
    if (std::abs(sc.shear.stress) * kickPerStress <= 0.1 * dMin) return;
    char msg[320];
    std::snprintf(msg, sizeof msg,
                  "[shear] stress = %s drives the top boundary %.3g diameters per step before "
                  "any contact acts: allowed |stress| <= %.6g here (a tenth of a diameter per "
                  "step at dt = %g)",
                  shortestReal(sc.shear.stress).c_str(),
                  std::abs(sc.shear.stress) * kickPerStress / dMin, 0.1 * dMin / kickPerStress,
                  sc.run.dt);
    refuse(sc, msg);
}

void checkStartingSpeeds(const Scene& sc, const State& s, double dMin, const std::string& from) {
    // As for the top wall (planRun): a disk that moves half a diameter in a step has gone
    // through the disks it meets before any contact can push it aside, whatever the law.
    const double limit = 0.5 * dMin / sc.run.dt;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double speed = std::hypot(s.vx[i], s.vy[i]);
        if (s.role[i] != Role::Bulk || speed <= limit) continue;
        throw SceneError(from + ": disk id " + std::to_string(s.id[i]) + " starts at speed " +
                         approx(speed) + ", " + approx(speed * sc.run.dt) +
                         " per step at [run] dt = " + num(sc.run.dt) +
                         ": allowed speeds <= " + approx(limit) +
                         " (half the smallest diameter per step); the state's velocities, not the "
                         "force law, would throw it out of the scene");
    }
}

void checkShearable(const Scene& sc, const State& s) {
    const long nTop = std::count(s.role.begin(), s.role.end(), Role::Top);
    if (sc.shear.mode != ShearSpec::Mode::None && (s.box.periodicY || nTop == 0))
        refuse(sc, "[shear] mode = \"" + std::string(modeName(sc.shear.mode)) +
                       "\" needs a walled packing with top boundary disks; this one has none");
}

long stepCount(const Scene& sc, double Ly) {
    const RunSpec& run = sc.run;
    const double total = run.time > 0.0
                             ? std::ceil(run.time / run.dt)
                             : std::ceil(run.strain * Ly / (sc.shear.rate * Ly * run.dt));
    if (!(total >= 1.0 && total <= 1e15)) {
        // Every key of the count is named, with what each would need alone: a dt of 5e-324 is
        // as much the cause as the time it divides.
        const bool byTime = run.time > 0.0;
        const double length = byTime ? run.time : run.strain;
        const double perStep = byTime ? run.dt : sc.shear.rate * run.dt; // length per step
        std::string what = (byTime ? "[run] time = " : "[run] strain = ") + num(length) +
                           (byTime ? "" : " at [shear] rate = " + num(sc.shear.rate)) +
                           " with [run] dt = " + num(run.dt) + " gives " + approx(total) +
                           " steps: allowed 1 to 1e15 steps";
        if (total > 1e15) {
            std::string alone;
            auto either = [&](const char* table, const char* key, const char* op, double bound) {
                if (insideRange(table, key, bound))
                    alone += (alone.empty() ? " (" : ", or ") + std::string(key) + " " + op + " " +
                             approx(bound);
            };
            either("run", byTime ? "time" : "strain", "<=", 1e15 * perStep);
            if (!byTime) either("shear", "rate", ">=", length / (1e15 * run.dt));
            either("run", "dt", ">=", length / (1e15 * (byTime ? 1.0 : sc.shear.rate)));
            what += alone.empty() ? "" : alone + ")";
        }
        refuse(sc, what);
    }
    return static_cast<long>(total);
}

RunPlan planRun(const Scene& sc, const State* from) {
    RunPlan p;
    double dMin = 1.0, dMax = sc.sizeRatio, mMin = sc.mass;
    const bool walled = from ? !from->box.periodicY : sc.packing.walls;
    const auto engine = makeEngine(sc.run.engine, sc.run.engineOptions()); // its smallest box
    if (from) {
        if (from->size() == 0) refuse(sc, "the packing file holds no disks");
        p.disks = static_cast<long>(from->size());
        p.Lx = from->box.Lx;
        p.Ly = from->box.Ly;
        dMin = *std::min_element(from->diameter.begin(), from->diameter.end());
        dMax = *std::max_element(from->diameter.begin(), from->diameter.end());
        mMin = *std::min_element(from->mass.begin(), from->mass.end());
        checkShearable(sc, *from);
        checkStartingSpeeds(sc, *from, dMin,
                            sc.packing.from.empty() ? "the packing file" : sc.packing.from);
        const double need = engine->minimumPeriod(dMax);
        if (p.Lx < need || (!walled && p.Ly < need)) {
            // The disk that sets the bound, by its id: the file's one wide disk is the cause.
            const auto widest = static_cast<std::size_t>(
                std::max_element(from->diameter.begin(), from->diameter.end()) -
                from->diameter.begin());
            refuse(sc, "the packing file's box (" + num(p.Lx) + " x " + num(p.Ly) +
                           ") is too small for engine \"" + sc.run.engine +
                           "\": periodic lengths " + "must be >= " + num(need) +
                           " (2 (largest sigma + [run] skin = " + num(sc.run.skin) +
                           ")); the widest disk is atom id " + std::to_string(from->id[widest]) +
                           ", diameter " + num(dMax));
        }
    } else {
        const PackingGeometry g = packingGeometry(sc);
        p.disks = g.disks;
        p.Lx = p.Ly = g.L;
        const double abar = meanDiskArea(sc.sizeRatio);
        const double minPeriod = engine->minimumPeriod(dMax);
        if (g.L < minPeriod) {
            const double n0Min = std::ceil(sc.packing.phi * minPeriod * minPeriod / abar);
            refuse(sc, "[packing] N0 = " + std::to_string(sc.packing.N0) +
                           " at phi = " + num(sc.packing.phi) + " gives a box L = " + approx(g.L) +
                           " too small for engine \"" + sc.run.engine +
                           "\" (L >= " + num(minPeriod) +
                           " = 2 (size_ratio + skin)): N0 >= " + num(n0Min) + " here");
        }
        if (walled && !(g.h > 0.0))
            refuse(sc, "[packing] boundary_thickness = " + num(g.h) +
                           " leaves no boundary layers: allowed > 0 with walls (or walls = false)");
        if (walled) {
            // Each boundary layer L × h must hold enough disks to span L: φ L h/ā ≥ L/d̄.
            const double dMean = 0.5 * (1.0 + sc.sizeRatio);
            const double phiMin = abar / (dMean * g.h);
            // Beyond phi's own range no phi helps: the layers are too thin for these disks.
            if (phiMin > kLargestPhi)
                refuse(sc, "[packing] boundary_thickness = " + num(g.h) +
                               " is too thin for disks of size_ratio = " + num(sc.sizeRatio) +
                               ": a boundary layer would need " +
                               (std::isfinite(phiMin) ? "phi >= " + approx(phiMin)
                                                      : std::string("an infinite phi")) +
                               " to span the box, beyond phi's range (0, " + num(kLargestPhi) +
                               "]: allowed boundary_thickness >= " +
                               approx(abar / (dMean * sc.packing.phi)) +
                               " at phi = " + num(sc.packing.phi));
            if (sc.packing.phi < phiMin)
                refuse(sc, "[packing] phi = " + num(sc.packing.phi) +
                               " leaves the boundary layers (boundary_thickness = " + num(g.h) +
                               ") too few disks to span the box: allowed phi >= " + num(phiMin) +
                               " with walls (or walls = false)");
        }
    }
    if (sc.run.binWidth < StressBins::minWidth(p.Ly)) {
        // Wider bins are offered only where bin_width's range allows them.
        const double minWidth = StressBins::minWidth(p.Ly);
        const std::string widen = "bin_width >= L_y/1e6 = " + approx(minWidth) + " here";
        const bool widens = insideRange("run", "bin_width", minWidth);
        // A bin width of its default blames the box (phi = 1e-300 made L_y 1e151): a prepared
        // box is the scene's doing, L² = N0 ā/φ.
        if (sc.run.binWidth != RunSpec{}.binWidth || from)
            refuse(sc, "[run] bin_width = " + num(sc.run.binWidth) +
                           " makes more than 1e6 stress bins over L_y = " + approx(p.Ly) +
                           (widens ? ": allowed " + widen : ": no bin_width allowed spans it"));
        const double side = StressBins::kMaxBins * sc.run.binWidth;
        refuse(sc, "[packing] phi = " + num(sc.packing.phi) + " with N0 = " +
                       std::to_string(sc.packing.N0) + " makes a box L_y = " + approx(p.Ly) +
                       ", more than 1e6 stress bins of [run] bin_width = " + num(sc.run.binWidth) +
                       ": allowed phi >= " +
                       approx(static_cast<double>(sc.packing.N0) * meanDiskArea(sc.sizeRatio) /
                              (side * side)) +
                       " here" + (widens ? " (or " + widen + ")" : ""));
    }
    p.dtBound = checkTimeStep(sc, dMin, mMin, false); // warned about by the run itself
    p.unstableDt = sc.run.dt > p.dtBound;
    if (walled && sc.shear.mode == ShearSpec::Mode::Velocity &&
        !(sc.shear.rate * p.Ly * sc.run.dt <= 0.5 * dMin)) {
        // A wall that moves half a disk per step drives through the disks it meets in a step or
        // two, faster than any contact can push them aside.
        // The box is named with its cause: N0 = 1e8 makes the default rate too fast.
        const std::string box = from ? "the packing file's L_y = " + approx(p.Ly)
                                     : "L_y = " + approx(p.Ly) +
                                           " from [packing] N0 = " + std::to_string(sc.packing.N0) +
                                           ", phi = " + num(sc.packing.phi);
        refuse(sc, "[shear] rate = " + num(sc.shear.rate) + " moves the top boundary " +
                       approx(sc.shear.rate * p.Ly * sc.run.dt / dMin) +
                       " smallest diameters per step (rate L_y dt, " + box +
                       ", [run] dt = " + num(sc.run.dt) + "): allowed rate <= " +
                       num(0.5 * dMin / (p.Ly * sc.run.dt)) + " here (half of one per step)");
    }
    if (walled && sc.shear.mode == ShearSpec::Mode::Force) {
        // Before the run directory is claimed and the quench run: from the file's top disks, or
        // the top layer the scene prepares (L × h at phi, disks of one mass); the run checks
        // the exact mass again with the same message.
        const double expected = sc.packing.phi * p.Lx * sc.packing.boundaryThickness /
                                meanDiskArea(sc.sizeRatio) * sc.mass;
        checkTopDrive(sc, from ? topBoundaryMass(*from) : expected, p.Lx, dMin);
    }
    if (walled && sc.shear.mode != ShearSpec::Mode::None) {
        p.steps = stepCount(sc, p.Ly);
        if (sc.run.time == 0.0 && sc.run.averageFrom >= sc.run.strain)
            refuse(sc, "[run] average_from = " + num(sc.run.averageFrom) +
                           " is at or past the end of the run (strain = " + num(sc.run.strain) +
                           "): allowed [0, " + num(sc.run.strain) + ")");
    } else if (sc.run.time > 0.0) {
        p.steps = stepCount(sc, p.Ly);
    }
    // Rough figures measured on the development machine (2 cores): 0.7 kB per disk while
    // stepping plus the checkpoint's text, 8 MB for the program; CG quench time ~ N^1.6;
    // the cell engine ~2.5e7 disk-steps/s, the reference ~2e8 pairs/s.
    const auto n = static_cast<double>(p.disks);
    // The cell engine's Verlet list holds a 4-byte id per neighbour within σ_max + skin, about
    // (n/area) π (σ_max + skin)² of them per disk; the 1200 B above cover the default skin's
    // ~7, a large skin multiplies them (and the pair work with them).
    const double area =
        p.Lx * (walled ? p.Ly + 2.0 * (from ? 0.0 : sc.packing.boundaryThickness) : p.Ly);
    const double reach = dMax + sc.run.skin;
    const double neighbours = n / area * std::numbers::pi * reach * reach;
    const bool cells = sc.run.engine != "reference";
    p.memory = 8e6 + n * (1200.0 + (cells ? 4.0 * neighbours : 0.0));
    // The quench stops at max |F| < force_tolerance ε: below the smallest normal double that
    // goal is 0 or denormal, never met, and the minimiser ran 1e6 iterations to "diverged".
    const double smallest = std::numeric_limits<double>::min();
    if (!from && sc.packing.minimizer != "none" &&
        !(sc.packing.forceTolerance * sc.interaction.epsilon >= smallest)) {
        // The key given is blamed: a force_tolerance of 5e-324 is not epsilon's doing.
        const double eps = sc.interaction.epsilon, tol = sc.packing.forceTolerance;
        const bool byTolerance = tol != PackingSpec{}.forceTolerance;
        const std::string key = byTolerance ? "force_tolerance" : "epsilon",
                          other = byTolerance ? "epsilon" : "force_tolerance";
        refuse(sc, (byTolerance ? "[packing] " : "[interaction] ") + key + " = " +
                       num(byTolerance ? tol : eps) +
                       " makes the quench's force goal (force_tolerance x epsilon = " +
                       num(tol * eps) + ") smaller than the smallest normal double: allowed " +
                       key + " >= " + approx(smallest / (byTolerance ? eps : tol)) + " with " +
                       other + " = " + num(byTolerance ? eps : tol));
    }
    if (!from && sc.packing.minimizer != "none") p.quench = 7.3e-6 * std::pow(n, 1.6);
    const auto steps = static_cast<double>(p.steps);
    p.stepping = cells ? steps * n / 2.5e7 * std::max(1.0, neighbours / 7.0) : steps * n * n / 2e8;
    return p;
}

double availableMemory() {
    double avail = readNumber("/proc/meminfo", "MemAvailable:") * 1024.0;
    // The cgroup's limit, v2 first ("0::/path"), then v1 ("N:memory:/path").
    std::ifstream cg("/proc/self/cgroup");
    std::string line;
    while (std::getline(cg, line)) {
        const auto c2 = line.rfind(':');
        if (c2 == std::string::npos) continue;
        const std::string where = line.substr(c2 + 1);
        double limit = -1.0;
        if (line.rfind("0::", 0) == 0)
            limit = readNumber("/sys/fs/cgroup" + where + "/memory.max", "");
        else if (line.find(":memory:") != std::string::npos)
            limit = readNumber("/sys/fs/cgroup/memory" + where + "/memory.limit_in_bytes", "");
        if (limit > 0.0 && limit < 1e18 && (avail <= 0.0 || limit < avail)) avail = limit;
    }
    return std::max(avail, 0.0);
}

void checkMemory(const Scene& sc, const RunPlan& p) {
    const double avail = availableMemory();
    if (avail > 0.0 && p.memory > avail)
        refuse(sc, (!sc.packing.from.empty()
                        ? "the packing file's " + std::to_string(p.disks) + " disks"
                    : sc.packing.walls
                        ? "[packing] N0 = " + std::to_string(sc.packing.N0) +
                              " with boundary_thickness = " + num(sc.packing.boundaryThickness) +
                              " (" + std::to_string(p.disks) + " disks in all)"
                        : "[packing] N0 = " + std::to_string(sc.packing.N0)) +
                       " need an estimated " + bytesText(p.memory) +
                       " of memory; this machine can give " + bytesText(avail) +
                       " (MemAvailable, cgroup limit): allowed up to " + bytesText(avail) +
                       " (or --ignore-memory-limit)");
}

std::string describePlan(const RunPlan& p) {
    char dt[96];
    std::snprintf(dt, sizeof dt, ", dt bound %.4g%s", p.dtBound,
                  p.unstableDt ? " (exceeded: allow_unstable_dt)" : "");
    std::string t = "plan: " + std::to_string(p.disks) + " disks, " + std::to_string(p.steps) +
                    " steps" + dt + "; estimated memory " + bytesText(p.memory);
    if (p.quench > 0.0) t += ", quench ~" + secondsText(p.quench);
    return t + ", stepping ~" + secondsText(p.stepping) + " (rough)";
}

} // namespace granshear
