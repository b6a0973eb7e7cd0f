#include "protocols/RunCheckpoint.hpp"

#include "core/Reach.hpp"
#include "io/StreamedFile.hpp"
#include "io/TextFields.hpp"
#include "scene/SceneSchema.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <limits>

namespace granshear {

namespace {

constexpr FieldRule kPerDisk{.perDisk = true};
constexpr FieldRule kPositivePerDisk{.perDisk = true, .min = 0.0, .above = true};
constexpr FieldRule kImagePerDisk{.perDisk = true, .min = -kReachPeriods, .max = kReachPeriods};
constexpr FieldRule kNotNegative{.min = 0.0};

/// The one field list, for saving and loading alike (the loader checks each rule).
template <class Archive>
void visitFields(Archive& a, RunCheckpoint& rc) {
    State& st = rc.state;
    RunRecord& r = rc.record;
    a.field("state.x", st.x, kPerDisk); // within the reach: checked with the box, in load()
    a.field("state.y", st.y, kPerDisk);
    a.field("state.vx", st.vx, kPerDisk);
    a.field("state.vy", st.vy, kPerDisk);
    a.field("state.imageX", st.imageX, kImagePerDisk);
    a.field("state.imageY", st.imageY, kImagePerDisk);
    a.field("state.diameter", st.diameter, kPositivePerDisk);
    a.field("state.mass", st.mass, kPositivePerDisk);
    a.field("state.id", st.id, FieldRule{.perDisk = true, .min = 1.0}); // unique: in load()
    a.field("state.memory_order", rc.memoryOrder, FieldRule{.perDisk = true, .min = 0.0});
    a.custom(
        "state.role",
        [&] {
            std::vector<double> v;
            for (Role role : st.role) v.push_back(static_cast<double>(role));
            return v;
        },
        [&](const std::vector<double>& v) {
            st.role.clear();
            for (double role : v) {
                if (role != 0.0 && role != 1.0 && role != 2.0)
                    throw std::invalid_argument("holds " + shortestReal(role) +
                                                "; roles are 0, 1, 2 (bulk, bottom, top)");
                st.role.push_back(static_cast<Role>(static_cast<int>(role)));
            }
        },
        kPerDisk);
    a.custom(
        "box",
        [&] {
            return std::vector<double>{st.box.Lx, st.box.Ly, st.box.periodicY ? 1.0 : 0.0};
        },
        [&](const std::vector<double>& b) {
            if (b.size() != 3 || !(b[0] > 0.0) || !(b[1] > 0.0) || (b[2] != 0.0 && b[2] != 1.0))
                throw std::invalid_argument("not Lx Ly periodicY (lengths > 0, 0 or 1)");
            st.box = Box{b[0], b[1], b[2] != 0.0};
        });
    a.field("engine", rc.engine);
    a.field("vv.fx", rc.vv.result.fx, kPerDisk);
    a.field("vv.fy", rc.vv.result.fy, kPerDisk);
    a.field("vv.power", rc.vv.result.dampingPower);
    a.field("vv.topVelocity", rc.vv.topVelocity);
    a.field("vv.steps", rc.vv.steps, kNotNegative); // at most the run's steps: after setUp
    a.field("vv.work", rc.vv.budget.workByTop);
    a.field("vv.dissipated", rc.vv.budget.dissipated);
    a.field("vv.constraintWork", rc.vv.budget.workByConstraint);
    a.field("x0", r.x0);
    a.field("k0", r.k0);
    a.field("u0", r.u0);
    // At most 1e10 s (three centuries): a wall clock beyond it is no run's (printed whole, 1e308
    // was a 309-digit "done" line).
    a.field("seconds", r.seconds, FieldRule{.min = 0.0, .max = 1e10});
    std::int64_t N0 = r.info.N0;
    a.field("info.N0", N0, kNotNegative);
    r.info.N0 = static_cast<long>(N0);
    a.field("info.h", r.info.h, kNotNegative);
    a.field("info.phi", r.info.phi, kNotNegative);
    std::vector<std::int64_t> seed; // empty: the packing records none
    if (r.info.seed) seed = {static_cast<std::int64_t>(*r.info.seed)};
    a.field("info.seed", seed);
    r.info.seed = seed.empty() ? std::nullopt
                               : std::optional<std::uint64_t>(static_cast<std::uint64_t>(seed[0]));
    a.field("packing", r.packingJson);
    a.field("scene", r.sceneText);
    a.custom(
        "stop", [&] { return rc.stop; }, [&](const std::vector<double>& v) { rc.stop = v; });
    a.field("timeseries.bytes", r.seriesBytes, kNotNegative);
    a.field("timeseries.xxh3", r.seriesHash);
    a.field("dump.bytes", r.dumpBytes, kNotNegative);
    a.field("dump.xxh3", r.dumpHash);
    a.field("run.status", r.status);
    a.field("run.outputs", r.outputs);
    a.optionalField("run.instructions", r.instructions);
}

/// The state agrees with itself and with the packing record beside it: a checkpoint whose
/// checksum was made again after an edit is caught here, not by a run that fails later blaming
/// dt, or a summary that contradicts its provenance.
void checkState(const Checkpoint& c, const RunCheckpoint& rc) {
    const State& s = rc.state;
    const RunRecord& r = rc.record;
    const std::size_t n = s.size();
    std::vector<std::int64_t> ids(s.id.begin(), s.id.end());
    std::sort(ids.begin(), ids.end());
    if (const auto d = std::adjacent_find(ids.begin(), ids.end()); d != ids.end())
        c.refuse("state.id", "holds id " + std::to_string(*d) + " twice");
    if (c.integerArray("info.seed").size() > 1) c.refuse("info.seed", "holds more than one seed");

    const nlohmann::json pj = nlohmann::json::parse(r.packingJson, nullptr, false);
    if (!pj.is_object()) c.refuse("packing", "is not a JSON object");
    const auto number = [&](const char* section, const char* key) {
        const auto it = pj.find(section);
        if (it == pj.end() || !it->is_object() || !it->contains(key) || !(*it)[key].is_number())
            c.refuse("packing", std::string("has no number ") + section + "." + key);
        return (*it)[key].get<double>();
    };
    if (number("geometry", "Lx") != s.box.Lx || number("geometry", "Ly") != s.box.Ly)
        c.refuse("box", "is " + shortestReal(s.box.Lx) + " x " + shortestReal(s.box.Ly) +
                            ", the packing's " + shortestReal(number("geometry", "Lx")) + " x " +
                            shortestReal(number("geometry", "Ly")));
    if (number("geometry", "h") != r.info.h) c.refuse("info.h", "differs from the packing's h");
    const long bulk = std::count(s.role.begin(), s.role.end(), Role::Bulk);
    if (number("geometry", "N_bulk") != static_cast<double>(bulk))
        c.refuse("state.role", std::to_string(bulk) + " bulk disks, the packing's N_bulk " +
                                   shortestReal(number("geometry", "N_bulk")));
    const nlohmann::json seed =
        pj.value("provenance", nlohmann::json::object()).value("seed", nlohmann::json());
    if (seed.is_number_unsigned() != r.info.seed.has_value() ||
        (r.info.seed && seed.get<std::uint64_t>() != *r.info.seed))
        c.refuse("info.seed", "differs from the packing's provenance seed " + seed.dump());
    // Checked after the box agrees with the packing's: a box of 1e-300 was blamed on state.x.
    for (std::size_t i = 0; i < n; ++i)
        if (!withinReach(s.x[i], s.y[i], s.box))
            c.refuse(std::abs(s.x[i]) < kReachPeriods * s.box.Lx ? "state.y" : "state.x",
                     "disk " + std::to_string(i + 1) + " lies beyond 2^20 box lengths");
    // A walled box (h > 0) is not periodic in y, and its disks carry no y image counts; the
    // boundaries move as one (top disks at the top's velocity, bottom disks at rest). Each was
    // resumed unchecked, or blamed on scene.toml ("needs a walled packing").
    if (s.box.periodicY != (r.info.h == 0.0))
        c.refuse("box", std::string("periodicY is ") + (s.box.periodicY ? "1" : "0") +
                            ", but the packing's h is " + shortestReal(r.info.h));
    for (std::size_t i = 0; i < n; ++i) {
        if (!s.box.periodicY && s.imageY[i] != 0)
            c.refuse("state.imageY", "disk " + std::to_string(i + 1) + " is " +
                                         std::to_string(s.imageY[i]) + " in a walled box");
        const bool moving = s.role[i] == Role::Top;
        if (s.role[i] != Role::Bulk &&
            (s.vx[i] != (moving ? rc.vv.topVelocity : 0.0) || s.vy[i] != 0.0))
            c.refuse("state.vx", "boundary disk " + std::to_string(i + 1) +
                                     " does not move with its boundary (vx " +
                                     shortestReal(s.vx[i]) + ", vy " + shortestReal(s.vy[i]) +
                                     ", vv.topVelocity " + shortestReal(rc.vv.topVelocity) + ")");
    }
    // The packing's counts: info.N0 is its bulk count (PackingInfo), and the boundaries' sizes.
    if (r.info.N0 != bulk)
        c.refuse("info.N0",
                 std::to_string(r.info.N0) + ", the packing's N_bulk " + std::to_string(bulk));
    for (const auto& [role, key] : {std::pair{Role::Top, "N_top"}, {Role::Bottom, "N_bottom"}})
        if (number("geometry", key) !=
            static_cast<double>(std::count(s.role.begin(), s.role.end(), role)))
            c.refuse("state.role", std::string("disagrees with the packing's ") + key);
    if (number("geometry", "phi_quench_box") != r.info.phi)
        c.refuse("info.phi", "differs from the packing's phi_quench_box");
}

} // namespace

Checkpoint RunCheckpoint::save() && {
    Checkpoint c;
    CheckpointSaver saver{c};
    visitFields(saver, *this);
    return c;
}

RunCheckpoint RunCheckpoint::takeBack(Checkpoint& c) {
    RunCheckpoint rc;
    CheckpointTaker taker{c};
    visitFields(taker, rc);
    return rc;
}

RunCheckpoint RunCheckpoint::load(const Checkpoint& c) {
    RunCheckpoint rc;
    CheckpointLoader loader{c};
    visitFields(loader, rc);
    checkState(c, rc);
    return rc;
}

State RunCheckpoint::takeStateInMemoryOrder(const Checkpoint& c) {
    const std::size_t n = state.size();
    Permutation rank(n);
    for (std::size_t k = 0; k < n; ++k) {
        if (memoryOrder[k] >= static_cast<std::int64_t>(n))
            c.refuse("state.memory_order", "entry " + std::to_string(k) + " is " +
                                               std::to_string(memoryOrder[k]) + ", outside 0.." +
                                               std::to_string(n - 1));
        rank[k] = static_cast<std::uint32_t>(memoryOrder[k]);
    }
    State s = std::move(state);
    try {
        permute(s, rank); // back into the order the run kept them in
    } catch (const std::invalid_argument& e) {
        c.refuse("state.memory_order", e.what());
    }
    return s;
}

namespace {

void verifyFinishedOutputs(const Checkpoint& c, const std::string& dir,
                           const std::vector<std::string>& outputs) {
    const nlohmann::json record = nlohmann::json::parse(c.text("run.outputs"), nullptr, false);
    if (!record.is_object() || record.empty())
        c.refuse("run.outputs", "is not a record of the run's outputs");
    // Every file a finished run writes is recorded (the dump when it ran one): a record without
    // profiles.csv left that file unverified.
    const std::vector<std::int64_t>& dumpBytes = c.integerArray("dump.bytes");
    for (const std::string& name : outputs)
        if (name != "checkpoint.txt" && !record.contains(name) &&
            (name != "dump.lammpstrj" || (!dumpBytes.empty() && dumpBytes[0] != 0)))
            c.refuse("run.outputs", "does not record " + name + ", which the run wrote");
    for (const auto& [name, want] : record.items()) {
        if (std::find(outputs.begin(), outputs.end(), name) == outputs.end() || !want.is_object() ||
            !want.value("bytes", nlohmann::json()).is_number_unsigned() ||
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
        const auto bytes = want["bytes"].get<std::uint64_t>();
        if (have.bytes != bytes || have.xxh3 != want["xxh3"].get<std::uint64_t>())
            throw std::invalid_argument(path + " is not the file the run finished with (" +
                                        std::to_string(have.bytes) + " bytes, recorded " +
                                        std::to_string(bytes) + "): it was changed since");
    }
}

} // namespace

RunStanding readRunStanding(const std::string& dir, const std::vector<std::string>& outputs) {
    std::string said; // what summary.json says, if there is one
    if (std::filesystem::exists(dir + "/summary.json")) {
        const nlohmann::json j = nlohmann::json::parse(
            readTextFile(dir + "/summary.json", std::size_t{64} << 20), nullptr, false);
        const nlohmann::json status = j.is_object() ? j.value("status", nlohmann::json()) : j;
        if (!status.is_string())
            throw std::invalid_argument(dir + "/summary.json: not a granshear summary (no status)");
        said = status.get<std::string>();
        if (said == "failed") {
            std::string why = j.value("failure", std::string());
            if (why.empty()) why = "see summary.json"; // not "()"
            throw std::invalid_argument(dir + ": the run failed (" + excerpt(why) +
                                        "); there is nothing to resume");
        }
    }
    const std::string ck = dir + "/checkpoint.txt";
    if (!std::filesystem::exists(ck))
        throw std::invalid_argument(
            dir + ": no checkpoint.txt" +
            (said == "complete" ? ": summary.json says complete, but no checkpoint vouches for it"
                                : ": nothing to resume from"));
    // Read through a symlink, a checkpoint from elsewhere ran, to fail writing it (exit 1).
    if (std::filesystem::is_symlink(ck))
        throw std::invalid_argument(ck + " is a symbolic link: not the checkpoint the run wrote");
    RunStanding st{Checkpoint::read(ck)};
    const Checkpoint& c = st.checkpoint;
    const std::vector<std::int64_t>& steps = c.integerArray("vv.steps");
    if (steps.size() != 1) c.refuse("vv.steps", "is not one step count");
    st.steps = static_cast<long>(steps[0]);
    st.complete = c.text("run.status") == "complete";
    if (st.complete) {
        verifyFinishedOutputs(c, dir, outputs);
        // The last step is always sampled.
        const std::vector<std::int64_t>& bytes = c.integerArray("timeseries.bytes");
        if (bytes.size() != 1 || bytes[0] < 0) c.refuse("timeseries.bytes", "is not one length");
        checkSeriesEnd(c, dir + "/timeseries.csv", static_cast<std::uint64_t>(bytes[0]), st.steps);
    } else if (said == "complete")
        throw std::invalid_argument(dir + "/summary.json says complete, but checkpoint.txt says " +
                                    "step " + std::to_string(st.steps) +
                                    " of an unfinished run: summary.json was changed or is not "
                                    "this run's");
    return st;
}

std::string outputsRecord(const std::string& dir, const std::vector<std::string>& outputs,
                          const std::map<std::string, FileDigest>& known) {
    nlohmann::json record = nlohmann::json::object();
    for (const std::string& name : outputs) {
        const std::string path = dir + "/" + name;
        if (name == "checkpoint.txt" || !std::filesystem::exists(path)) continue;
        const auto k = known.find(name);
        const FileDigest d = k != known.end() ? k->second : digestOfFile(path);
        record[name] = {{"bytes", d.bytes}, {"xxh3", d.xxh3}};
    }
    return record.dump();
}

void checkSeriesEnd(const Checkpoint& c, const std::string& path, std::uint64_t bytes,
                    long lastSample) {
    // A step count edited to the run's end made --resume write "complete" over rows it never
    // had; edited to 0, it appended a second series after the first.
    const std::uint64_t from = bytes > 4096 ? bytes - 4096 : 0; // a row is < 1 kB
    std::string tail(static_cast<std::size_t>(bytes - from), '\0');
    std::ifstream in(path, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(from));
    in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
    if (!in) c.refuse("timeseries.bytes", "cannot read the last row of " + path);
    if (!tail.empty() && tail.back() == '\n') tail.pop_back();
    const std::string row = tail.substr(tail.rfind('\n') + 1);
    long step = 0;
    if (row.rfind("step,", 0) != 0) {
        const auto [at, ec] = std::from_chars(row.data(), row.data() + row.size(), step);
        if (ec != std::errc() || at == row.data() + row.size() || *at != ',')
            c.refuse("timeseries.bytes", path + " does not end in a row of the series");
    }
    if (step != lastSample)
        c.refuse("vv.steps", std::to_string(c.integerArray("vv.steps").at(0)) + " steps, but " +
                                 path + "'s last row is " +
                                 (step == 0 ? "its header" : "step " + std::to_string(step)) +
                                 (lastSample == 0 ? ", not the header alone"
                                                  : ", not step " + std::to_string(lastSample)));
}

std::uint64_t streamedLength(const Checkpoint& c, const char* field, std::int64_t bytes,
                             const std::string& path) {
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) c.refuse(field, path + " cannot be read: " + ec.message());
    if (static_cast<std::uintmax_t>(bytes) > size)
        c.refuse(field, std::to_string(bytes) + " is beyond the " + std::to_string(size) +
                            " bytes of " + path + " (cut since the checkpoint?)");
    return static_cast<std::uint64_t>(bytes);
}

} // namespace granshear
