#include "protocols/ShearRun.hpp"
#include "core/Interrupt.hpp"
#include "core/Threads.hpp"

#include "constraints/LinearProfile.hpp"
#include "integrate/VelocityVerlet.hpp"
#include "io/AtomicFile.hpp"
#include "io/Checkpoint.hpp"
#include "io/DataFile.hpp"
#include "io/LammpsDump.hpp"
#include "io/StreamedFile.hpp"
#include "io/TextFields.hpp"
#include "observe/RunSampler.hpp"
#include "observe/Stress.hpp"
#include "protocols/RunCheckpoint.hpp"
#include "protocols/RunHealth.hpp"
#include "protocols/StopCriterion.hpp"
#include "protocols/SummaryWriter.hpp"
#include "registry/EngineRegistry.hpp"
#include "scene/SceneSchema.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <unistd.h>

namespace granshear {

const std::vector<std::string>& runOutputs() {
    static const std::vector<std::string> names{"scene.toml",     "packing.data",  "final.data",
                                                "timeseries.csv", "profiles.csv",  "summary.json",
                                                "dump.lammpstrj", "checkpoint.txt"};
    return names;
}

namespace {

/// The state of one run between steps, so that it can be checkpointed and resumed. Its parts:
/// the integrator and engine, the sampler (StressSample → timeseries.csv, running averages,
/// profiles), the dump, the stop criterion, the health check (RunHealth.hpp) and the record
/// its checkpoint carries (RunCheckpoint.hpp).
class ShearRunner {
public:
    ShearRunner(const Scene& sc, std::string dir)
        : sc_(sc), dir_(std::move(dir)),
          stop_(sc.shear.stopWindow, sc.shear.stopStrain, sc.shear.flowStrain) {}

    /// Checks everything, then writes scene.toml and packing.data and computes first forces.
    void begin(PreparedPacking&& pk);
    void resume(const Checkpoint& c);
    RunReport loop(const RunControl& control);

private:
    void setUp(); // engine, integrator, bins, step count: shared by begin and resume
    void sample();
    /// Puts the disks in the engine's memory order (preferredOrder), at the start and every
    /// kSortEvery steps.
    void reorder();
    void writeCheckpoint();
    /// The checkpoint of a finished run: status complete, every output's length and checksum.
    void writeFinalCheckpoint();
    void writeOutputs(const std::string& status);
    [[noreturn]] void refuse(const std::string& what) const {
        throw SceneError(sc_.source + ": " + what);
    }

