#include "protocols/ShearRun.hpp"
#include "core/Interrupt.hpp"
#include "core/Reach.hpp"
#include "core/Threads.hpp"
#include "core/Version.hpp"

#include "constraints/LinearProfile.hpp"
#include "integrate/VelocityVerlet.hpp"
#include "io/AtomicFile.hpp"
#include "io/Checkpoint.hpp"
#include "io/DataFile.hpp"
#include "io/LammpsDump.hpp"
#include "io/StreamedFile.hpp"
#include "io/TextFields.hpp"
#include "observe/BlockAverage.hpp"
#include "observe/RunSampler.hpp"
#include "observe/RunSummary.hpp"
#include "observe/Stress.hpp"
#include "protocols/StopCriterion.hpp"
#include "registry/EngineRegistry.hpp"
#include "scene/SceneSchema.hpp"

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <unistd.h>

namespace granshear {

const std::vector<std::string>& runOutputs() {
    static const std::vector<std::string> names{"scene.toml",     "packing.data",  "final.data",
                                                "timeseries.csv", "profiles.csv",  "summary.json",
                                                "dump.lammpstrj", "checkpoint.txt"};
    return names;
}

namespace {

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

/// The state of one run between steps, so that it can be checkpointed and resumed. Its parts:
/// the integrator and engine, the sampler (StressSample → timeseries.csv, running averages,
/// profiles), the dump, the stop criterion, and the checkpoint's one field list (visit).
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
    /// Empty when the state is sound; else what went wrong, where, and the likely cause.
    std::string instability(const StressSample& m) const;
    std::string likelyCause() const; ///< for instability's messages
    /// The state can be written and read back (finite, within 2^20 box lengths and periods):
    /// a failed run keeps its final.data and checkpoint only then.
    bool storable() const;
    /// Every field of the checkpoint, once, for saving and loading alike.
    /// The state `st` is the run's state in id order; memoryOrder_ says how it is kept.
    template <class Archive>
    void visit(Archive& a, State& st);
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
    PackingInfo info_;
    std::string packingJson_; ///< provenance, geometry and quench of the packing (JSON text)
    std::string sceneText_;   ///< the scene as run (sceneToToml), kept in the checkpoint
    std::unique_ptr<Engine> engine_;
    std::unique_ptr<VelocityVerlet> vv_;
    std::unique_ptr<RunSampler> sampler_;
    long nSteps_ = 0;
    double dtBound_ = 0.0;
    std::string failure_;
    double x0_ = 0.0, k0_ = 0.0, u0_ = 0.0, secondsBefore_ = 0.0, seconds_ = 0.0;
    StreamedFile dump_;
    StopCriterion stop_;
    std::string outcome_; ///< mode force: "stopped" | "flowing" | "undecided" once decided
    std::string verdict_; ///< the outcome, or the momentum balance's verdict
    // What the checkpoint carries of the engine and integrator, between visit() and use.
    std::vector<double> engineState_;
    /// For each memory position, the rank by id of the disk kept there.
    std::vector<std::int64_t> memoryOrder_;
    VelocityVerlet::Memory vvMemory_;
    std::int64_t seriesBytes_ = 0, dumpBytes_ = 0;
    std::int64_t seriesHash_ = 0, dumpHash_ = 0; ///< XXH3-64 of those bytes (bit for bit)
    std::string status_ = "running";             ///< "running" or "complete"
    std::string outputsRecord_ = "{}";           ///< complete: {file: {bytes, xxh3}} (JSON)
};

/// Every this many steps the disks go back into the engine's memory order (as LAMMPS's
/// atom_modify sort every 1000 steps). A fixed rule, so a resumed run sorts at the same steps.
constexpr long kSortEvery = 1000;

const Request kSample{.energy = true, .virial = true, .contacts = true, .diskVirial = true};

void ShearRunner::setUp() {
    const RunSpec& run = sc_.run;
    useThreads(run.threads);
    const double dMin = *std::min_element(s_.diameter.begin(), s_.diameter.end());
    const double mMin = *std::min_element(s_.mass.begin(), s_.mass.end());
    dtBound_ = checkTimeStep(sc_, dMin, mMin);
    checkTopDrive(sc_, topBoundaryMass(s_), s_.box.Lx, dMin); // exact: planRun expected it
    const ShearSpec::Mode mode = sc_.shear.mode;
    checkShearable(sc_, s_);
    TopDrive drive;
    const double Lx = s_.box.Lx, Ly = s_.box.Ly;
    if (mode == ShearSpec::Mode::Velocity)
        drive = {TopDrive::Mode::Velocity, sc_.shear.rate * Ly, 0.0};
    if (mode == ShearSpec::Mode::Force) drive = {TopDrive::Mode::Force, 0.0, sc_.shear.stress * Lx};
    nSteps_ = stepCount(sc_, Ly);

    EngineOptions eo;
    eo.skin = run.skin;
    engine_ = makeEngine(run.engine, eo);
    try {
        engine_->prepare(s_, sc_.interaction);
    } catch (const std::invalid_argument& e) {
        refuse(std::string("packing refused by the engine: ") + e.what());
    }
    const bool backwards = mode == ShearSpec::Mode::Force && sc_.shear.stress < 0.0;
    sampler_ = std::make_unique<RunSampler>(Ly, run.binWidth, run.averageFrom, backwards ? -1 : 1);
    vv_ = std::make_unique<VelocityVerlet>(*engine_, run.dt, drive);
    vv_->trackEnergy(true);
    if (sc_.shear.linearProfile)
        vv_->setConstraint([bins = &sampler_->bins()](State& st, double u) {
            enforceLinearProfile(st, *bins, u);
        });
}

void ShearRunner::begin(PreparedPacking&& pk) {
    s_ = std::move(pk.state);
    info_ = PackingInfo{pk.nBulk, pk.h, pk.phiQuench, pk.seed};
    // A run from a file records the file's provenance, not the scene's placement seed.
    if (!pk.from.empty()) {
        sc_.packing.from = std::filesystem::absolute(pk.from).lexically_normal().string();
        sc_.packing.fromSha256 = pk.sha256;
        sc_.packing.seedKnown = pk.seed.has_value();
        if (pk.seed) sc_.packing.seed = *pk.seed;
    }
    const PackingDiagnostics& d = pk.diagnostics;
    packingJson_ =
        nlohmann::json{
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
              {"force_evaluations", pk.quench.forceEvaluations},
              {"seconds", pk.quench.seconds},
              {"energy", d.energy},
              {"max_force", d.maxForce},
              {"pressure", d.pressure},
              {"contact_number", d.contactNumber},
              {"rattlers", d.rattlers},
              {"unjammed", d.unjammed}}}}
            .dump();
    setUp(); // every check before anything is written
    std::filesystem::create_directories(dir_);
    sceneText_ = sceneToToml(sc_);
    writeFileAtomically(dir_ + "/scene.toml", sceneText_);
    writeDataFile(dir_ + "/packing.data", s_, info_);
    reorder();
    vv_->start(s_, kSample);
    x0_ = topX(s_);
    k0_ = kineticBulk(s_);
    u0_ = vv_->result().potentialEnergy;
    sampler_->create(dir_ + "/timeseries.csv");
    if (sc_.run.dumpEvery > 0) {
        dump_.create(dir_ + "/dump.lammpstrj");
        dump_.append(formatDumpFrame(s_, 0, info_.h));
    }
    if (sc_.shear.mode == ShearSpec::Mode::Force) stop_.judge(0.0, 0.0);
}

