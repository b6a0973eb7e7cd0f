#include "integrate/VelocityVerlet.hpp"

#include "core/InstructionSet.hpp"
#include "core/Threads.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>

namespace granshear {

VelocityVerlet::VelocityVerlet(Engine& engine, double dt, TopDrive drive)
    : engine_(engine), dt_(dt), drive_(drive) {
    detail::checkIntegrator(name(), dt, drive, true);
}

void VelocityVerlet::measure(const State& s) {
    topMass_ = 0.0;
    top_.clear();
    kick_.assign(s.size(), 0.0);
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Bulk) kick_[i] = 0.5 * dt_ / s.mass[i]; // as LAMMPS's dtf / m
        if (s.role[i] != Role::Top) continue;
        topMass_ += s.mass[i];
        top_.push_back(i);
    }
    if (drive_.mode == TopDrive::Mode::Force && topMass_ == 0.0)
        throw std::invalid_argument(
            "shear mode force needs top boundary disks: the scene has none");
}

VelocityVerlet::Memory VelocityVerlet::memory() const {
    if (pending_)
        throw std::logic_error("VelocityVerlet::memory(): a final half kick is deferred (settle)");
    return {result_, topVelocity_, steps_, budget_};
}

void VelocityVerlet::resume(const State& s, const Memory& m) {
    pending_ = false;
    measure(s);
    result_ = m.result;
    topVelocity_ = m.topVelocity;
    steps_ = m.steps;
    budget_ = m.budget;
}

void VelocityVerlet::reordered(const State& s, const Permutation& order) {
    const auto follow = [&](auto& v) {
        if (v.size() == order.size()) v = permuted(v, order); // else not computed or asked for
    };
    follow(result_.fx);
    follow(result_.fy);
    follow(result_.contacts);
    follow(result_.diskVirialXY);
    const Permutation where = inverse(order);
    for (auto& [i, j] : result_.contactList) {
        i = where[i], j = where[j];
        if (i > j) std::swap(i, j);
    }
    std::sort(result_.contactList.begin(), result_.contactList.end());
    measure(s);
}

void VelocityVerlet::start(State& s, const Request& request) {
    pending_ = false;
    measure(s);
    topVelocity_ = drive_.mode == TopDrive::Mode::Fixed ? 0.0 : drive_.velocity;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s.role[i] == Role::Bulk) continue;
        s.vx[i] = s.role[i] == Role::Top ? topVelocity_ : 0.0;
        s.vy[i] = 0.0;
    }
    engine_.evaluate(s, withBudget(request), result_);
}

namespace {

// Branch-free over all disks (boundary disks have factor 0), so the loop vectorises.
GRANSHEAR_CLONES_AVX2 void kick(double* __restrict vx, double* __restrict vy,
                                const double* __restrict fx, const double* __restrict fy,
                                const double* __restrict factor, std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) {
        vx[i] += factor[i] * fx[i];
        vy[i] += factor[i] * fy[i];
    }
}

/// The bits of a squared speed, its sign cleared (a NaN's may be set), as an integer: for doubles
/// >= 0 (and NaN, above every other) they order as the values do, and an integer maximum
/// vectorises where a double's would not without -ffast-math.
inline std::int64_t orderedBits(double v2) {
    std::int64_t bits;
    std::memcpy(&bits, &v2, sizeof bits);
    return bits & std::numeric_limits<std::int64_t>::max();
}

// Each disk is folded back into the box after it moves (as wrapIntoBox), chunk by chunk: a chunk
// moves in one loop without branches, which vectorises, and is folded only if one of its disks
// left the box (few do in a step; one that stays inside wrapAxis leaves as it is). Kicks: the
// half kicks (kick()'s operations) each disk takes just before it moves, 1 or 2. Returns the
// largest squared speed a disk moved at (NaN if any speed was NaN).
template <int Kicks>
GRANSHEAR_INLINE inline double
move(double* __restrict x, double* __restrict y, int* __restrict imageX, int* __restrict imageY,
     double* __restrict vx, double* __restrict vy, const double* __restrict fx,
     const double* __restrict fy, const double* __restrict factor, double dt, Box box,
     std::size_t lo, std::size_t hi) {
    constexpr std::size_t kChunk = 64;
    const double Lx = box.Lx, Ly = box.Ly;
    const int periodicY = box.periodicY;
    std::int64_t fastest = 0;
    for (std::size_t from = lo; from < hi; from += kChunk) {
        const std::size_t to = std::min(from + kChunk, hi);
        int left = 0;
        for (std::size_t i = from; i < to; ++i) {
            for (int k = 0; k < Kicks; ++k) {
                vx[i] += factor[i] * fx[i];
                vy[i] += factor[i] * fy[i];
            }
            x[i] += dt * vx[i];
            y[i] += dt * vy[i];
            left |= (!insideAxis(x[i], Lx)) | (periodicY & (!insideAxis(y[i], Ly)));
            fastest = std::max(fastest, orderedBits(vx[i] * vx[i] + vy[i] * vy[i]));
        }
        if (!left) continue;
        for (std::size_t i = from; i < to; ++i) {
            wrapAxis(x[i], imageX[i], Lx);
            if (periodicY) wrapAxis(y[i], imageY[i], Ly);
        }
    }
    double v2;
    std::memcpy(&v2, &fastest, sizeof v2);
    return v2;
}