    Scene sc_;
    std::string dir_;
    State s_;
    std::string stateSource_; ///< where s_ came from, for messages: a packing, or a checkpoint
    RunRecord rec_;
    std::unique_ptr<Engine> engine_;
    std::unique_ptr<VelocityVerlet> vv_;
    std::unique_ptr<RunSampler> sampler_;
    std::unique_ptr<RunHealth> health_;
    long nSteps_ = 0;
    std::string failure_;
    BinMeans means_; ///< the last sample's bins (kept: their buffers serve the next)
    double secondsBefore_ = 0.0;
    StreamedFile dump_;
    StopCriterion stop_;
    std::string outcome_; ///< mode force: "stopped" | "flowing" | "undecided" once decided
    std::string verdict_; ///< the outcome, or the momentum balance's verdict
};

/// Every this many steps the disks go back into the engine's memory order (as LAMMPS's
/// atom_modify sort every 1000 steps). A fixed rule, so a resumed run sorts at the same steps.
constexpr long kSortEvery = 1000;

const Request kSample{.energy = true, .bulkVirial = true, .contactCount = true, .diskVirial = true};

void ShearRunner::setUp() {
    const RunSpec& run = sc_.run;
    useThreads(run.threads);
    const double dMin = *std::min_element(s_.diameter.begin(), s_.diameter.end());
    const double mMin = *std::min_element(s_.mass.begin(), s_.mass.end());
    health_ = std::make_unique<RunHealth>(sc_, checkTimeStep(sc_, dMin, mMin), rec_.info.h);
    checkTopDrive(sc_, topBoundaryMass(s_), s_.box.Lx, dMin); // exact: planRun expected it
    checkStartingSpeeds(sc_, s_, dMin, stateSource_);
    const ShearSpec::Mode mode = sc_.shear.mode;
    checkShearable(sc_, s_);
    TopDrive drive;
    const double Lx = s_.box.Lx, Ly = s_.box.Ly;
    if (mode == ShearSpec::Mode::Velocity)
        drive = {TopDrive::Mode::Velocity, sc_.shear.rate * Ly, 0.0};
    if (mode == ShearSpec::Mode::Force) drive = {TopDrive::Mode::Force, 0.0, sc_.shear.stress * Lx};
    nSteps_ = stepCount(sc_, Ly);

    engine_ = makeEngine(run.engine, run.engineOptions());
    try {
        engine_->prepare(s_, sc_.interaction);
    } catch (const std::invalid_argument& e) {
        refuse(std::string("packing refused by the engine: ") + e.what());
    }
    rec_.instructions = engine_->instructionSet();
    const bool backwards = mode == ShearSpec::Mode::Force && sc_.shear.stress < 0.0;
    sampler_ = std::make_unique<RunSampler>(Ly, run.binWidth, run.averageFrom, backwards ? -1 : 1);
    vv_ = std::make_unique<VelocityVerlet>(*engine_, run.dt, drive);
    vv_->trackEnergy(true);
    // A step's final half kick waits for the next step's pass over the disks, unless the run
    // looks at the state first (a sample, a dump, a checkpoint, the end): settle() below.
    vv_->deferFinalKick(true);
    if (sc_.shear.linearProfile)
        vv_->setConstraint([bins = &sampler_->bins()](State& st, double u) {
            enforceLinearProfile(st, *bins, u);
        });
}

void ShearRunner::begin(PreparedPacking&& pk) {
    rec_.packingJson = packingRecord(pk, sc_.packing.N0);
    s_ = std::move(pk.state);
    rec_.info = PackingInfo{pk.nBulk, pk.h, pk.phiQuench, pk.seed};
    // A run from a file records the file's provenance, not the scene's placement seed.
    if (!pk.from.empty()) {
        sc_.packing.from = std::filesystem::absolute(pk.from).lexically_normal().string();
        sc_.packing.fromSha256 = pk.sha256;
        sc_.packing.seedKnown = pk.seed.has_value();
        if (pk.seed) sc_.packing.seed = *pk.seed;
    }
    stateSource_ = sc_.packing.from.empty() ? "the prepared packing" : sc_.packing.from;
    setUp(); // every check before anything is written
    std::filesystem::create_directories(dir_);
    rec_.sceneText = sceneToToml(sc_);
    writeFileAtomically(dir_ + "/scene.toml", rec_.sceneText);
    writeDataFile(dir_ + "/packing.data", s_, rec_.info);
    reorder();
    vv_->start(s_, kSample);
    rec_.x0 = topBoundaryX(s_);
    rec_.k0 = bulkKinetic(s_);
    rec_.u0 = vv_->result().potentialEnergy;
    sampler_->create(dir_ + "/timeseries.csv");
    if (sc_.run.dumpEvery > 0) {
        dump_.create(dir_ + "/dump.lammpstrj");
        dump_.append(formatDumpFrame(s_, 0, rec_.info.h));
    }
    if (sc_.shear.mode == ShearSpec::Mode::Force) stop_.judge(0.0, 0.0);
}

void ShearRunner::writeCheckpoint() {
    vv_->settle(s_);
    // The streamed files first: the checkpoint records how long they were when it was taken.
    rec_.seriesBytes = static_cast<std::int64_t>(sampler_->sync());
    rec_.seriesHash = static_cast<std::int64_t>(sampler_->checksum());
    rec_.dumpBytes = dump_.isOpen() ? static_cast<std::int64_t>(dump_.sync()) : 0;
    rec_.dumpHash = dump_.isOpen() ? static_cast<std::int64_t>(dump_.checksum()) : 0;
    const Permutation byId = idOrder(s_);
    const Permutation rank = inverse(byId);
    // The run lends its state to the checkpoint, in id order, and takes it back once written: a
    // million disks' state stands in memory once, not also as an id-order copy (~70 MB).
    permute(s_, byId);
    RunCheckpoint rc{.state = std::move(s_),
                     .memoryOrder = {rank.begin(), rank.end()},
                     .engine = engine_->internalState(),
                     .vv = vv_->memory(),
                     .stop = stop_.save(),
                     .record = rec_};
    Checkpoint c = std::move(rc).save();
    const auto takeBack = [&] { // the same bits, in the same order as before
        s_ = RunCheckpoint::takeBack(c).takeStateInMemoryOrder(c);
    };
    try {
        CheckpointSaver saver{c};
        sampler_->visit(saver);
        c.write(dir_ + "/checkpoint.txt");
    } catch (...) {
        takeBack();
        throw;
    }
    takeBack();
}

void ShearRunner::writeFinalCheckpoint() {
    // The streamed files' checksums ran as they were written: not read again.
    std::map<std::string, FileDigest> streamed{
        {"timeseries.csv", {sampler_->sync(), sampler_->checksum()}}};
    if (dump_.isOpen()) streamed["dump.lammpstrj"] = {dump_.sync(), dump_.checksum()};
    rec_.status = "complete";
    rec_.outputs = outputsRecord(dir_, runOutputs(), streamed);
    writeCheckpoint();
}

void ShearRunner::resume(const Checkpoint& c) {
    RunCheckpoint rc = RunCheckpoint::load(c);
    rec_ = rc.record;
    if (rec_.status != "running")
        c.refuse("run.status",
                 granshear::quoted(rec_.status) + " is not a run to resume"); // one line
    // scene.toml may differ from the run's scene only in keys that change no result.
    Scene ran;
    try { // the text's own line:column, not taken for the checkpoint's
        ran = parseScene(rec_.sceneText, "the scene text");
    } catch (const std::invalid_argument& e) {
        c.refuse("scene", e.what());
    }
    const std::string changed = firstResultDifference(ran, sc_);
    if (!changed.empty())
        refuse(changed + ": a resumed run keeps every key that changes results, and dump_every "
                         "(`granshear scene --schema`: changes_results)");
    s_ = rc.takeStateInMemoryOrder(c);
    stateSource_ = "its state.vx, state.vy";
    const std::string ranOn = rec_.instructions; // setUp() records the set it prepares
    // The scene's result-changing keys are the run's: what setUp() refuses now (a dt bound, a
    // box too small for the engine) comes from the checkpoint's state, not from scene.toml.
    try {
        setUp();
    } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(c.source + ": the state it holds cannot run: " + e.what());
    }
    // Every set gives the same bits (tests/test_engine_determinism.cpp), but a run continues on
    // another only when scene.toml names that set: `auto` alone never moves it silently.
    if (!ranOn.empty() && ranOn != rec_.instructions && sc_.run.instructions == "auto")
        c.refuse("run.instructions",
                 granshear::quoted(ranOn) + " ran this run, and this CPU's `auto` is " +
                     granshear::quoted(rec_.instructions) + " (every set gives the same bits): " +
                     "set [run] instructions = " + granshear::quoted(rec_.instructions) +
                     " in scene.toml to continue on it");
    if (sc_.shear.mode == ShearSpec::Mode::Velocity &&
        rc.vv.topVelocity != sc_.shear.rate * s_.box.Ly)
        c.refuse("vv.topVelocity", shortestReal(rc.vv.topVelocity) +
                                       ", not the drive's u = rate L_y = " +
                                       shortestReal(sc_.shear.rate * s_.box.Ly));
    // packing.data is no streamed file, but a run directory holds it: a finished run that lost
    // it recorded no packing.
    if (!std::filesystem::is_regular_file(dir_ + "/packing.data"))
        throw std::invalid_argument(dir_ + "/packing.data: missing or not a regular file (the run "
                                           "wrote it: restore it, or run again)");
    if (rc.vv.steps > nSteps_)
        c.refuse("vv.steps", std::to_string(rc.vv.steps) + " is outside this run's 0.." +
                                 std::to_string(nSteps_) + " steps");
    CheckpointLoader loader{c};
    sampler_->visit(loader); // the means and profiles, on the bins setUp() made
    try {
        engine_->restoreInternalState(s_, rc.engine);
    } catch (const std::invalid_argument& e) {
        c.refuse("engine", e.what());
    }
    try {
        stop_.restore(rc.stop);
    } catch (const std::invalid_argument& e) {
        c.refuse("stop", e.what());
    }
    vv_->resume(s_, rc.vv);
    // A state past the run's own health check before any step (k0 edited) was stepped and failed
    // at the next sample, exit 3 blaming dt: the checkpoint is what is wrong.
    const std::string sick = health_->failureBeforeAnyStep(
        *engine_, s_, rc.vv.steps, rec_.k0 + rec_.u0, vv_->energyBudget().workSupplied());
    if (!sick.empty())
        throw std::invalid_argument(
            c.source + ": its state fails the run's check before any step (" + sick +
            "): the checkpoint was changed, or the run was failing when it was taken");
    secondsBefore_ = rec_.seconds;
    const std::string series = dir_ + "/timeseries.csv", dump = dir_ + "/dump.lammpstrj";
    try { // a streamed file that is not the one written is bad input, named: exit 2
        sampler_->resumeAt(series, streamedLength(c, "timeseries.bytes", rec_.seriesBytes, series),
                           static_cast<std::uint64_t>(rec_.seriesHash));
        if (sc_.run.dumpEvery > 0)
            dump_.resumeAt(dump, streamedLength(c, "dump.bytes", rec_.dumpBytes, dump),
                           static_cast<std::uint64_t>(rec_.dumpHash));
    } catch (const std::runtime_error& e) {
        throw std::invalid_argument(std::string(e.what()) + " (--resume appends only to the files "
                                                            "its checkpoint vouches for)");
    }
    // The last sample: every sample_every steps, and the run's last step (an interrupt there
    // leaves a running checkpoint at it).
    checkSeriesEnd(c, series, static_cast<std::uint64_t>(rec_.seriesBytes),
                   rc.vv.steps == nSteps_ ? nSteps_
                                          : rc.vv.steps - rc.vv.steps % sc_.run.sampleEvery);
}

void ShearRunner::reorder() {
    const Permutation order = engine_->preferredOrder(s_);
    if (order.empty()) return;
    permute(s_, order);
    engine_->reordered(s_);
    vv_->reordered(s_, order);
}

void ShearRunner::sample() {
    bulkBinMeans(s_, sampler_->bins(), means_); // once for the stress and profiles
    const StressSample m = sampler_->measure(s_, vv_->result(), means_);
    failure_ = health_->failure(
        s_, vv_->steps(),
        {m.kinetic + m.potential, rec_.k0 + rec_.u0, vv_->energyBudget().workSupplied()});
    if (!failure_.empty()) return;
    const double topX = topBoundaryX(s_), gamma = (topX - rec_.x0) / s_.box.Ly;
    sampler_->record(m, {vv_->steps(), vv_->time(), gamma, topX, vv_->topVelocity()}, s_,
                     vv_->result(), means_);
    if (sc_.shear.mode == ShearSpec::Mode::Force) outcome_ = stop_.judge(vv_->time(), gamma);
}

RunReport ShearRunner::loop(const RunControl& control) {
    const RunSpec& run = sc_.run;
    catchInterrupts();
    const bool showProgress = run.progress && isatty(STDERR_FILENO);
    const auto t0 = std::chrono::steady_clock::now();
    auto lastProgress = t0, lastCheckpoint = t0;
    const auto checkpointPeriod = std::chrono::duration<double>(60.0 * run.checkpointMinutes);
    const long first = vv_->steps();
    bool interrupted = false;
    while (vv_->steps() < nSteps_) {
        const long step = vv_->steps() + 1;
        const bool sampling = step % run.sampleEvery == 0 || step == nSteps_;
        vv_->step(s_, sampling ? kSample : Request{});
        const bool dumping = run.dumpEvery > 0 && step % run.dumpEvery == 0;
        if (dumping || sampling) vv_->settle(s_);
        if (dumping) dump_.append(formatDumpFrame(s_, step, rec_.info.h));
        if (sampling) sample();
        if (!outcome_.empty()) break;
        if (failure_.empty() && step % kSortEvery == 0) reorder();
        if (!failure_.empty()) {
            if (storable(s_)) writeCheckpoint();
            break;
        }
        const auto now = std::chrono::steady_clock::now();
        rec_.seconds = secondsBefore_ + std::chrono::duration<double>(now - t0).count();
        interrupted =
            interruptSignal() != 0 || (control.stopAfterStep > 0 && step >= control.stopAfterStep);
        const bool due = (run.checkpointEvery > 0 && step % run.checkpointEvery == 0) ||
                         (run.checkpointMinutes > 0.0 && now - lastCheckpoint >= checkpointPeriod);
        if (interrupted || due) {
            writeCheckpoint();
            lastCheckpoint = now;
        }
        if (interrupted) break;
        if (showProgress && now - lastProgress > std::chrono::milliseconds(500)) {
            lastProgress = now;
            const double rate = static_cast<double>(step - first) / (rec_.seconds - secondsBefore_);
            std::fprintf(stderr, "\r  step %ld/%ld  strain %.4f  %.0f steps/s  %.0f s left   ",
                         step, nSteps_, (topBoundaryX(s_) - rec_.x0) / s_.box.Ly, rate,
                         static_cast<double>(nSteps_ - step) / rate);
        }
    }
    vv_->settle(s_);
    if (showProgress) std::fprintf(stderr, "\n");
    if (!failure_.empty()) {
        if (!storable(s_))
            failure_ += "; final.data and the checkpoint were not written (the state is not "
                        "finite or has left the box)";
        writeOutputs("failed");
        throw RunFailure(sc_.source + ": " + failure_);
    }
    if (sc_.shear.mode == ShearSpec::Mode::Force && outcome_.empty() && !interrupted)
        outcome_ = "undecided";
    writeOutputs(interrupted ? "interrupted" : "complete");
    if (!interrupted) writeFinalCheckpoint();
    RunReport rep;
    rep.steps = vv_->steps();
    rep.seconds = rec_.seconds;
    rep.interrupted = interrupted;
    rep.signal = interrupted ? interruptSignal() : 0;
    rep.meanSigma = sampler_->sigma().mean;
    rep.sampled = sampler_->sigma().samples > 0;
    rep.verdict = verdict_;
    return rep;
}

void ShearRunner::writeOutputs(const std::string& status) {
    const bool keep = status != "failed" || storable(s_); // a state to write and to evaluate
    Result last;
    if (keep)
        engine_->evaluate(s_, Request{.energy = true}, last);
    else
        last.potentialEnergy = std::numeric_limits<double>::quiet_NaN(); // null in the summary
    // The streamed files are synced before the summary that vouches for them is written.
    const std::uint64_t seriesBytes = sampler_->sync();
    const std::optional<std::uint64_t> dumpBytes =
        dump_.isOpen() ? std::optional(dump_.sync()) : std::nullopt;
    writeFileAtomically(dir_ + "/profiles.csv", sampler_->profilesCsv());
    if (keep) writeDataFile(dir_ + "/final.data", s_, rec_.info);
    verdict_ =
        writeSummary(dir_ + "/summary.json", {.scene = sc_,
                                              .record = rec_,
                                              .sampler = *sampler_,
                                              .stop = stop_,
                                              .status = status,
                                              .failure = failure_,
                                              .outcome = outcome_,
                                              .walled = !s_.box.periodicY,
                                              .budget = vv_->energyBudget(),
                                              .deltaKinetic = bulkKinetic(s_) - rec_.k0,
                                              .deltaPotential = last.potentialEnergy - rec_.u0,
                                              .steps = vv_->steps(),
                                              .disks = s_.size(),
                                              .listBuilds = engine_->rebuildCount(),
                                              .listedPairs = engine_->listedPairs(),
                                              .instructions = engine_->instructionSet(),
                                              .memoryOrder = engine_->memoryOrder(),
                                              .seriesBytes = seriesBytes,
                                              .dumpBytes = dumpBytes});
}

} // namespace

RunReport runScene(const Scene& sc, PreparedPacking pk, const std::string& dir,
                   const RunControl& control) {
    ShearRunner runner(sc, dir);
    runner.begin(std::move(pk));
    return runner.loop(control);
}

RunReport resumeRun(const std::string& dir, const RunControl& control) {
    const RunStanding standing = readRunStanding(dir, runOutputs());
    if (standing.complete) {
        RunReport r;
        r.alreadyComplete = true;
        r.steps = standing.steps;
        return r;
    }
    ShearRunner runner(loadScene(dir + "/scene.toml"), dir);
    runner.resume(standing.checkpoint);
    return runner.loop(control);
}

} // namespace granshear