template <class Archive>
void ShearRunner::visit(Archive& a, State& st) {
    a.field("state.x", st.x);
    a.field("state.y", st.y);
    a.field("state.vx", st.vx);
    a.field("state.vy", st.vy);
    a.field("state.imageX", st.imageX);
    a.field("state.imageY", st.imageY);
    a.field("state.diameter", st.diameter);
    a.field("state.mass", st.mass);
    a.field("state.id", st.id);
    a.field("state.memory_order", memoryOrder_);
    a.custom(
        "state.role",
        [&] {
            std::vector<double> v;
            for (Role r : st.role) v.push_back(static_cast<double>(r));
            return v;
        },
        [&](const std::vector<double>& v) {
            st.role.clear();
            for (double r : v) {
                if (r != 0.0 && r != 1.0 && r != 2.0)
                    throw std::invalid_argument("holds " + std::to_string(r) +
                                                "; roles are 0, 1, 2 (bulk, bottom, top)");
                st.role.push_back(static_cast<Role>(static_cast<int>(r)));
            }
        });
    a.custom(
        "box",
        [&] {
            return std::vector<double>{st.box.Lx, st.box.Ly, st.box.periodicY ? 1.0 : 0.0};
        },
        [&](const std::vector<double>& b) {
            const auto length = [](double L) { return std::isfinite(L) && L > 0.0; };
            if (b.size() != 3 || !length(b[0]) || !length(b[1]) || (b[2] != 0.0 && b[2] != 1.0))
                throw std::invalid_argument("not Lx Ly periodicY (finite lengths > 0, 0 or 1)");
            st.box = Box{b[0], b[1], b[2] != 0.0};
        });
    a.field("engine", engineState_);
    a.field("vv.fx", vvMemory_.result.fx);
    a.field("vv.fy", vvMemory_.result.fy);
    a.field("vv.power", vvMemory_.result.dampingPower);
    a.field("vv.topVelocity", vvMemory_.topVelocity);
    a.field("vv.steps", vvMemory_.steps);
    a.field("vv.work", vvMemory_.budget.workByTop);
    a.field("vv.dissipated", vvMemory_.budget.dissipated);
    a.field("vv.constraintWork", vvMemory_.budget.workByConstraint);
    a.field("x0", x0_);
    a.field("k0", k0_);
    a.field("u0", u0_);
    a.field("seconds", seconds_);
    std::int64_t N0 = info_.N0;
    a.field("info.N0", N0);
    info_.N0 = N0;
    a.field("info.h", info_.h);
    a.field("info.phi", info_.phi);
    std::vector<std::int64_t> seed;
    if (info_.seed) seed = {static_cast<std::int64_t>(*info_.seed)};
    a.field("info.seed", seed); // empty: the packing records none
    info_.seed = seed.empty() ? std::nullopt
                              : std::optional<std::uint64_t>(static_cast<std::uint64_t>(seed[0]));
    a.field("packing", packingJson_);
    a.field("scene", sceneText_);
    if (sampler_) sampler_->visit(a); // the means and profiles
    a.custom(
        "stop", [&] { return stop_.save(); },
        [&](const std::vector<double>& v) { stop_.restore(v); });
    a.field("timeseries.bytes", seriesBytes_);
    a.field("timeseries.xxh3", seriesHash_);
    a.field("dump.bytes", dumpBytes_);
    a.field("dump.xxh3", dumpHash_);
    // What the run is, from the checkpoint alone: "running", or "complete" with every output's
    // length and checksum (a summary.json says what it likes; resume believes this).
    a.field("run.status", status_);
    a.field("run.outputs", outputsRecord_);
}