// `kicks` (1 or 2: this step's first half kick, after the deferred final one of the last step)
// and the drift, in one pass.
GRANSHEAR_CLONES_AVX2 double kicksAndDrift(int kicks, double* __restrict x, double* __restrict y,
                                           int* __restrict imageX, int* __restrict imageY,
                                           double* __restrict vx, double* __restrict vy,
                                           const double* __restrict fx, const double* __restrict fy,
                                           const double* __restrict factor, double dt, Box box,
                                           std::size_t lo, std::size_t hi) {
    return kicks == 2 ? move<2>(x, y, imageX, imageY, vx, vy, fx, fy, factor, dt, box, lo, hi)
                      : move<1>(x, y, imageX, imageY, vx, vy, fx, fy, factor, dt, box, lo, hi);
}

} // namespace

double VelocityVerlet::halfKick(State& s) {
    double* vx = s.vx.data();
    double* vy = s.vy.data();
    const double* fx = result_.fx.data();
    const double* fy = result_.fy.data();
    const double* factor = kick_.data();
    forRanges(s.size(), kDisksPerRange,
              [=](std::size_t lo, std::size_t hi) { kick(vx, vy, fx, fy, factor, lo, hi); });
    const double topForce = this->topForce();
    kickTop(s, topForce);
    return topForce;
}

void VelocityVerlet::kickTop(State& s, double topForce) {
    if (drive_.mode != TopDrive::Mode::Force) return;
    topVelocity_ += 0.5 * dt_ * (drive_.force + topForce) / topMass_;
    for (std::size_t i : top_) s.vx[i] = topVelocity_;
}

double VelocityVerlet::topForce() const {
    double sum = 0.0;
    for (std::size_t i : top_) sum += result_.fx[i];
    return sum;
}

void VelocityVerlet::finalKick(State& s) {
    halfKick(s);
    if (!constraint_) return;
    auto bulkKinetic = [&s] {
        double k = 0.0;
        for (std::size_t i = 0; i < s.size(); ++i)
            if (s.role[i] == Role::Bulk)
                k += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
        return k;
    };
    const double before = trackEnergy_ ? bulkKinetic() : 0.0;
    constraint_(s, topVelocity_);
    if (trackEnergy_) budget_.workByConstraint += bulkKinetic() - before;
}

void VelocityVerlet::settle(State& s) {
    if (!pending_) return;
    pending_ = false;
    finalKick(s);
}

void VelocityVerlet::step(State& s, const Request& sample) {
    const double power0 = result_.dampingPower;
    const double topForce0 = topForce();
    int kicks = 1;
    if (pending_ && !constraint_) {
        // The last step's final half kick and this one's first, with the drift, in one pass: the
        // top's velocity takes both half kicks first (its disks' factor is 0), as halfKick does.
        pending_ = false;
        kickTop(s, topForce0);
        kicks = 2;
    } else {
        settle(s); // the last step's final half kick (with the constraint after it)
    }
    // This step's first half kick with the drift in one pass, the top's velocity first, as
    // above. Every disk drifts: top disks have vx = topVelocity and vy = 0, bottom disks v = 0.
    kickTop(s, topForce0);
    // The largest squared speed of the drift, over the ranges (a maximum: any split, any order).
    double fastest2 = 0.0;
    std::mutex merging;
    forRanges(s.size(), kDisksPerRange, [&](std::size_t lo, std::size_t hi) {
        const double v2 = kicksAndDrift(
            kicks, s.x.data(), s.y.data(), s.imageX.data(), s.imageY.data(), s.vx.data(),
            s.vy.data(), result_.fx.data(), result_.fy.data(), kick_.data(), dt_, s.box, lo, hi);
        const std::lock_guard lock(merging);
        fastest2 = v2 > fastest2 || std::isnan(v2) ? v2 : fastest2; // a NaN stays
    });
    Request request = withBudget(sample);
    request.movedAtMost = dt_ * std::sqrt(fastest2); // each disk moved by dt v
    const double u = topVelocity_; // the top moves at this velocity during the drift
    engine_.evaluate(s, request, result_);
    const double topForce1 = topForce();
    if (defer_)
        pending_ = true;
    else
        finalKick(s);
    if (trackEnergy_) {
        budget_.workByTop -= u * dt_ * 0.5 * (topForce0 + topForce1);
        budget_.dissipated -= dt_ * 0.5 * (power0 + result_.dampingPower);
    }
    ++steps_;
}

} // namespace granshear
