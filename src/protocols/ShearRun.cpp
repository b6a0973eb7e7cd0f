#include "protocols/ShearRun.hpp"

#include "constraints/LinearProfile.hpp"
#include "integrate/VelocityVerlet.hpp"
#include "io/AtomicFile.hpp"
#include "io/Checkpoint.hpp"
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
        std::snprintf(buf, sizeof buf, "%lld %d %.17g %.17g 0 %.17g %.17g %.17g\n",
                      static_cast<long long>(s.id[i]), type, s.x[i], s.y[i], s.vx[i], s.vy[i],
                      0.5 * s.diameter[i]);
        o << buf;
    }
    return o.str();
}

nlohmann::json meanJson(const MeanError& m) {
    return {{"mean", m.mean}, {"error", m.error}, {"samples", m.samples}};
}

/// The state of one run between steps, so that it can be checkpointed and resumed.
class ShearRunner {
public:
    ShearRunner(const Scene& sc, std::string dir) : sc_(sc), dir_(std::move(dir)) {}

    /// Checks everything, then writes scene.toml and packing.data and computes first forces.
    void begin(const PreparedPacking& pk);
    void resume(const Checkpoint& c);
    RunReport loop(const RunControl& control);

private:
    void setUp(); // engine, integrator, bins, step count: shared by begin and resume
    void sample();
    /// Empty when the state is sound; else what went wrong, where, and the likely cause.
    std::string instability(const StressSample& m) const;
    Checkpoint checkpoint() const;
    void writeOutputs(const std::string& status);
    [[noreturn]] void refuse(const std::string& what) const {
        throw SceneError(sc_.source + ": " + what);
    }

    Scene sc_;
    std::string dir_;
    State s_;
    PackingInfo info_;
    nlohmann::json packingJson_;
    std::unique_ptr<Engine> engine_;
    std::unique_ptr<VelocityVerlet> vv_;
    std::unique_ptr<StressBins> bins_;
    std::unique_ptr<ProfileAccumulator> profiles_;
    long nSteps_ = 0;
    double dtBound_ = 0.0;
    std::string failure_;
    double x0_ = 0.0, k0_ = 0.0, u0_ = 0.0, secondsBefore_ = 0.0, seconds_ = 0.0;
    std::string series_, dump_;
    std::vector<double> sigma_, sigmaYX_, pressure_, top_, bottom_;
    // Mode force: (time, strain) of every sample from t = 0, for the stop criterion.
    std::vector<double> times_, strains_;
    std::string outcome_; ///< mode force: "stopped" | "flowing" | "undecided" once decided
    /// Applies SPEC §5's stop criterion after the sample at `time`, `strain`.
    void judge(double time, double strain);
};

const Request kSample{.energy = true, .virial = true, .contacts = true, .diskVirial = true};
const char* kSeriesHeader = "step,time,strain,top_x,top_vx,sigma,sigma_yx,pressure,top_wall_stress,"
                            "bottom_wall_stress,kinetic,potential,contacts\n";