void ShearRunner::writeCheckpoint() {
    // The streamed files first: the checkpoint records how long they were when it was taken.
    seriesBytes_ = static_cast<std::int64_t>(sampler_->sync());
    seriesHash_ = static_cast<std::int64_t>(sampler_->checksum());
    dumpBytes_ = dump_.isOpen() ? static_cast<std::int64_t>(dump_.sync()) : 0;
    dumpHash_ = dump_.isOpen() ? static_cast<std::int64_t>(dump_.checksum()) : 0;
    engineState_ = engine_->internalState();
    vvMemory_ = vv_->memory();
    const Permutation byId = idOrder(s_);
    const Permutation rank = inverse(byId);
    memoryOrder_.assign(rank.begin(), rank.end());
    State stored = permuted(s_, byId);
    Checkpoint c;
    CheckpointSaver saver{c};
    visit(saver, stored);
    c.write(dir_ + "/checkpoint.txt");
}

void ShearRunner::writeFinalCheckpoint() {
    nlohmann::json record = nlohmann::json::object();
    for (const std::string& name : runOutputs()) {
        const std::string path = dir_ + "/" + name;
        if (name == "checkpoint.txt" || !std::filesystem::exists(path)) continue;
        // The streamed files' checksums ran as they were written: not read again (a dump can be
        // gigabytes); the whole files are read once.
        const FileDigest d = name == "timeseries.csv"
                                 ? FileDigest{sampler_->sync(), sampler_->checksum()}
                             : name == "dump.lammpstrj" && dump_.isOpen()
                                 ? FileDigest{dump_.sync(), dump_.checksum()}
                                 : digestOfFile(path);
        record[name] = {{"bytes", d.bytes}, {"xxh3", d.xxh3}};
    }
    status_ = "complete";
    outputsRecord_ = record.dump();
    writeCheckpoint();
}

