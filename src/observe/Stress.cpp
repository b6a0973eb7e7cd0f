#include "observe/Stress.hpp"

#include "io/OutputSchema.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace granshear {

StressSample measureStress(const State& s, const Result& r, const StressBins& bins) {
    return measureStress(s, r, bulkBinMeans(s, bins));
}

StressSample measureStress(const State& s, const Result& r, const BinMeans& bm) {
    const std::vector<double>&mx = bm.vx, &my = bm.vy;
    double kxx = 0.0, kxy = 0.0, kyy = 0.0, kinetic = 0.0;
    StressSample out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (bm.binOfDisk[i] < 0) continue; // bulk disks only
        const auto b = static_cast<std::size_t>(bm.binOfDisk[i]);
        const double dvx = s.vx[i] - mx[b], dvy = s.vy[i] - my[b];
        kxx += s.mass[i] * dvx * dvx;
        kxy += s.mass[i] * dvx * dvy;
        kyy += s.mass[i] * dvy * dvy;
        kinetic += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]); // bulkKinetic's sum
    }
    out.kinetic = kinetic;
    const double V = s.box.Lx * s.box.Ly;
    const Tensor2& w = r.virialBulk;
    out.sigma = -(kxy + w.xy) / V;
    out.sigmaYX = -(kxy + w.yx) / V;
    out.pressure = (kxx + kyy + w.xx + w.yy) / (2.0 * V);
    out.topWall = -r.topForceX / s.box.Lx;
    out.bottomWall = r.bottomForceX / s.box.Lx;
    out.potential = r.potentialEnergy;
    out.contacts = r.contactPairs;
    return out;
}

ProfileAccumulator::ProfileAccumulator(const StressBins& bins) : bins_(bins) {
    const auto n = static_cast<std::size_t>(bins.count());
    vx.assign(n, 0.0);
    phi.assign(n, 0.0);
    sigmaXY.assign(n, 0.0);
}

void ProfileAccumulator::add(const State& s, const Result& r, const BinMeans& bm) {
    const std::vector<double>&mx = bm.vx, &my = bm.vy;
    std::vector<double> area(vx.size(), 0.0), stress(vx.size(), 0.0);
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (bm.binOfDisk[i] < 0) continue; // bulk disks only
        const auto b = static_cast<std::size_t>(bm.binOfDisk[i]);
        area[b] += 0.25 * std::numbers::pi * s.diameter[i] * s.diameter[i];
        stress[b] += s.mass[i] * (s.vx[i] - mx[b]) * (s.vy[i] - my[b]) + r.diskVirialXY[i];
    }
    for (std::size_t b = 0; b < vx.size(); ++b) {
        const double cell = s.box.Lx * bins_.height(static_cast<int>(b));
        vx[b] += mx[b];
        phi[b] += area[b] / cell;
        sigmaXY[b] += -stress[b] / cell;
    }
    ++samples_;
}

std::string ProfileAccumulator::csv() const {
    std::string out = csvHeader("profiles.csv");
    const auto n = static_cast<double>(samples_);
    char buf[256];
    for (std::size_t b = 0; b < vx.size(); ++b) {
        const int k = static_cast<int>(b);
        const int used = std::snprintf(buf, sizeof buf, "%zu,%.10g,%.10g,%.10g", b, bins_.lower(k),
                                       bins_.lower(k) + 0.5 * bins_.height(k), bins_.height(k));
        // A window with no samples has no means: empty cells, never zeros that look measured.
        if (samples_ > 0)
            std::snprintf(buf + used, sizeof buf - static_cast<std::size_t>(used),
                          ",%.10e,%.10e,%.10e\n", vx[b] / n, phi[b] / n, sigmaXY[b] / n);
        else
            std::snprintf(buf + used, sizeof buf - static_cast<std::size_t>(used), ",,,\n");
        out += buf;
    }
    return out;
}

std::vector<double> ProfileAccumulator::save() const {
    std::vector<double> v{static_cast<double>(samples_)};
    for (const auto* a : {&vx, &phi, &sigmaXY}) v.insert(v.end(), a->begin(), a->end());
    return v;
}

void ProfileAccumulator::restore(const std::vector<double>& v) {
    const std::size_t n = vx.size();
    if (v.size() != 1 + 3 * n || !(v[0] >= 0.0 && v[0] <= 0x1p53 && v[0] == std::floor(v[0])))
        throw std::invalid_argument("not a sample count and profiles of " + std::to_string(n) +
                                    " stress bins");
    samples_ = static_cast<long>(v[0]);
    std::size_t k = 1;
    for (auto* a : {&vx, &phi, &sigmaXY})
        for (double& x : *a) x = v[k++];
}

double topBoundaryX(const State& s) {
    double sum = 0.0;
    long n = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] == Role::Top) sum += s.unwrappedX(i), ++n;
    return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

double bulkKinetic(const State& s) {
    double k = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] == Role::Bulk) k += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
    return k;
}

} // namespace granshear