void ShearRunner::setUp() {
    const RunSpec& run = sc_.run;
    const bool walled = !s_.box.periodicY;
    const double dMin = *std::min_element(s_.diameter.begin(), s_.diameter.end());
    const double mMin = *std::min_element(s_.mass.begin(), s_.mass.end());
    const double bound = stableTimeStep(sc_.interaction, dMin, mMin);
    dtBound_ = bound;
    if (run.dt > bound) {
        char msg[256];
        std::snprintf(msg, sizeof msg,
                      "[run] dt = %g exceeds the stability bound %.4g of the stiffest contact "
                      "and damping: allowed (0, %.4g]",
                      run.dt, bound, bound);
        if (!run.allowUnstableDt) refuse(std::string(msg) + " (or set allow_unstable_dt = true)");
        std::fprintf(stderr, "granshear: warning: %s; running anyway (allow_unstable_dt)\n", msg);
    }
    const ShearSpec::Mode mode = sc_.shear.mode;
    long nTop = 0;
    for (Role r : s_.role) nTop += r == Role::Top;
    if (mode != ShearSpec::Mode::None && (!walled || nTop == 0))
        refuse("[shear] mode = \"" + std::string(modeName(mode)) +
               "\" needs a walled packing with top boundary disks; this one has none");
    TopDrive drive;
    const double Lx = s_.box.Lx, Ly = s_.box.Ly;
    if (mode == ShearSpec::Mode::Velocity)
        drive = {TopDrive::Mode::Velocity, sc_.shear.rate * Ly, 0.0};
    if (mode == ShearSpec::Mode::Force) drive = {TopDrive::Mode::Force, 0.0, sc_.shear.stress * Lx};
    const double total = run.time > 0.0 ? std::ceil(run.time / run.dt)
                                        : std::ceil(run.strain * Ly / (drive.velocity * run.dt));
    if (!(total >= 1.0 && total < 1e15)) refuse("[run] strain/time gives no whole number of steps");
    nSteps_ = static_cast<long>(total);

    EngineOptions eo;
    eo.skin = run.skin;
    engine_ = makeEngine(run.engine, eo);
    try {
        engine_->prepare(s_, sc_.interaction);
    } catch (const std::invalid_argument& e) {
        refuse(std::string("packing refused by the engine: ") + e.what());
    }
    bins_ = std::make_unique<StressBins>(Ly, run.binWidth);
    profiles_ = std::make_unique<ProfileAccumulator>(*bins_);
    vv_ = std::make_unique<VelocityVerlet>(*engine_, run.dt, drive);
    vv_->trackEnergy(true);
    if (sc_.shear.linearProfile)
        vv_->setConstraint(
            [bins = bins_.get()](State& st, double u) { enforceLinearProfile(st, *bins, u); });
}

void ShearRunner::begin(const PreparedPacking& pk) {
    s_ = pk.state;
    info_ = PackingInfo{pk.nBulk, pk.h, pk.phiQuench, pk.seed};
    // A run from a file records the file's provenance, not the scene's placement seed.
    if (!pk.from.empty()) {
        sc_.packing.from = pk.from;
        sc_.packing.fromSha256 = pk.sha256;
        sc_.packing.seedKnown = pk.seed.has_value();
        if (pk.seed) sc_.packing.seed = *pk.seed;
    }
    const PackingDiagnostics& d = pk.diagnostics;
    packingJson_ = {
        {"provenance",
         {{"from", pk.from.empty() ? nlohmann::json(nullptr) : nlohmann::json(pk.from)},
          {"sha256", pk.sha256.empty() ? nlohmann::json(nullptr) : nlohmann::json(pk.sha256)},
          {"seed", pk.seed ? nlohmann::json(*pk.seed) : nlohmann::json(nullptr)}}},
        {"geometry",
         {{"N0_target", sc_.packing.N0},
          {"N_bulk", pk.nBulk},
          {"N_top", pk.nTop},
          {"N_bottom", pk.nBottom},
          {"Lx", s_.box.Lx},
          {"Ly", s_.box.Ly},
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
          {"unjammed", d.unjammed}}}};
    setUp(); // every check before anything is written
    std::filesystem::create_directories(dir_);
    writeFileAtomically(dir_ + "/scene.toml", sceneToToml(sc_));
    writeDataFile(dir_ + "/packing.data", s_, info_);
    vv_->start(s_, kSample);
    x0_ = topX(s_);
    k0_ = kineticBulk(s_);
    u0_ = vv_->result().potentialEnergy;
    series_ = kSeriesHeader;
    if (sc_.shear.mode == ShearSpec::Mode::Force) times_ = strains_ = {0.0};
}