void ShearRunner::resume(const Checkpoint& c) {
    // The state and geometry first (the sampler, built on them by setUp(), does not exist yet
    // and visit() skips it), then the sampler's part.
    CheckpointLoader loader{c};
    visit(loader, s_);
    // A checkpoint that parses must still describe this run before anything uses it.
    const std::size_t n = s_.x.size();
    if (n == 0) c.refuse("state.x", "no disks");
    for (const char* f :
         {"state.y", "state.vx", "state.vy", "state.imageX", "state.imageY", "state.diameter",
          "state.mass", "state.id", "state.role", "state.memory_order", "vv.fx", "vv.fy"})
        c.requireSize(f, n);
    const auto positive = [&](const char* f, const std::vector<double>& v) {
        for (std::size_t i = 0; i < n; ++i)
            if (!(std::isfinite(v[i]) && v[i] > 0.0))
                c.refuse(f, "disk " + std::to_string(i + 1) + " has " + std::to_string(v[i]) +
                                ", not finite and > 0");
    };
    positive("state.diameter", s_.diameter);
    positive("state.mass", s_.mass);
    // Within the reach (core/Reach.hpp, as the data-file reader): farther is a corrupt number,
    // which the cell index and image arithmetic cannot take.
    for (std::size_t i = 0; i < n; ++i)
        if (!withinReach(s_.x[i], s_.y[i], s_.box))
            c.refuse(std::abs(s_.x[i]) < kReachPeriods * s_.box.Lx ? "state.y" : "state.x",
                     "disk " + std::to_string(i + 1) + " lies beyond 2^20 box lengths");
    if (info_.N0 < 0) c.refuse("info.N0", "is negative");
    if (c.integerArray("info.seed").size() > 1) c.refuse("info.seed", "holds more than one seed");
    if (!nlohmann::json::accept(packingJson_) || !nlohmann::json::parse(packingJson_).is_object())
        c.refuse("packing", "is not a JSON object");
    // The state passes what a data file must (ids, finite velocities), and agrees with the
    // packing record beside it: a checkpoint whose checksum was made again after an edit is
    // caught here, not by a run that fails later blaming dt, or a summary that contradicts.
    {
        std::vector<std::int64_t> ids(s_.id.begin(), s_.id.end());
        std::sort(ids.begin(), ids.end());
        if (ids.front() < 1)
            c.refuse("state.id", "holds " + std::to_string(ids.front()) + ": ids are >= 1");
        if (const auto d = std::adjacent_find(ids.begin(), ids.end()); d != ids.end())
            c.refuse("state.id", "holds id " + std::to_string(*d) + " twice");
        for (std::size_t i = 0; i < n; ++i)
            if (!(std::isfinite(s_.vx[i]) && std::isfinite(s_.vy[i])))
                c.refuse("state.vx",
                         "disk " + std::to_string(i + 1) + " has a non-finite velocity");
        const nlohmann::json pj = nlohmann::json::parse(packingJson_);
        const auto number = [&](const char* section, const char* key) {
            const auto s = pj.find(section);
            if (s == pj.end() || !s->is_object() || !s->contains(key) || !(*s)[key].is_number())
                c.refuse("packing", std::string("has no number ") + section + "." + key);
            return (*s)[key].get<double>();
        };
        if (number("geometry", "Lx") != s_.box.Lx || number("geometry", "Ly") != s_.box.Ly)
            c.refuse("box", "is " + shortestReal(s_.box.Lx) + " x " + shortestReal(s_.box.Ly) +
                                ", the packing's " + shortestReal(number("geometry", "Lx")) +
                                " x " + shortestReal(number("geometry", "Ly")));
        if (number("geometry", "h") != info_.h) c.refuse("info.h", "differs from the packing's h");
        const long bulk = std::count(s_.role.begin(), s_.role.end(), Role::Bulk);
        if (number("geometry", "N_bulk") != static_cast<double>(bulk))
            c.refuse("state.role", std::to_string(bulk) + " bulk disks, the packing's N_bulk " +
                                       shortestReal(number("geometry", "N_bulk")));
        const nlohmann::json seed =
            pj.value("provenance", nlohmann::json::object()).value("seed", nlohmann::json());
        if (seed.is_number_unsigned() != info_.seed.has_value() ||
            (info_.seed && seed.get<std::uint64_t>() != *info_.seed))
            c.refuse("info.seed", "differs from the packing's provenance seed " + seed.dump());
    }
    // scene.toml may differ from the run's scene only in keys that change no result.
    const std::string changed =
        firstResultDifference(parseScene(sceneText_, dir_ + "/checkpoint.txt"), sc_);
    if (!changed.empty())
        refuse(changed + ": a resumed run keeps every key that changes results, and dump_every "
                         "(`granshear scene --schema`: changes_results)");
    {
        Permutation rank(n);
        for (std::size_t k = 0; k < n; ++k) {
            if (memoryOrder_[k] < 0 || memoryOrder_[k] >= static_cast<std::int64_t>(n))
                c.refuse("state.memory_order", "entry " + std::to_string(k) + " is " +
                                                   std::to_string(memoryOrder_[k]) +
                                                   ", outside 0.." + std::to_string(n - 1));
            rank[k] = static_cast<std::uint32_t>(memoryOrder_[k]);
        }
        try {
            permute(s_, rank); // back into the order the run kept them in
        } catch (const std::invalid_argument& e) {
            c.refuse("state.memory_order", e.what());
        }
    }
    setUp();
    if (vvMemory_.steps < 0 || vvMemory_.steps > nSteps_)
        c.refuse("vv.steps", std::to_string(vvMemory_.steps) + " is outside this run's 0.." +
                                 std::to_string(nSteps_) + " steps");
    sampler_->visit(loader);
    try {
        engine_->restoreInternalState(s_, engineState_);
    } catch (const std::invalid_argument& e) {
        c.refuse("engine", e.what());
    }
    vv_->resume(s_, vvMemory_);
    secondsBefore_ = seconds_;
    const auto streamed = [&](const char* f, std::int64_t bytes, const std::string& path) {
        std::error_code ec;
        const std::uintmax_t size = std::filesystem::file_size(path, ec);
        if (bytes < 0) c.refuse(f, std::to_string(bytes) + " is negative");
        if (ec) c.refuse(f, path + " cannot be read: " + ec.message());
        if (static_cast<std::uintmax_t>(bytes) > size)
            c.refuse(f, std::to_string(bytes) + " is beyond the " + std::to_string(size) +
                            " bytes of " + path + " (cut since the checkpoint?)");
        return static_cast<std::uint64_t>(bytes);
    };
    if (status_ != "running") c.refuse("run.status", "\"" + status_ + "\" is not a run to resume");
    try { // a streamed file that is not the one written is bad input, named: exit 2
        sampler_->resumeAt(dir_ + "/timeseries.csv",
                           streamed("timeseries.bytes", seriesBytes_, dir_ + "/timeseries.csv"),
                           static_cast<std::uint64_t>(seriesHash_));
        if (sc_.run.dumpEvery > 0)
            dump_.resumeAt(dir_ + "/dump.lammpstrj",
                           streamed("dump.bytes", dumpBytes_, dir_ + "/dump.lammpstrj"),
                           static_cast<std::uint64_t>(dumpHash_));
    } catch (const std::runtime_error& e) {
        throw std::invalid_argument(std::string(e.what()) + " (--resume appends only to the files "
                                                            "its checkpoint vouches for)");
    }
}

