#include "protocols/ShearRun.hpp"

#include "constraints/LinearProfile.hpp"
#include "integrate/VelocityVerlet.hpp"
#include "io/AtomicFile.hpp"
#include "io/DataFile.hpp"
#include "observe/BlockAverage.hpp"
#include "observe/Stress.hpp"

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#ifndef GRANSHEAR_VERSION
#define GRANSHEAR_VERSION "unknown"
#endif
#ifndef GRANSHEAR_GIT_COMMIT
#define GRANSHEAR_GIT_COMMIT "unknown"
#endif

namespace granshear {

double stableTimeStep(const Interaction& in, double dMin, double mMin) {
    constexpr double z = 6.0; // largest contact number of a disk in 2D
    const double kMax = in.epsilon / (dMin * dMin);
    const double omega2 = 2.0 * z * kMax / mMin;
    const double gamma = z * in.damping / mMin;
    return 2.0 / (gamma + std::sqrt(gamma * gamma + omega2));
}

namespace {

std::atomic<bool> stopRequested{false};
extern "C" void onSignal(int) {
    stopRequested = true;
}

/// Mean unwrapped x of the top boundary (its rigid displacement defines the strain).
double topX(const State& s) {
    double sum = 0.0;
    long n = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] == Role::Top) sum += s.unwrappedX(i), ++n;
    return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

double kineticBulk(const State& s) {
    double k = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.role[i] == Role::Bulk) k += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
    return k;
}

std::string dumpFrame(const State& s, long step, double h) {
    std::ostringstream o;
    const bool walled = !s.box.periodicY;
    const double dSmall = *std::min_element(s.diameter.begin(), s.diameter.end());
    o << "ITEM: TIMESTEP\n"
      << step << "\nITEM: NUMBER OF ATOMS\n"
      << s.size() << "\nITEM: BOX BOUNDS pp " << (walled ? "ff" : "pp") << " pp\n";
    char buf[256];
    std::snprintf(buf, sizeof buf, "0 %.17g\n%.17g %.17g\n-0.5 0.5\n", s.box.Lx, walled ? -h : 0.0,
                  walled ? s.box.Ly + h : s.box.Ly);
    o << buf << "ITEM: ATOMS id type x y z vx vy radius\n";
    for (std::size_t i = 0; i < s.size(); ++i) {
        const int size = s.diameter[i] == dSmall ? 0 : 1;
        const int type = (s.role[i] == Role::Bulk ? 1 : s.role[i] == Role::Bottom ? 3 : 5) + size;
        std::snprintf(buf, sizeof buf, "%zu %d %.10g %.10g 0 %.10g %.10g %.10g\n", i + 1, type,
                      s.x[i], s.y[i], s.vx[i], s.vy[i], 0.5 * s.diameter[i]);
        o << buf;
    }
    return o.str();
}

nlohmann::json meanJson(const MeanError& m) {
    return {{"mean", m.mean}, {"error", m.error}, {"samples", m.samples}};
}

} // namespace