Checkpoint ShearRunner::checkpoint() const {
    Checkpoint c;
    auto ints = [](const auto& v) { return std::vector<double>(v.begin(), v.end()); };
    c.numbers["state.x"] = s_.x;
    c.numbers["state.y"] = s_.y;
    c.numbers["state.vx"] = s_.vx;
    c.numbers["state.vy"] = s_.vy;
    c.numbers["state.imageX"] = ints(s_.imageX);
    c.numbers["state.imageY"] = ints(s_.imageY);
    c.numbers["state.diameter"] = s_.diameter;
    c.numbers["state.mass"] = s_.mass;
    std::vector<double> roles;
    for (Role r : s_.role) roles.push_back(static_cast<double>(r));
    c.numbers["state.role"] = roles;
    std::string ids;
    for (std::int64_t id : s_.id) ids += std::to_string(id) + " ";
    c.texts["state.id"] = ids;
    c.numbers["box"] = {s_.box.Lx, s_.box.Ly, s_.box.periodicY ? 1.0 : 0.0};
    c.numbers["engine"] = engine_->internalState();
    const VelocityVerlet::Memory m = vv_->memory();
    c.numbers["vv.fx"] = m.result.fx;
    c.numbers["vv.fy"] = m.result.fy;
    c.put("vv.power", m.result.dampingPower);
    c.put("vv.topVelocity", m.topVelocity);
    c.put("vv.steps", static_cast<double>(m.steps));
    c.put("vv.work", m.budget.workByTop);
    c.put("vv.dissipated", m.budget.dissipated);
    c.put("vv.constraintWork", m.budget.workByConstraint);
    c.put("x0", x0_);
    c.put("k0", k0_);
    c.put("u0", u0_);
    c.put("seconds", seconds_);
    c.numbers["info"] = {static_cast<double>(info_.N0), info_.h, info_.phi};
    c.texts["info.seed"] = info_.seed ? std::to_string(*info_.seed) : "none";
    c.numbers["sigma"] = sigma_;
    c.numbers["sigmaYX"] = sigmaYX_;
    c.numbers["pressure"] = pressure_;
    c.numbers["top"] = top_;
    c.numbers["bottom"] = bottom_;
    c.numbers["profile.vx"] = profiles_->vx;
    c.numbers["profile.phi"] = profiles_->phi;
    c.numbers["profile.sigma"] = profiles_->sigmaXY;
    c.put("profile.samples", static_cast<double>(profiles_->samples()));
    c.numbers["stop.times"] = times_;
    c.numbers["stop.strains"] = strains_;
    c.texts["timeseries"] = series_;
    c.texts["dump"] = dump_;
    c.texts["packing"] = packingJson_.dump();
    return c;
}