void ShearRunner::reorder() {
    const Permutation order = engine_->preferredOrder(s_);
    if (order.empty()) return;
    permute(s_, order);
    engine_->reordered(s_);
    vv_->reordered(s_, order);
}

std::string ShearRunner::likelyCause() const {
    if (sc_.run.dt > dtBound_) return "likely cause: dt above the stability bound";
    // Random placement's overlaps are up to a diameter deep: their forces throw disks out of the
    // box at the same simulated time for any dt, so the time step is not to blame.
    if (sc_.packing.from.empty() && sc_.packing.minimizer == "none")
        return "likely cause: the packing was not quenched ([packing] minimizer = \"none\"): "
               "random placement's overlaps push disks apart faster than any wall holds them, "
               "whatever the time step; quench it (minimizer = \"cg\") or start from a quenched "
               "packing file";
    return "likely cause: the time step is too large for this scene's deepest overlaps or "
           "damping";
}

std::string ShearRunner::instability(const StressSample& m) const {
    char msg[512];
    const long step = vv_->steps();
    for (std::size_t i = 0; i < s_.size(); ++i)
        if (!std::isfinite(s_.x[i]) || !std::isfinite(s_.y[i]) || !std::isfinite(s_.vx[i]) ||
            !std::isfinite(s_.vy[i])) {
            std::snprintf(msg, sizeof msg,
                          "unstable at step %ld: disk id %lld has a non-finite position or "
                          "velocity (dt = %g, stability bound %.4g); %s",
                          step, static_cast<long long>(s_.id[i]), sc_.run.dt, dtBound_,
                          likelyCause().c_str());
            return msg;
        }
    // A disk that tunnels through a boundary layer, or crosses more periods than an image count
    // (and a data file) holds, has left the scene even if every number is finite.
    const double lo = -info_.h, hi = s_.box.Ly + info_.h;
    for (std::size_t i = 0; i < s_.size(); ++i) {
        const bool escaped =
            !s_.box.periodicY && s_.role[i] == Role::Bulk && !(s_.y[i] >= lo && s_.y[i] <= hi);
        if (escaped || !imageWithinReach(s_.imageX[i]) || !imageWithinReach(s_.imageY[i])) {
            std::snprintf(msg, sizeof msg,
                          "unstable at step %ld: disk id %lld %s (dt = %g, stability bound %.4g); "
                          "%s",
                          step, static_cast<long long>(s_.id[i]),
                          escaped ? "left the walled box (bulk y outside [-h, L_y + h])"
                                  : "crossed more than 2^20 periods",
                          sc_.run.dt, dtBound_, likelyCause().c_str());
            return msg;
        }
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
        std::snprintf(
            msg, sizeof msg,
            "unstable at step %ld: total energy grew by %.3e beyond the work supplied "
            "(%.3e); fastest disk id %lld at speed %.3e (dt = %g, stability bound %.4g); %s",
            step, grown, supplied, static_cast<long long>(s_.id[fastest]), std::sqrt(v2),
            sc_.run.dt, dtBound_, likelyCause().c_str());
        return msg;
    }
    return {};
}