RunReport runScene(const Scene& sc, const PreparedPacking& pk, const std::string& dir) {
    State s = pk.state;
    const RunSpec& run = sc.run;
    const bool walled = !s.box.periodicY;
    const double Lx = s.box.Lx, Ly = s.box.Ly;
    auto refuse = [&](const std::string& what) { throw SceneError(sc.source + ": " + what); };

    // --- checks, before anything is written
    const double dMin = *std::min_element(s.diameter.begin(), s.diameter.end());
    const double mMin = *std::min_element(s.mass.begin(), s.mass.end());
    const double bound = stableTimeStep(sc.interaction, dMin, mMin);
    if (run.dt > bound) {
        char msg[256];
        std::snprintf(msg, sizeof msg,
                      "[run] dt = %g exceeds the stability bound %.4g of the stiffest contact "
                      "and damping: allowed (0, %.4g]",
                      run.dt, bound, bound);
        if (!run.allowUnstableDt) refuse(std::string(msg) + " (or set allow_unstable_dt = true)");
        std::fprintf(stderr, "granshear: warning: %s; running anyway (allow_unstable_dt)\n", msg);
    }
    const ShearSpec::Mode mode = sc.shear.mode;
    if (mode != ShearSpec::Mode::None && (!walled || pk.nTop == 0))
        refuse("[shear] mode = \"" + std::string(modeName(mode)) +
               "\" needs a walled packing with top boundary disks; this one has none");
    TopDrive drive;
    if (mode == ShearSpec::Mode::Velocity)
        drive = {TopDrive::Mode::Velocity, sc.shear.rate * Ly, 0.0};
    if (mode == ShearSpec::Mode::Force) drive = {TopDrive::Mode::Force, 0.0, sc.shear.stress * Lx};
    const double totalSteps = run.time > 0.0
                                  ? std::ceil(run.time / run.dt)
                                  : std::ceil(run.strain * Ly / (drive.velocity * run.dt));
    if (!(totalSteps >= 1.0 && totalSteps < 1e15))
        refuse("[run] strain/time gives no whole number of steps");
    const auto nSteps = static_cast<long>(totalSteps);

    EngineOptions eo;
    eo.skin = run.skin;
    auto engine = makeEngine(run.engine, eo);
    try {
        engine->prepare(s, sc.interaction);
    } catch (const std::invalid_argument& e) {
        refuse(std::string("packing refused by the engine: ") + e.what());
    }
    const StressBins bins(Ly, run.binWidth);

    std::filesystem::create_directories(dir);
    const PackingInfo info{pk.nBulk, pk.h, pk.phiQuench, sc.packing.seed};
    writeDataFile(dir + "/packing.data", s, info);

    // --- the run
    VelocityVerlet vv(*engine, run.dt, drive);
    vv.trackEnergy(true);
    if (sc.shear.linearProfile)
        vv.setConstraint([&bins](State& st, double u) { enforceLinearProfile(st, bins, u); });
    const Request sample{.energy = true, .virial = true, .contacts = true, .diskVirial = true};
    vv.start(s, sample);
    const double x0 = topX(s);
    const double k0 = kineticBulk(s), u0 = vv.result().potentialEnergy;

    stopRequested = false;
    auto oldInt = std::signal(SIGINT, onSignal);
    auto oldTerm = std::signal(SIGTERM, onSignal);
    const bool showProgress = run.progress && isatty(STDERR_FILENO);

    std::string series = "step,time,strain,top_x,top_vx,sigma,sigma_yx,pressure,top_wall_stress,"
                         "bottom_wall_stress,kinetic,potential,contacts\n";
    std::vector<double> sigma, sigmaYX, pressure, top, bottom;
    ProfileAccumulator profiles(bins);
    std::string dump;
    const auto t0 = std::chrono::steady_clock::now();
    auto lastProgress = t0;
    long step = 0;
    char row[512];
    for (step = 1; step <= nSteps && !stopRequested; ++step) {
        const bool sampling = step % run.sampleEvery == 0 || step == nSteps;
        vv.step(s, sampling ? sample : Request{});
        if (run.dumpEvery > 0 && step % run.dumpEvery == 0) dump += dumpFrame(s, step, pk.h);
        if (!sampling) continue;
        const StressSample m = measureStress(s, vv.result(), bins);
        const double gamma = (topX(s) - x0) / Ly;
        std::snprintf(row, sizeof row,
                      "%ld,%.10g,%.10g,%.12g,%.10g,%.10e,%.10e,%.10e,%.10e,%.10e,%.10e,%.10e,%ld\n",
                      step, vv.time(), gamma, topX(s), vv.topVelocity(), m.sigma, m.sigmaYX,
                      m.pressure, m.topWall, m.bottomWall, m.kinetic, m.potential, m.contacts);
        series += row;
        if (gamma >= run.averageFrom) {
            sigma.push_back(m.sigma);
            sigmaYX.push_back(m.sigmaYX);
            pressure.push_back(m.pressure);
            top.push_back(m.topWall);
            bottom.push_back(m.bottomWall);
            profiles.add(s, vv.result());
        }
        const auto now = std::chrono::steady_clock::now();
        if (showProgress && now - lastProgress > std::chrono::milliseconds(500)) {
            lastProgress = now;
            const double el = std::chrono::duration<double>(now - t0).count();
            const double rate = step / el;
            std::fprintf(stderr, "\r  step %ld/%ld  strain %.4f  %.0f steps/s  %.0f s left   ",
                         step, nSteps, gamma, rate, (nSteps - step) / rate);
        }
    }
    --step;
    if (showProgress) std::fprintf(stderr, "\n");
    std::signal(SIGINT, oldInt);
    std::signal(SIGTERM, oldTerm);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // --- outputs
    Result last;
    engine->evaluate(s, Request{.energy = true}, last);
    const double dK = kineticBulk(s) - k0, dU = last.potentialEnergy - u0;
    const EnergyBudget& eb = vv.energyBudget();
    const double residual = eb.workByTop - eb.dissipated - (dK + dU);

    const MeanError mSigma = blockAverage(sigma), mTop = blockAverage(top),
                    mBottom = blockAverage(bottom);
    nlohmann::json balance;
    if (walled && mode != ShearSpec::Mode::None && mTop.samples > 1) {
        const double walls = 2.0 * std::hypot(mTop.error, mBottom.error);
        const double bulk =
            2.0 * std::hypot(mSigma.error, 0.5 * std::hypot(mTop.error, mBottom.error));
        const bool wallsAgree = std::abs(mTop.mean - mBottom.mean) <= walls;
        const bool bulkAgrees = std::abs(mSigma.mean - 0.5 * (mTop.mean + mBottom.mean)) <= bulk;
        balance = {
            {"steady", wallsAgree && bulkAgrees},
            {"walls_differ_by", mTop.mean - mBottom.mean},
            {"walls_allowed", walls},
            {"bulk_minus_walls", mSigma.mean - 0.5 * (mTop.mean + mBottom.mean)},
            {"bulk_allowed", bulk},
            {"verdict", wallsAgree && bulkAgrees
                            ? "steady: wall stresses agree with each other and the bulk"
                            : "NOT steady: wall stresses disagree beyond two standard errors"}};
    }
    nlohmann::json sceneJson;
    {
        std::ostringstream js;
        js << toml::json_formatter{toml::parse(sceneToToml(sc))};
        sceneJson = nlohmann::json::parse(js.str());
    }
    const PackingDiagnostics& d = pk.diagnostics;
    nlohmann::json summary = {
        {"status", stopRequested ? "interrupted" : "complete"},
        {"program",
         {{"name", "granshear"},
          {"version", GRANSHEAR_VERSION},
          {"git_commit", GRANSHEAR_GIT_COMMIT}}},
        {"scene", sceneJson},
        {"seed", sc.packing.seed},
        {"geometry",
         {{"N0_target", sc.packing.N0},
          {"N_bulk", pk.nBulk},
          {"N_top", pk.nTop},
          {"N_bottom", pk.nBottom},
          {"Lx", Lx},
          {"Ly", Ly},
          {"h", pk.h},
          {"phi_quench_box", pk.phiQuench},
          {"phi_bulk", pk.phiBulk}}},
        {"quench",
         {{"method", pk.quench.method},
          {"converged", pk.quench.converged},
          {"iterations", pk.quench.iterations},
          {"energy", d.energy},
          {"max_force", d.maxForce},
          {"pressure", d.pressure},
          {"contact_number", d.contactNumber},
          {"rattlers", d.rattlers},
          {"unjammed", d.unjammed}}},
        {"window",
         {{"from_strain", run.averageFrom}, {"samples", static_cast<long>(sigma.size())}}},
        {"means",
         {{"sigma", meanJson(mSigma)},
          {"sigma_yx", meanJson(blockAverage(sigmaYX))},
          {"pressure", meanJson(blockAverage(pressure))},
          {"top_wall_stress", meanJson(mTop)},
          {"bottom_wall_stress", meanJson(mBottom)}}},
        {"momentum_balance", balance},
        {"energy_budget",
         {{"work_by_top", eb.workByTop},
          {"dissipated", eb.dissipated},
          {"delta_kinetic", dK},
          {"delta_potential", dU},
          {"residual", residual}}},
        {"performance",
         {{"steps", step},
          {"seconds", seconds},
          {"steps_per_second", step / seconds},
          {"atom_steps_per_second", step * static_cast<double>(s.size()) / seconds},
          {"list_builds", engine->rebuildCount()},
          {"engine", run.engine}}}};

    writeFileAtomically(dir + "/timeseries.csv", series);
    writeFileAtomically(dir + "/profiles.csv", profiles.csv());
    writeDataFile(dir + "/final.data", s, info);
    if (!dump.empty()) writeFileAtomically(dir + "/dump.lammpstrj", dump);
    writeFileAtomically(dir + "/summary.json", summary.dump(2) + "\n");

    RunReport rep;
    rep.steps = step;
    rep.seconds = seconds;
    rep.interrupted = stopRequested;
    rep.meanSigma = mSigma.mean;
    return rep;
}

} // namespace granshear