void ShearRunner::resume(const Checkpoint& c) {
    const auto& box = c.array("box");
    s_.box = Box{box.at(0), box.at(1), box.at(2) != 0.0};
    s_.x = c.array("state.x");
    s_.y = c.array("state.y");
    s_.vx = c.array("state.vx");
    s_.vy = c.array("state.vy");
    s_.diameter = c.array("state.diameter");
    s_.mass = c.array("state.mass");
    for (double v : c.array("state.imageX")) s_.imageX.push_back(static_cast<int>(v));
    for (double v : c.array("state.imageY")) s_.imageY.push_back(static_cast<int>(v));
    for (double v : c.array("state.role"))
        s_.role.push_back(static_cast<Role>(static_cast<int>(v)));
    {
        std::istringstream ids(c.text("state.id"));
        for (long long id; ids >> id;) s_.id.push_back(id);
    }
    const auto& info = c.array("info");
    info_ = PackingInfo{static_cast<long>(info.at(0)), info.at(1), info.at(2), std::nullopt};
    if (c.text("info.seed") != "none") info_.seed = std::stoull(c.text("info.seed"));
    packingJson_ = nlohmann::json::parse(c.text("packing"));
    setUp();
    engine_->restoreInternalState(s_, c.array("engine"));
    VelocityVerlet::Memory m;
    m.result.fx = c.array("vv.fx");
    m.result.fy = c.array("vv.fy");
    m.result.dampingPower = c.get("vv.power");
    m.topVelocity = c.get("vv.topVelocity");
    m.steps = static_cast<long>(c.get("vv.steps"));
    m.budget = {c.get("vv.work"), c.get("vv.dissipated"), c.get("vv.constraintWork")};
    vv_->resume(s_, m);
    x0_ = c.get("x0");
    k0_ = c.get("k0");
    u0_ = c.get("u0");
    secondsBefore_ = seconds_ = c.get("seconds");
    sigma_ = c.array("sigma");
    sigmaYX_ = c.array("sigmaYX");
    pressure_ = c.array("pressure");
    top_ = c.array("top");
    bottom_ = c.array("bottom");
    profiles_->vx = c.array("profile.vx");
    profiles_->phi = c.array("profile.phi");
    profiles_->sigmaXY = c.array("profile.sigma");
    profiles_->setSamples(static_cast<long>(c.get("profile.samples")));
    times_ = c.array("stop.times");
    strains_ = c.array("stop.strains");
    series_ = c.text("timeseries");
    dump_ = c.text("dump");
}

std::string ShearRunner::instability(const StressSample& m) const {
    char msg[512];
    const long step = vv_->steps();
    const char* cause = sc_.run.dt > dtBound_ ? "likely cause: dt above the stability bound"
                                              : "likely cause: the time step is too large for "
                                                "this scene's deepest overlaps or damping";
    for (std::size_t i = 0; i < s_.size(); ++i)
        if (!std::isfinite(s_.x[i]) || !std::isfinite(s_.y[i]) || !std::isfinite(s_.vx[i]) ||
            !std::isfinite(s_.vy[i])) {
            std::snprintf(msg, sizeof msg,
                          "unstable at step %ld: disk %zu has a non-finite position or velocity "
                          "(dt = %g, stability bound %.4g); %s",
                          step, i + 1, sc_.run.dt, dtBound_, cause);
            return msg;
        }
    // E = K + U can only grow by the work the top boundary supplies (damping removes energy).
    const double supplied = vv_->energyBudget().workSupplied();
    const double grown = m.kinetic + m.potential - (k0_ + u0_) - supplied;
    const double scale = std::abs(k0_ + u0_) + std::abs(supplied) + 1e-12;
    if (grown > 0.1 * scale || !std::isfinite(grown)) {
        std::size_t fastest = 0;
        double v2 = -1.0;
        for (std::size_t i = 0; i < s_.size(); ++i) {
            const double w = s_.vx[i] * s_.vx[i] + s_.vy[i] * s_.vy[i];
            if (w > v2) v2 = w, fastest = i;
        }
        std::snprintf(msg, sizeof msg,
                      "unstable at step %ld: total energy grew by %.3e beyond the work supplied "
                      "(%.3e); fastest disk %zu at speed %.3e (dt = %g, stability bound %.4g); %s",
                      step, grown, supplied, fastest + 1, std::sqrt(v2), sc_.run.dt, dtBound_,
                      cause);
        return msg;
    }
    return {};
}

void ShearRunner::sample() {
    const StressSample m = measureStress(s_, vv_->result(), *bins_);
    failure_ = instability(m);
    if (!failure_.empty()) return;
    const double gamma = (topX(s_) - x0_) / s_.box.Ly;
    char row[512];
    std::snprintf(row, sizeof row,
                  "%ld,%.10g,%.10g,%.12g,%.10g,%.10e,%.10e,%.10e,%.10e,%.10e,%.10e,%.10e,%ld\n",
                  vv_->steps(), vv_->time(), gamma, topX(s_), vv_->topVelocity(), m.sigma,
                  m.sigmaYX, m.pressure, m.topWall, m.bottomWall, m.kinetic, m.potential,
                  m.contacts);
    series_ += row;
    if (sc_.shear.mode == ShearSpec::Mode::Force) judge(vv_->time(), gamma);
    if (gamma < sc_.run.averageFrom) return;
    sigma_.push_back(m.sigma);
    sigmaYX_.push_back(m.sigmaYX);
    pressure_.push_back(m.pressure);
    top_.push_back(m.topWall);
    bottom_.push_back(m.bottomWall);
    profiles_->add(s_, vv_->result());
}