bool ShearRunner::storable() const {
    for (std::size_t i = 0; i < s_.size(); ++i)
        if (!(withinReach(s_.x[i], s_.y[i], s_.box) && std::isfinite(s_.vx[i]) &&
              std::isfinite(s_.vy[i]) && imageWithinReach(s_.imageX[i]) &&
              imageWithinReach(s_.imageY[i])))
            return false;
    return true;
}

void ShearRunner::sample() {
    const StressSample m = sampler_->measure(s_, vv_->result());
    failure_ = instability(m);
    if (!failure_.empty()) return;
    const double gamma = (topX(s_) - x0_) / s_.box.Ly;
    sampler_->record(m, {vv_->steps(), vv_->time(), gamma, topX(s_), vv_->topVelocity()}, s_,
                     vv_->result());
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
        if (run.dumpEvery > 0 && step % run.dumpEvery == 0)
            dump_.append(formatDumpFrame(s_, step, info_.h));
        if (sampling) sample();
        if (!outcome_.empty()) break;
        if (failure_.empty() && step % kSortEvery == 0) reorder();
        if (!failure_.empty()) {
            if (storable()) writeCheckpoint();
            break;
        }
        const auto now = std::chrono::steady_clock::now();
        seconds_ = secondsBefore_ + std::chrono::duration<double>(now - t0).count();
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
            const double rate = static_cast<double>(step - first) / (seconds_ - secondsBefore_);
            std::fprintf(stderr, "\r  step %ld/%ld  strain %.4f  %.0f steps/s  %.0f s left   ",
                         step, nSteps_, (topX(s_) - x0_) / s_.box.Ly, rate,
                         static_cast<double>(nSteps_ - step) / rate);
        }
    }
    if (showProgress) std::fprintf(stderr, "\n");
    if (!failure_.empty()) {
        if (!storable())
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
    rep.seconds = seconds_;
    rep.interrupted = interrupted;
    rep.signal = interrupted ? interruptSignal() : 0;
    rep.meanSigma = sampler_->sigma().mean;
    rep.sampled = sampler_->sigma().samples > 0;
    rep.verdict = verdict_;
    return rep;
}