void ShearRunner::judge(double time, double strain) {
    times_.push_back(time);
    strains_.push_back(strain);
    const ShearSpec& sh = sc_.shear;
    if (std::abs(strain) >= sh.flowStrain) {
        outcome_ = "flowing";
        return;
    }
    // The latest sample at least stopWindow before this one (times_ starts with t = 0).
    const auto after = std::upper_bound(times_.begin(), times_.end(), time - sh.stopWindow);
    if (after == times_.begin()) return;
    const double then = strains_[static_cast<std::size_t>(after - times_.begin()) - 1];
    if (std::abs(strain - then) < sh.stopStrain) outcome_ = "stopped";
}

RunReport ShearRunner::loop(const RunControl& control) {
    const RunSpec& run = sc_.run;
    stopRequested = false;
    auto oldInt = std::signal(SIGINT, onSignal);
    auto oldTerm = std::signal(SIGTERM, onSignal);
    const bool showProgress = run.progress && isatty(STDERR_FILENO);
    const auto t0 = std::chrono::steady_clock::now();
    auto lastProgress = t0;
    const long first = vv_->steps();
    bool interrupted = false;
    while (vv_->steps() < nSteps_) {
        const long step = vv_->steps() + 1;
        const bool sampling = step % run.sampleEvery == 0 || step == nSteps_;
        vv_->step(s_, sampling ? kSample : Request{});
        if (run.dumpEvery > 0 && step % run.dumpEvery == 0) dump_ += dumpFrame(s_, step, info_.h);
        if (sampling) sample();
        if (!outcome_.empty()) break;
        if (!failure_.empty()) {
            checkpoint().write(dir_ + "/checkpoint.txt");
            break;
        }
        const auto now = std::chrono::steady_clock::now();
        seconds_ = secondsBefore_ + std::chrono::duration<double>(now - t0).count();
        interrupted = stopRequested || (control.stopAfterStep > 0 && step >= control.stopAfterStep);
        if (interrupted || (run.checkpointEvery > 0 && step % run.checkpointEvery == 0))
            checkpoint().write(dir_ + "/checkpoint.txt");
        if (interrupted) break;
        if (showProgress && now - lastProgress > std::chrono::milliseconds(500)) {
            lastProgress = now;
            const double rate = (step - first) / (seconds_ - secondsBefore_);
            std::fprintf(stderr, "\r  step %ld/%ld  strain %.4f  %.0f steps/s  %.0f s left   ",
                         step, nSteps_, (topX(s_) - x0_) / s_.box.Ly, rate,
                         (nSteps_ - step) / rate);
        }
    }
    if (showProgress) std::fprintf(stderr, "\n");
    std::signal(SIGINT, oldInt);
    std::signal(SIGTERM, oldTerm);
    if (!failure_.empty()) {
        writeOutputs("failed");
        throw RunFailure(sc_.source + ": " + failure_);
    }
    if (sc_.shear.mode == ShearSpec::Mode::Force && outcome_.empty() && !interrupted)
        outcome_ = "undecided";
    writeOutputs(interrupted ? "interrupted" : "complete");
    RunReport rep;
    rep.steps = vv_->steps();
    rep.seconds = seconds_;
    rep.interrupted = interrupted;
    rep.meanSigma = blockAverage(sigma_).mean;
    return rep;
}