void ShearRunner::writeOutputs(const std::string& status) {
    const bool keep = status != "failed" || storable(); // a state to write and to evaluate
    Result last;
    if (keep)
        engine_->evaluate(s_, Request{.energy = true}, last);
    else
        last.potentialEnergy = std::numeric_limits<double>::quiet_NaN(); // null in the summary
    const double dK = kineticBulk(s_) - k0_, dU = last.potentialEnergy - u0_;
    const EnergyBudget& eb = vv_->energyBudget();
    const double residual = eb.workSupplied() - eb.dissipated - (dK + dU);

    const MeanError mSigma = sampler_->sigma(), mTop = sampler_->topWall(),
                    mBottom = sampler_->bottomWall();
    const nlohmann::json balance = !s_.box.periodicY && sc_.shear.mode != ShearSpec::Mode::None
                                       ? momentumBalance(mSigma, mTop, mBottom)
                                       : nlohmann::json();
    verdict_ = !outcome_.empty()     ? outcome_
               : balance.is_object() ? balance["verdict"].get<std::string>()
               : mSigma.samples == 0 ? "no samples in the averaging window"
                                     : "";
    const nlohmann::json packing = nlohmann::json::parse(packingJson_);
    nlohmann::json sceneJson;
    {
        std::ostringstream js;
        js << toml::json_formatter{toml::parse(sceneToToml(sc_))};
        sceneJson = nlohmann::json::parse(js.str());
    }
    const long steps = vv_->steps();
    nlohmann::json summary = nlohmann::json{
        {"status", status},
        {"failure", failure_},
        {"program",
         {{"name", "granshear"},
          {"version", GRANSHEAR_VERSION},
          {"git_commit", gitCommit()},
          {"results_version", kResultsVersion}}},
        {"scene", sceneJson},
        {"seed", info_.seed ? nlohmann::json(*info_.seed) : nlohmann::json(nullptr)},
        {"provenance", packing["provenance"]},
        {"geometry", packing["geometry"]},
        {"quench", packing["quench"]},
        {"window", {{"from_strain", sc_.run.averageFrom}, {"samples", mSigma.samples}}},
        {"means", sampler_->means()},
        {"momentum_balance", balance},
        {"outcome", outcome_.empty() ? nlohmann::json()
                                     : nlohmann::json{{"verdict", outcome_},
                                                      {"strain", stop_.lastStrain()},
                                                      {"time", stop_.lastTime()},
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
          {"steps_per_second", static_cast<double>(steps) / seconds_},
          {"atom_steps_per_second",
           static_cast<double>(steps) * static_cast<double>(s_.size()) / seconds_},
          {"list_builds", engine_->rebuildCount()},
          {"threads", threadCount()},
          {"engine", sc_.run.engine}}}};

    // The streamed files are synced before the summary that vouches for them is written.
    const bool whole = status == "complete";
    summary["streamed"] = {{"timeseries.csv", {{"bytes", sampler_->sync()}, {"complete", whole}}}};
    if (dump_.isOpen())
        summary["streamed"]["dump.lammpstrj"] = {{"bytes", dump_.sync()}, {"complete", whole}};
    writeFileAtomically(dir_ + "/profiles.csv", sampler_->profilesCsv());
    if (keep) writeDataFile(dir_ + "/final.data", s_, info_);
    writeFileAtomically(dir_ + "/summary.json", summary.dump(2) + "\n");
}

} // namespace

RunReport runScene(const Scene& sc, PreparedPacking pk, const std::string& dir,
                   const RunControl& control) {
    ShearRunner runner(sc, dir);
    runner.begin(std::move(pk));
    return runner.loop(control);
}

RunReport resumeRun(const std::string& dir, const RunControl& control) {
    // What the run is comes from its checkpoint (checksummed, and checked field by field);
    // summary.json is believed only when it refuses (a run that failed).
    std::string said;
    if (std::filesystem::exists(dir + "/summary.json")) {
        const nlohmann::json j = nlohmann::json::parse(
            readTextFile(dir + "/summary.json", std::size_t{64} << 20), nullptr, false);
        const nlohmann::json status = j.is_object() ? j.value("status", nlohmann::json()) : j;
        if (!status.is_string())
            throw std::invalid_argument(dir + "/summary.json: not a granshear summary (no status)");
        said = status.get<std::string>();
        if (said == "failed")
            throw std::invalid_argument(dir + ": the run failed (" +
                                        j.value("failure", std::string("see summary.json")) +
                                        "); there is nothing to resume");
    }
    const std::string ck = dir + "/checkpoint.txt";
    if (!std::filesystem::exists(ck))
        throw std::invalid_argument(
            dir + ": no checkpoint.txt" +
            (said == "complete" ? ": summary.json says complete, but no checkpoint vouches for it"
                                : ": nothing to resume from"));
    const Checkpoint c = Checkpoint::read(ck);
    const std::string& status = c.text("run.status");
    const std::vector<std::int64_t>& steps = c.integerArray("vv.steps");
    if (steps.size() != 1) c.refuse("vv.steps", "is not one step count");
    if (status == "complete") {
        // Every output must be the one the run finished with.
        const nlohmann::json record = nlohmann::json::parse(c.text("run.outputs"), nullptr, false);
        if (!record.is_object() || record.empty())
            c.refuse("run.outputs", "is not a record of the run's outputs");
        for (const auto& [name, want] : record.items()) {
            if (std::find(runOutputs().begin(), runOutputs().end(), name) == runOutputs().end() ||
                !want.is_object() || !want.value("bytes", nlohmann::json()).is_number_unsigned() ||
                !want.value("xxh3", nlohmann::json()).is_number_unsigned())
                c.refuse("run.outputs", "holds " + name + ", which is no output of a run");
            const std::string path = dir + "/" + name;
            FileDigest have;
            try {
                have = digestOfFile(path);
            } catch (const std::runtime_error& e) {
                throw std::invalid_argument(std::string(e.what()) +
                                            " (the finished run recorded it: restore it, or run "
                                            "again)");
            }
            if (have.bytes != want["bytes"].get<std::uint64_t>() ||
                have.xxh3 != want["xxh3"].get<std::uint64_t>())
                throw std::invalid_argument(path + " is not the file the run finished with (" +
                                            std::to_string(have.bytes) + " bytes, recorded " +
                                            std::to_string(want["bytes"].get<std::uint64_t>()) +
                                            "): it was changed since");
        }
        RunReport r;
        r.alreadyComplete = true;
        r.steps = static_cast<long>(steps[0]);
        return r;
    }
    if (said == "complete")
        throw std::invalid_argument(dir + "/summary.json says complete, but checkpoint.txt says " +
                                    "step " + std::to_string(steps[0]) +
                                    " of an unfinished run: "
                                    "summary.json was changed or is not this run's");
    const Scene sc = loadScene(dir + "/scene.toml");
    ShearRunner runner(sc, dir);
    runner.resume(c);
    return runner.loop(control);
}

} // namespace granshear