void ShearRunner::writeOutputs(const std::string& status) {
    Result last;
    engine_->evaluate(s_, Request{.energy = true}, last);
    const double dK = kineticBulk(s_) - k0_, dU = last.potentialEnergy - u0_;
    const EnergyBudget& eb = vv_->energyBudget();
    const double residual = eb.workSupplied() - eb.dissipated - (dK + dU);

    const MeanError mSigma = blockAverage(sigma_), mTop = blockAverage(top_),
                    mBottom = blockAverage(bottom_);
    nlohmann::json balance;
    if (!s_.box.periodicY && sc_.shear.mode != ShearSpec::Mode::None && mTop.samples > 1) {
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
        js << toml::json_formatter{toml::parse(sceneToToml(sc_))};
        sceneJson = nlohmann::json::parse(js.str());
    }
    const long steps = vv_->steps();
    nlohmann::json summary = {
        {"status", status},
        {"failure", failure_},
        {"program",
         {{"name", "granshear"},
          {"version", GRANSHEAR_VERSION},
          {"git_commit", GRANSHEAR_GIT_COMMIT}}},
        {"scene", sceneJson},
        {"seed", info_.seed ? nlohmann::json(*info_.seed) : nlohmann::json(nullptr)},
        {"provenance", packingJson_["provenance"]},
        {"geometry", packingJson_["geometry"]},
        {"quench", packingJson_["quench"]},
        {"window",
         {{"from_strain", sc_.run.averageFrom}, {"samples", static_cast<long>(sigma_.size())}}},
        {"means",
         {{"sigma", meanJson(mSigma)},
          {"sigma_yx", meanJson(blockAverage(sigmaYX_))},
          {"pressure", meanJson(blockAverage(pressure_))},
          {"top_wall_stress", meanJson(mTop)},
          {"bottom_wall_stress", meanJson(mBottom)}}},
        {"momentum_balance", balance},
        {"outcome", outcome_.empty() ? nlohmann::json()
                                     : nlohmann::json{{"verdict", outcome_},
                                                      {"strain", strains_.back()},
                                                      {"time", times_.back()},
                                                      {"stop_window", sc_.shear.stopWindow},
                                                      {"stop_strain", sc_.shear.stopStrain},
                                                      {"flow_strain", sc_.shear.flowStrain}}},
        {"energy_budget",
         {{"work_by_top", eb.workByTop},
          {"work_by_constraint", eb.workByConstraint},
          {"dissipated", eb.dissipated},
          {"delta_kinetic", dK},
          {"delta_potential", dU},
          {"residual", residual}}},
        {"performance",
         {{"steps", steps},
          {"seconds", seconds_},
          {"steps_per_second", steps / seconds_},
          {"atom_steps_per_second", steps * static_cast<double>(s_.size()) / seconds_},
          {"list_builds", engine_->rebuildCount()},
          {"engine", sc_.run.engine}}}};

    writeFileAtomically(dir_ + "/timeseries.csv", series_);
    writeFileAtomically(dir_ + "/profiles.csv", profiles_->csv());
    writeDataFile(dir_ + "/final.data", s_, info_);
    if (!dump_.empty()) writeFileAtomically(dir_ + "/dump.lammpstrj", dump_);
    writeFileAtomically(dir_ + "/summary.json", summary.dump(2) + "\n");
}

} // namespace

RunReport runScene(const Scene& sc, const PreparedPacking& pk, const std::string& dir,
                   const RunControl& control) {
    ShearRunner runner(sc, dir);
    runner.begin(pk);
    return runner.loop(control);
}

RunReport resumeRun(const std::string& dir, const RunControl& control) {
    const Scene sc = loadScene(dir + "/scene.toml");
    const Checkpoint c = Checkpoint::read(dir + "/checkpoint.txt");
    ShearRunner runner(sc, dir);
    runner.resume(c);
    return runner.loop(control);
}

} // namespace granshear
