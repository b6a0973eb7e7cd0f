// Shear runs (protocols/ShearRun, MODEL.md §3–5): a whole run writing its directory, bit-exact
// resume, stop verdicts, refusals before any work, unstable and escaping runs failing with a
// diagnosis, and both engines giving the same time series.

#include "Support.hpp"

#include "core/InstructionSet.hpp"

#include "io/Checkpoint.hpp"
#include "protocols/Preparation.hpp"
#include "protocols/ShearRun.hpp"
#include "scene/Scene.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace granshear::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> splitCsv(const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    return cells;
}

TEST(ShearRun, WritesACompleteRunDirectory) {
    const fs::path dir = fs::temp_directory_path() / "granshear_run_test";
    fs::remove_all(dir);
    const Scene sc =
        parseScene("[packing]\nN0 = 150\nseed = 9\n[run]\nstrain = 0.05\nsample_every = 7\n"
                   "dump_every = 50\n",
                   "t");
    const RunReport rep = runScene(sc, smallPacking(), dir.string());
    EXPECT_FALSE(rep.interrupted);
    for (const char* f : {"packing.data", "final.data", "timeseries.csv", "profiles.csv",
                          "summary.json", "dump.lammpstrj"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    for (const auto& entry : fs::directory_iterator(dir))
        EXPECT_NE(entry.path().filename().string()[0], '.') << "temporary left: " << entry.path();
    std::ifstream js(dir / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(js);
    EXPECT_EQ(j["status"], "complete");
    EXPECT_EQ(j["performance"]["steps"], rep.steps);
    EXPECT_DOUBLE_EQ(j["means"]["sigma"]["mean"].get<double>(),
                     j["means"]["sigma_yx"]["mean"].get<double>());
    EXPECT_EQ(j["scene"]["run"]["sample_every"], 7);
    // One row per sample (every 7th step and the last), plus the header.
    // Each cell as printf prints its column's format (parsed back and printed again: the same
    // text, exponent digits and trailing zeros included).
    const std::map<std::string, const char*> printf = {{"step", "%.0f"},
                                                       {"time", "%.10g"},
                                                       {"strain", "%.10g"},
                                                       {"top_x", "%.12g"},
                                                       {"top_vx", "%.10g"},
                                                       {"sigma", "%.10e"},
                                                       {"sigma_yx", "%.10e"},
                                                       {"pressure", "%.10e"},
                                                       {"top_wall_stress", "%.10e"},
                                                       {"kinetic", "%.10e"},
                                                       {"bottom_wall_stress", "%.10e"},
                                                       {"potential", "%.10e"},
                                                       {"contacts", "%.0f"}};
    std::ifstream ts(dir / "timeseries.csv");
    std::string header;
    std::getline(ts, header);
    const std::vector<std::string> names = splitCsv(header);
    ASSERT_EQ(names.size(), printf.size());
    // %g drops trailing zeros, so the precision shows in the most digits a column takes: all 12
    // somewhere in top_x, whose values have more.
    const auto digits = [](const std::string& cell) {
        const std::string mantissa = cell.substr(0, cell.find('e'));
        const auto first = mantissa.find_first_of("123456789");
        if (first == std::string::npos) return 0L;
        return static_cast<long>(
            std::count_if(mantissa.begin() + static_cast<long>(first), mantissa.end(), ::isdigit));
    };
    std::map<std::string, long> most;
    long rows = 0;
    for (std::string line; std::getline(ts, line); ++rows) {
        const std::vector<std::string> cells = splitCsv(line);
        ASSERT_EQ(cells.size(), names.size()) << line;
        for (std::size_t c = 0; c < cells.size(); ++c) {
            char again[64];
            std::snprintf(again, sizeof again, printf.at(names[c]), std::stod(cells[c]));
            EXPECT_EQ(cells[c], again) << names[c] << " in " << line;
            most[names[c]] = std::max(most[names[c]], digits(cells[c]));
        }
    }
    EXPECT_EQ(most["top_x"], 12);
    EXPECT_EQ(most["sigma"], 11);
    EXPECT_EQ(rows, rep.steps / 7 + (rep.steps % 7 != 0));
    const double Ly = smallPacking().state.box.Ly;
    EXPECT_EQ(rep.steps, static_cast<long>(std::ceil(0.05 * Ly / (1e-3 * Ly * 0.05))));
}

TEST(ShearRun, RefusesAnUnstableTimeStepBeforeWritingAnything) {
    const fs::path dir = fs::temp_directory_path() / "granshear_unstable";
    fs::remove_all(dir);
    const Scene sc = parseScene("[interaction]\ndamping = 10\n[run]\ndt = 0.05\n", "t");
    EXPECT_NEAR(stableTimeStep(sc.interaction, 1.0, 1.0), 0.0167, 2e-4); // MODEL.md §3: b = 10
    try {
        runScene(sc, smallPacking(), dir.string());
        ADD_FAILURE() << "ran with an unstable dt";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("stability bound"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir));
    EXPECT_NEAR(stableTimeStep(Interaction{}, 1.0, 1.0), 0.54, 0.01);
}

TEST(ShearRun, AResumedRunContinuesBitForBit) {
    // Stopped twice at steps unrelated to the checkpoint interval (as a signal would), once
    // between the sorts into memory order (every 1000 steps) and once right after one, each time
    // resumed: every output is byte-identical to the uninterrupted run's.
    for (const char* engine : {"cells", "reference"}) {
        const std::string text =
            std::string("[packing]\nN0 = 150\nseed = 9\n[shear]\nlinear_profile = "
                        "true\n[run]\nstrain = 0.12\nsample_every = 3\n"
                        "checkpoint_every = 100\ndump_every = 40\nengine = \"") +
            engine + "\"\n";
        const Scene sc = parseScene(text, "t");
        const fs::path whole = fs::temp_directory_path() / "granshear_whole";
        const fs::path parts = fs::temp_directory_path() / "granshear_parts";
        fs::remove_all(whole);
        fs::remove_all(parts);
        const RunReport a = runScene(sc, smallPacking(), whole.string());
        const RunReport b1 = runScene(sc, smallPacking(), parts.string(), RunControl{1457});
        ASSERT_TRUE(b1.interrupted);
        ASSERT_EQ(b1.steps, 1457);
        const RunReport b2 = resumeRun(parts.string(), RunControl{2000});
        ASSERT_TRUE(b2.interrupted);
        // A run killed after its last checkpoint has streamed rows and frames past it, the last
        // one cut off: resuming cuts them back.
        for (const char* f : {"timeseries.csv", "dump.lammpstrj"})
            std::ofstream(parts / f, std::ios::app) << "900,rows written after the checkpoint\n9";
        const RunReport b3 = resumeRun(parts.string());
        ASSERT_FALSE(b3.interrupted);
        EXPECT_EQ(a.steps, b3.steps);
        for (const char* f : {"timeseries.csv", "final.data", "profiles.csv", "dump.lammpstrj"})
            EXPECT_EQ(readFile(whole / f), readFile(parts / f)) << engine << ": " << f;
        EXPECT_EQ(a.meanSigma, b3.meanSigma);
        std::ifstream js(parts / "summary.json");
        EXPECT_EQ(nlohmann::json::parse(js)["status"], "complete");
    }
}

TEST(ShearRun, WritingACheckpointLeavesTheRunAsItWas) {
    // A checkpoint borrows the run's state in id order and gives it back in the memory order
    // (the cell engine's, not the ids'): a checkpoint every step changes no output.
    const fs::path dir = freshTestDirectory("shear_run_lend");
    std::string outputs[2];
    for (int every : {0, 1}) {
        const Scene sc =
            parseScene("[packing]\nN0 = 150\nseed = 9\n[run]\nstrain = 0.02\nsample_every = 5\n"
                       "dump_every = 50\ncheckpoint_every = " +
                           std::to_string(every) + "\n",
                       "t");
        const fs::path run = dir / std::to_string(every);
        ASSERT_FALSE(runScene(sc, smallPacking(), run.string()).interrupted);
        for (const char* f : {"timeseries.csv", "final.data", "profiles.csv", "dump.lammpstrj"})
            outputs[every] += readFile(run / f);
    }
    EXPECT_FALSE(outputs[0].empty());
    EXPECT_TRUE(outputs[0] == outputs[1]);
}

TEST(ShearRun, ACheckpointWithTheOldListAnchorResumesBitForBit) {
    // Checkpoints before the cell engine's sums stopped following its list held the list's
    // anchor (4 values per disk) as "engine": such a checkpoint resumes, the anchor ignored, and
    // ends as the uninterrupted run does. Other counts are refused (AResealedCheckpoint...).
    const Scene sc = parseScene(
        "[packing]\nN0 = 150\nseed = 9\n[run]\nstrain = 0.05\ncheckpoint_every = 100\n", "t");
    const fs::path dir = freshTestDirectory("shear_run");
    const fs::path whole = dir / "whole", parts = dir / "parts";
    runScene(sc, smallPacking(), whole.string());
    ASSERT_TRUE(runScene(sc, smallPacking(), parts.string(), RunControl{250}).interrupted);
    const std::string path = (parts / "checkpoint.txt").string();
    Checkpoint c = Checkpoint::read(path);
    EXPECT_TRUE(c.array("engine").empty()); // what a checkpoint holds now
    c.numbers["engine"].assign(4 * c.array("state.x").size(), 0.5);
    c.write(path);
    EXPECT_FALSE(resumeRun(parts.string()).interrupted);
    for (const char* f : {"timeseries.csv", "final.data", "profiles.csv"})
        EXPECT_TRUE(readFile(whole / f) == readFile(parts / f)) << f;
}

TEST(ShearRun, APackingWithShuffledIdsSortsEachCellByPositionAndResumesSo) {
    // Ids that do not follow space (a shuffled or foreign file) leave a cell's disks in random
    // order by id: the cell engine then orders a cell by position (cells/SpatialOrder.hpp),
    // says so in the summary, and its checkpoint carries the rule, so that a resumed run sorts
    // at step 2000 as the whole run did. The same checkpoint without the rule (by id, as older
    // checkpoints) resumes, and parts from the whole run after that sort.
    static const PreparedPacking placed =
        preparePacking(parseScene("[packing]\nN0 = 400\nseed = 4\n", "t"));
    PreparedPacking pk = placed;
    const Permutation deal = shuffled(pk.state.size(), 21);
    for (std::size_t i = 0; i < pk.state.size(); ++i) pk.state.id[i] = deal[i] + 1;
    const Scene sc = parseScene("[packing]\nN0 = 400\n[run]\nstrain = 0.105\nsample_every = "
                                "50\ncheckpoint_every = 100\n",
                                "t");
    const fs::path dir = freshTestDirectory("shear_run_shuffled");
    const fs::path whole = dir / "whole", parts = dir / "parts", byId = dir / "by_id";
    const RunReport a = runScene(sc, pk, whole.string());
    ASSERT_GT(a.steps, 2000);
    const auto memoryOrder = [](const fs::path& run) {
        std::ifstream js(run / "summary.json");
        return nlohmann::json::parse(js)["performance"]["memory_order"].get<std::string>();
    };
    EXPECT_EQ(memoryOrder(whole), "cells, by position within a cell");
    for (const fs::path& run : {parts, byId})
        ASSERT_TRUE(runScene(sc, pk, run.string(), RunControl{1457}).interrupted);
    const std::string path = (byId / "checkpoint.txt").string();
    Checkpoint c = Checkpoint::read(path);
    EXPECT_EQ(c.array("engine"), std::vector<double>{1.0});
    c.numbers["engine"].clear();
    c.write(path);
    EXPECT_FALSE(resumeRun(parts.string()).interrupted);
    EXPECT_FALSE(resumeRun(byId.string()).interrupted);
    EXPECT_EQ(memoryOrder(parts), memoryOrder(whole));
    EXPECT_EQ(memoryOrder(byId), "cells, by id within a cell");
    for (const char* f : {"timeseries.csv", "final.data", "profiles.csv"})
        EXPECT_TRUE(readFile(whole / f) == readFile(parts / f)) << f;
    EXPECT_FALSE(readFile(whole / "final.data") == readFile(byId / "final.data"));
    // The placed packing's own ids follow space: by id, and its checkpoint saves no rule.
    const fs::path own = dir / "own";
    ASSERT_TRUE(runScene(sc, placed, own.string(), RunControl{150}).interrupted);
    EXPECT_TRUE(Checkpoint::read((own / "checkpoint.txt").string()).array("engine").empty());
}

TEST(ShearRun, TheSummaryCountsTheListedPairsOfAnEngineWithAList) {
    // performance.listed_pairs: the cell engine's list at its last build (between the contacts
    // and all pairs); null for the reference engine, which keeps no list.
    for (const char* engine : {"cells", "reference"}) {
        const fs::path dir = freshTestDirectory("shear_run") / engine;
        const Scene sc = parseScene(std::string("[packing]\nN0 = 150\nseed = 9\n[run]\nstrain = "
                                                "0.01\nengine = \"") +
                                        engine + "\"\n",
                                    "t");
        runScene(sc, smallPacking(), dir.string());
        std::ifstream js(dir / "summary.json");
        const nlohmann::json j = nlohmann::json::parse(js);
        const nlohmann::json& pairs = j["performance"]["listed_pairs"];
        if (std::string(engine) == "reference") {
            EXPECT_TRUE(pairs.is_null()) << pairs;
            continue;
        }
        ASSERT_TRUE(pairs.is_number()) << pairs;
        const auto n = static_cast<double>(smallPacking().state.size());
        EXPECT_GT(pairs.get<double>(), 0.5 * 3.0 * n);  // more than the contacts (z > 3)
        EXPECT_LT(pairs.get<double>(), 0.5 * 12.0 * n); // far fewer than all pairs
    }
}

TEST(ShearRun, ACheckpointKeepsItsInstructionSetUnlessTheSceneNamesAnother) {
    // A run records the set its engine ran on. Resumed where `auto` means another set it is
    // refused, naming the field; with the other set named in scene.toml it continues, and the
    // outputs are the uninterrupted run's bytes (every set gives the same bits). A checkpoint
    // written before the set was recorded resumes as it did.
    if (!supports(InstructionSet::Avx2)) GTEST_SKIP() << "this CPU has no AVX2: one set only";
    const std::string text = "[packing]\nN0 = 150\nseed = 9\n[run]\nstrain = 0.05\n"
                             "checkpoint_every = 100\n";
    const fs::path dir = freshTestDirectory("shear_run");
    const fs::path whole = dir / "whole", parts = dir / "parts", old = dir / "old";
    runScene(parseScene(text, "t"), smallPacking(), whole.string());
    const Scene baseline = parseScene(text + "instructions = \"baseline\"\n", "t");
    ASSERT_TRUE(runScene(baseline, smallPacking(), parts.string(), RunControl{250}).interrupted);
    EXPECT_EQ(Checkpoint::read((parts / "checkpoint.txt").string()).text("run.instructions"),
              "baseline");
    const auto sceneSays = [&](const std::string& set) {
        std::string scene = readFile(parts / "scene.toml");
        const std::size_t at = scene.find("\ninstructions = ");
        ASSERT_NE(at, std::string::npos) << scene;
        scene.replace(at + 1, scene.find('\n', at + 1) - at - 1, "instructions = '" + set + "'");
        std::ofstream(parts / "scene.toml") << scene;
    };
    sceneSays("auto");
    try {
        resumeRun(parts.string());
        ADD_FAILURE() << "resumed a baseline run on avx2 unasked";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("run.instructions: 'baseline' ran this run"),
                  std::string::npos)
            << e.what();
    }
    sceneSays("avx2");
    EXPECT_FALSE(resumeRun(parts.string()).interrupted);
    for (const char* f : {"timeseries.csv", "final.data", "profiles.csv"})
        EXPECT_TRUE(readFile(whole / f) == readFile(parts / f)) << f;
    std::ifstream js(parts / "summary.json");
    EXPECT_EQ(nlohmann::json::parse(js)["performance"]["instructions"], "avx2");

    ASSERT_TRUE(runScene(baseline, smallPacking(), old.string(), RunControl{250}).interrupted);
    Checkpoint c = Checkpoint::read((old / "checkpoint.txt").string());
    c.texts.erase("run.instructions");
    c.write((old / "checkpoint.txt").string());
    EXPECT_FALSE(resumeRun(old.string()).interrupted);
    EXPECT_TRUE(readFile(whole / "final.data") == readFile(old / "final.data"));
}

TEST(ShearRun, AResumedCheckpointMustDescribeItsRunEvenWithAFreshChecksum) {
    // A checkpoint edited and sealed again (its checksum made anew) passes the file's own check:
    // its state must still pass a data file's checks and agree with the packing record and the
    // files beside it, or --resume refuses naming the field (it ran to "complete" with a
    // duplicate id, blamed a box of 20 on dt, cut timeseries.csv inside its header).
    const Scene sc = parseScene(
        "[packing]\nN0 = 150\nseed = 9\n[run]\nstrain = 0.05\ncheckpoint_every = 100\n", "t");
    const fs::path dir = fs::temp_directory_path() / "granshear_tamper";
    fs::remove_all(dir);
    ASSERT_TRUE(runScene(sc, smallPacking(), dir.string(), RunControl{250}).interrupted);
    const std::string path = (dir / "checkpoint.txt").string();
    const Checkpoint original = Checkpoint::read(path);
    const auto refusedAfter = [&](const std::function<void(Checkpoint&)>& edit,
                                  const std::string& says) {
        Checkpoint c = original;
        edit(c);
        c.write(path);
        try {
            resumeRun(dir.string());
            ADD_FAILURE() << "resumed a checkpoint that should say: " << says;
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
        }
        original.write(path);
    };
    refusedAfter([](Checkpoint& c) { c.integers["state.id"][1] = c.integers["state.id"][0]; },
                 "twice");
    refusedAfter([](Checkpoint& c) { c.integers["state.id"][0] = 0; }, "is 0, allowed >= 1");
    refusedAfter([](Checkpoint& c) { c.integers["state.imageX"][3] = (1 << 20) + 1; },
                 "state.imageX: disk 4 is 1048577, allowed [-1048576, 1048576]");
    refusedAfter([](Checkpoint& c) { c.numbers["box"][0] = 20.0; }, "the packing's");
    refusedAfter([](Checkpoint& c) { c.integers["info.seed"] = {999}; }, "info.seed");
    refusedAfter([](Checkpoint& c) { c.integers["timeseries.bytes"] = {100}; },
                 "bytes are not those the checkpoint recorded");
    refusedAfter(
        [](Checkpoint& c) {
            std::string& p = c.texts["packing"];
            p.replace(p.find("\"Lx\""), 4, "\"L_x\"");
        },
        "has no number geometry.Lx");
    refusedAfter([](Checkpoint& c) { c.texts["run.status"] = "done"; }, "is not a run to resume");
    // Untouched, it resumes to the end.
    EXPECT_FALSE(resumeRun(dir.string()).interrupted);
    fs::remove_all(dir);
}

/// Edits a copy of the checkpoint in `dir`, seals it again, and expects --resume to refuse it
/// with a message holding `says`; the original is put back after.
void expectResumeRefused(const fs::path& dir, const std::function<void(Checkpoint&)>& edit,
                         const std::string& says) {
    const std::string path = (dir / "checkpoint.txt").string();
    const Checkpoint original = Checkpoint::read(path);
    Checkpoint c = original;
    edit(c);
    c.write(path);
    try {
        const RunReport r = resumeRun(dir.string());
        ADD_FAILURE() << "resumed (" << r.steps << " steps, complete " << r.alreadyComplete
                      << ") a checkpoint that should say: " << says;
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
        // Numbers short: no 309-digit DBL_MAX (a 64-bit integer has at most 20 digits).
        const std::string w = e.what();
        std::size_t run = 0, longest = 0;
        for (char ch : w) longest = std::max(longest, run = std::isdigit(ch) ? run + 1 : 0);
        EXPECT_LE(longest, 20u) << w;
    }
    original.write(path);
}

TEST(ShearRun, AResealedCheckpointIsHeldToItsRunAtTheExtremes) {
    // The hostile-input pass: each field of visitFields at an extreme, sealed again. The first
    // group resumed, or was refused blaming another field or scene.toml, or crashed, before
    // the checks it names; the second group was refused already and is kept as a record.
    const Scene sc = parseScene(
        "[packing]\nN0 = 150\nseed = 9\n[run]\nstrain = 0.05\ncheckpoint_every = 100\n", "t");
    const fs::path dir = freshTestDirectory("shear_run");
    ASSERT_TRUE(runScene(sc, smallPacking(), dir.string(), RunControl{250}).interrupted);
    const auto refused = [&](const std::function<void(Checkpoint&)>& edit,
                             const std::string& says) { expectResumeRefused(dir, edit, says); };
    // Defects found (each resumed or misnamed before its fix).
    refused([](Checkpoint& c) { c.numbers["state.x"].pop_back(); }, "as many as state.x holds");
    refused([](Checkpoint& c) { c.integers["state.imageY"][0] = 1; }, "1 in a walled box");
    refused([](Checkpoint& c) { c.numbers["box"][0] = 1e-300; }, "box: is 1e-300 x");
    refused([](Checkpoint& c) { c.numbers["box"][2] = 1.0; }, "box: periodicY is 1");
    refused([](Checkpoint& c) { c.numbers["vv.topVelocity"] = {1e308}; },
            "does not move with its boundary");
    refused(
        [](Checkpoint& c) {
            auto& role = c.numbers["state.role"];
            const auto top = std::find(role.begin(), role.end(), 2.0);
            const auto bottom = std::find(role.begin(), role.end(), 1.0);
            std::iter_swap(top, bottom); // the counts kept, two disks in the wrong boundary
        },
        "does not move with its boundary");
    refused([](Checkpoint& c) { c.integers["vv.steps"] = {1000}; },
            "last row is step 250, not step 1000");
    refused([](Checkpoint& c) { c.integers["vv.steps"] = {0}; }, "not the header alone");
    refused([](Checkpoint& c) { c.numbers["seconds"] = {1e308}; }, "allowed [0, 1e10]");
    refused([](Checkpoint& c) { c.integers["info.N0"] = {INT64_MAX}; }, "the packing's N_bulk");
    refused([](Checkpoint& c) { c.numbers["info.phi"] = {1e308}; }, "phi_quench_box");
    refused(
        [](Checkpoint& c) {
            c.numbers["mean.sigma"] = {3.0, 0.0, 0.0};
        },
        "level 0 does not count its 3 values");
    refused(
        [](Checkpoint& c) {
            c.numbers["stop"] = {0.0, 0.0, -1e308, 0.0};
        },
        "saved time -1e308 is not");
    refused([](Checkpoint& c) { c.texts["run.status"] = "running\n"; }, "'running?'");
    refused([](Checkpoint& c) { c.texts["scene"] = "[[["; }, "scene: the scene text:1:3");
    refused([](Checkpoint& c) { c.numbers["state.diameter"][0] = 5e-324; },
            "the state it holds cannot run");
    const auto firstBulk = [](const Checkpoint& c) {
        const auto& role = c.numbers.at("state.role");
        return static_cast<std::size_t>(std::find(role.begin(), role.end(), 0.0) - role.begin());
    };
    // These ran a step and failed, exit 3, blaming dt ("grew by -inf ... (inf)").
    refused([&](Checkpoint& c) { c.numbers["state.vx"][firstBulk(c)] = 1e200; },
            "the state it holds cannot run: its state.vx, state.vy: disk id");
    refused([&](Checkpoint& c) { c.numbers["state.vx"][firstBulk(c)] = 1e200; },
            "starts at speed 1e+200");
    refused([](Checkpoint& c) { c.numbers["k0"] = {-1e308}; },
            "fails the run's check before any step");
    // Refused already: kept so that what was tried stays tried.
    refused([](Checkpoint& c) { c.numbers["state.x"][0] = 1e308; }, "beyond 2^20 box lengths");
    refused([](Checkpoint& c) { c.numbers["state.diameter"][0] = -0.0; }, "is -0, allowed > 0");
    refused([](Checkpoint& c) { c.integers["state.id"][0] = INT64_MIN; }, "allowed >= 1");
    refused([](Checkpoint& c) { c.integers["state.memory_order"][1] = 0; }, "not a permutation");
    refused([](Checkpoint& c) { c.integers["state.memory_order"][1] = INT64_MAX; }, "outside 0..");
    refused([](Checkpoint& c) { c.integers["vv.steps"] = {INT64_MAX}; }, "outside this run's");
    refused([](Checkpoint& c) { c.integers["vv.steps"] = {1, 2}; }, "vv.steps: is not one");
    refused([](Checkpoint& c) { c.integers["timeseries.bytes"] = {INT64_MAX}; }, "is beyond the");
    refused([](Checkpoint& c) { c.numbers["engine"] = {1.0, 2.0, 3.0}; }, "engine: engine");
    refused([](Checkpoint& c) { c.numbers["profiles"].pop_back(); }, "stress bins");
    refused([](Checkpoint& c) { c.numbers["stop"] = {0.0}; }, "odd number of values");
    refused([](Checkpoint& c) { c.numbers["state.role"][0] = 0.5; }, "holds 0.5; roles are");
    refused([](Checkpoint& c) { c.integers["info.seed"] = {1, 1}; }, "more than one seed");
    refused([](Checkpoint& c) { c.texts["packing"] = "{"; }, "is not a JSON object");
    refused([](Checkpoint& c) { c.texts.erase("run.outputs"); }, "missing (as text)");
    refused([](Checkpoint& c) { c.texts["run.status"] = "complete"; }, "run.outputs");
    EXPECT_TRUE(resumeRun(dir.string(), RunControl{300}).interrupted); // untouched: it resumes
}

TEST(ShearRun, AFinishedRunIsVouchedForWhole) {
    const Scene sc = parseScene("[packing]\nN0 = 150\nseed = 9\n[run]\nstrain = 0.02\n", "t");
    const fs::path dir = freshTestDirectory("shear_run");
    ASSERT_FALSE(runScene(sc, smallPacking(), dir.string()).interrupted);
    const auto outputs = [](const std::function<void(nlohmann::json&)>& edit) {
        return [edit](Checkpoint& c) {
            nlohmann::json j = nlohmann::json::parse(c.texts["run.outputs"]);
            edit(j);
            c.texts["run.outputs"] = j.dump();
        };
    };
    // Defects found: a record without profiles.csv left it unverified ("already complete"
    // over a changed file); a step count cut to 5 was reported as the run's.
    expectResumeRefused(dir, outputs([](nlohmann::json& j) { j.erase("profiles.csv"); }),
                        "does not record profiles.csv");
    expectResumeRefused(
        dir, [](Checkpoint& c) { c.integers["vv.steps"] = {5}; }, "not step 5");
    // Refused already.
    expectResumeRefused(dir, outputs([](nlohmann::json& j) {
                            j["../x"] = {{"bytes", 0}, {"xxh3", 0}};
                        }),
                        "holds ../x, which is no output");
    expectResumeRefused(dir, outputs([](nlohmann::json& j) {
                            j["/etc/passwd"] = {{"bytes", 0}, {"xxh3", 0}};
                        }),
                        "holds /etc/passwd, which is no output");
    expectResumeRefused(dir, outputs([](nlohmann::json& j) { j["profiles.csv"]["bytes"] = -1; }),
                        "holds profiles.csv, which is no output");
    expectResumeRefused(
        dir, [](Checkpoint& c) { c.texts["run.outputs"] = "{\"a\":"; }, "is not a record");
    EXPECT_TRUE(resumeRun(dir.string()).alreadyComplete); // untouched
    // A checkpoint through a symlink was read and run from (and failed writing, exit 1).
    fs::rename(dir / "checkpoint.txt", dir.parent_path() / "elsewhere.txt");
    fs::create_symlink(dir.parent_path() / "elsewhere.txt", dir / "checkpoint.txt");
    EXPECT_THROW(resumeRun(dir.string()), std::invalid_argument);
    fs::remove(dir / "checkpoint.txt");
    fs::rename(dir.parent_path() / "elsewhere.txt", dir / "checkpoint.txt");
    EXPECT_TRUE(resumeRun(dir.string()).alreadyComplete);
}

TEST(ShearRun, StreamedFilesAreWrittenAsTheRunGoesAndTheSummarySaysSo) {
    // Memory does not hold the series: it is on disk, in whole rows, by the first checkpoint.
    const fs::path dir = fs::temp_directory_path() / "granshear_streamed";
    fs::remove_all(dir);
    const Scene sc = parseScene("[packing]\nN0 = 150\nseed = 9\n[run]\nstrain = 0.05\n"
                                "sample_every = 5\ncheckpoint_every = 100\ndump_every = 50\n",
                                "t");
    const RunReport r = runScene(sc, smallPacking(), dir.string(), RunControl{300});
    ASSERT_TRUE(r.interrupted);
    const std::string series = readFile(dir / "timeseries.csv");
    EXPECT_EQ(std::count(series.begin(), series.end(), '\n'), 1 + 300 / 5); // header + rows
    EXPECT_EQ(series.back(), '\n');
    const std::string dump = readFile(dir / "dump.lammpstrj");
    EXPECT_EQ(dump.rfind("ITEM: TIMESTEP\n0\n", 0), 0u) << "the dump starts with step 0";
    EXPECT_NE(dump.find("radius ix iy\n"), std::string::npos);
    std::ifstream js(dir / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(js);
    EXPECT_EQ(j["status"], "interrupted");
    EXPECT_FALSE(j["streamed"]["timeseries.csv"]["complete"]);
    EXPECT_EQ(j["streamed"]["timeseries.csv"]["bytes"], series.size());
    EXPECT_EQ(j["streamed"]["dump.lammpstrj"]["bytes"], dump.size());
    // A window past the end of the run: no samples, and no mean (never 0 ± 0).
    const Scene late = parseScene("[packing]\nN0 = 150\nseed = 9\n[run]\nstrain = 0.01\n"
                                  "average_from = 5\n",
                                  "t");
    fs::remove_all(dir);
    EXPECT_FALSE(runScene(late, smallPacking(), dir.string()).sampled);
    std::ifstream js2(dir / "summary.json");
    const nlohmann::json k = nlohmann::json::parse(js2);
    EXPECT_TRUE(k["means"]["sigma"]["mean"].is_null());
    EXPECT_EQ(k["means"]["sigma"]["samples"], 0);
}

TEST(ShearRun, ConstantForceRunsAreStoppedFlowingOrUndecided) {
    // MODEL.md §5's criterion with a 100 τ window: far below the yield stress the top creeps to
    // rest; far above it flows past flow_strain; a run shorter than the window stays undecided.
    struct Case {
        double stress, time;
        const char* verdict;
    };
    for (const Case c : {Case{1e-5, 2000.0, "stopped"}, Case{5e-3, 2000.0, "flowing"},
                         Case{1e-5, 50.0, "undecided"}}) {
        const fs::path dir = fs::temp_directory_path() / "granshear_force_outcome";
        fs::remove_all(dir);
        const Scene sc = parseScene(
            "[packing]\nN0 = 150\nseed = 9\n[shear]\nmode = \"force\"\nstress = " +
                std::to_string(c.stress) +
                "\nstop_window = 100\nflow_strain = 0.05\n[run]\nsample_every = 20\ntime = " +
                std::to_string(c.time) + "\n",
            "t");
        const RunReport rep = runScene(sc, smallPacking(), dir.string());
        std::ifstream js(dir / "summary.json");
        const nlohmann::json out = nlohmann::json::parse(js)["outcome"];
        EXPECT_EQ(out["verdict"], c.verdict) << c.stress << " " << c.time;
        const double strain = out["strain"].get<double>(), time = out["time"].get<double>();
        const std::string verdict = c.verdict;
        if (verdict == "flowing") {
            EXPECT_GE(strain, 0.05);
        } else if (verdict == "stopped") {
            EXPECT_LT(std::abs(strain), 0.05);
            EXPECT_GE(time, 100.0);
        }
        // A decided run ends at its decision, an undecided one at [run] time.
        if (verdict == "undecided") {
            EXPECT_NEAR(time, c.time, 1.0);
        } else {
            EXPECT_LT(rep.steps, std::lround(c.time / 0.05));
        }
    }
}

TEST(ShearRun, AnUnstableRunStopsWithADiagnosticAfterACheckpoint) {
    // dt = 1.2, forced past the bound (0.54) with allow_unstable_dt: the energy explodes.
    const fs::path dir = fs::temp_directory_path() / "granshear_blowup";
    fs::remove_all(dir);
    const Scene sc = parseScene("[run]\ndt = 1.2\nallow_unstable_dt = true\nstrain = 5\n", "t");
    try {
        runScene(sc, smallPacking(), dir.string());
        ADD_FAILURE() << "an unstable run completed";
    } catch (const RunFailure& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("unstable at step"), std::string::npos) << msg;
        EXPECT_NE(msg.find("disk"), std::string::npos) << msg;
        EXPECT_NE(msg.find("stability bound"), std::string::npos) << msg;
    }
    EXPECT_TRUE(fs::exists(dir / "checkpoint.txt"));
    std::ifstream js(dir / "summary.json");
    EXPECT_EQ(nlohmann::json::parse(js)["status"], "failed");
}

/// The failure a run from `s` under `sc` ends with ("" when it completes).
std::string failureOf(const Scene& sc, const State& s, const fs::path& dir) {
    fs::remove_all(dir);
    PreparedPacking p = smallPacking();
    p.state = s;
    try {
        runScene(sc, p, dir.string());
    } catch (const RunFailure& e) {
        return e.what();
    }
    return {};
}

TEST(ShearRun, ADiskThatLeavesTheSceneFailsTheRun) {
    // (A state whose own velocities throw a disk out is refused before the run starts:
    // test_run_plan; RunHealth's every verdict: test_run_health.)
    const Scene sc = parseScene("[run]\nstrain = 0.001\n", "t");
    const State& packed = smallPacking().state;
    std::size_t bulk = 0;
    while (packed.role[bulk] != Role::Bulk) ++bulk;
    // Through the bottom boundary layer in a few steps, at just under the half diameter per step
    // a starting state may move: finite, so kept for the post-mortem.
    State through = packed;
    through.vy[bulk] = -9.0;
    const fs::path a = fs::temp_directory_path() / "granshear_escape";
    const std::string msg = failureOf(sc, through, a);
    EXPECT_NE(msg.find("left the walled box"), std::string::npos) << msg;
    EXPECT_TRUE(fs::exists(a / "final.data"));
    // A stiff law at a dt far above its bound (allowed: allow_unstable_dt) flings the overlapping
    // disks of a random placement beyond the reach in a step: no data file or checkpoint holds
    // that, so nothing is written.
    const State unquenched =
        preparePacking(parseScene("[packing]\nN0 = 150\nseed = 9\nminimizer = \"none\"\n", "t"))
            .state;
    const fs::path b = fs::temp_directory_path() / "granshear_across";
    const std::string far = failureOf(parseScene("[interaction]\ndamping = 0\nepsilon = 1e6\n"
                                                 "[run]\nstrain = 1e-4\nsample_every = 1\n"
                                                 "dt = 10\nallow_unstable_dt = true\n",
                                                 "t"),
                                      unquenched, b);
    EXPECT_NE(far.find("unstable at step 1"), std::string::npos) << far;
    EXPECT_NE(far.find("likely cause: dt above the stability bound"), std::string::npos) << far;
    EXPECT_NE(far.find("final.data and the checkpoint were not written"), std::string::npos) << far;
    EXPECT_FALSE(fs::exists(b / "final.data"));
    EXPECT_FALSE(fs::exists(b / "checkpoint.txt"));
    std::ifstream js(b / "summary.json");
    EXPECT_EQ(nlohmann::json::parse(js)["status"], "failed");
    fs::remove_all(a);
    fs::remove_all(b);
}

TEST(ShearRun, AStressNoContactCanHoldIsRefusedBeforeWritingAnything) {
    const fs::path dir = fs::temp_directory_path() / "granshear_shove";
    fs::remove_all(dir);
    const Scene sc =
        parseScene("[shear]\nmode = \"force\"\nstress = 1e300\n[run]\ntime = 1\n", "t");
    try {
        runScene(sc, smallPacking(), dir.string());
        ADD_FAILURE() << "ran with a stress of 1e300";
    } catch (const SceneError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("[shear] stress = 1e300 drives the top boundary"), std::string::npos)
            << msg;
        const auto at = msg.find("allowed |stress| <= ");
        ASSERT_NE(at, std::string::npos) << msg;
        EXPECT_FALSE(fs::exists(dir));
        // The stated bound is the bound applied: just inside it the run is not refused.
        Scene edge = sc;
        edge.shear.stress = std::stod(msg.substr(at + 20)) * (1.0 - 1e-5);
        edge.run.time = 0.05;
        try {
            runScene(edge, smallPacking(), dir.string());
        } catch (const SceneError& inside) {
            ADD_FAILURE() << "refused inside the stated bound: " << inside.what();
        } catch (const RunFailure&) { // such a shove may still fail the run: not refused
        }
    }
    fs::remove_all(dir);
}

TEST(ShearRun, ANegativeStressAveragesAlongItsDrive) {
    // Under a negative stress the strain runs negative: the window must still fill.
    const fs::path dir = fs::temp_directory_path() / "granshear_backwards";
    fs::remove_all(dir);
    const Scene sc = parseScene(
        "[shear]\nmode = \"force\"\nstress = -4e-4\n[run]\ntime = 10\nsample_every = 1\n", "t");
    const RunReport rep = runScene(sc, smallPacking(), dir.string());
    EXPECT_TRUE(rep.sampled);
    fs::remove_all(dir);
}

TEST(ShearRun, TheSkinChangesNoBitOfARun) {
    // The cell engine's skin decides how many pairs its list holds and when it is rebuilt; the
    // memory order (sorted every 1000 steps) and so the summation order do not follow it. Over
    // 2,600 steps, three sorts, sampled and dumped, every output is the same bytes at any skin.
    std::string outputs[3];
    int k = 0;
    long builds[3] = {};
    for (const char* skin : {"0.3", "0.02", "1.1"}) {
        const fs::path dir = freshTestDirectory("shear_run") / skin;
        const Scene sc = parseScene(std::string("[packing]\nN0 = 150\nseed = 9\n[run]\n"
                                                "strain = 0.13\nsample_every = 7\n"
                                                "dump_every = 50\nskin = ") +
                                        skin + "\n",
                                    "t");
        const RunReport rep = runScene(sc, smallPacking(), dir.string());
        EXPECT_GT(rep.steps, 2000);
        for (const char* f : {"timeseries.csv", "final.data", "profiles.csv", "dump.lammpstrj"})
            outputs[k] += readFile(dir / f);
        std::ifstream js(dir / "summary.json");
        builds[k++] = nlohmann::json::parse(js)["performance"]["list_builds"].get<long>();
    }
    EXPECT_TRUE(outputs[0] == outputs[1]) << "skin 0.02 changed the outputs";
    EXPECT_TRUE(outputs[0] == outputs[2]) << "skin 1.1 changed the outputs";
    EXPECT_LT(builds[2], builds[0]); // the skins did change the lists
    EXPECT_LT(builds[0], builds[1]);
}

TEST(ShearRun, BothEnginesGiveTheSameTimeSeries) {
    std::string series[2];
    int k = 0;
    for (const char* engine : {"cells", "reference"}) {
        const fs::path dir = fs::temp_directory_path() / (std::string("granshear_eng_") + engine);
        const Scene sc = parseScene(std::string("[run]\nstrain = 0.01\nengine = \"") + engine +
                                        "\"\n[packing]\nN0 = 150\nseed = 9\n",
                                    "t");
        runScene(sc, smallPacking(), dir.string());
        std::ifstream in(dir / "timeseries.csv");
        std::stringstream b;
        b << in.rdbuf();
        series[k++] = b.str();
    }
    EXPECT_EQ(series[0].size(), series[1].size());
    // Printed to 10–12 digits: equal unless the trajectories part beyond round-off.
    EXPECT_EQ(series[0], series[1]);
}

} // namespace
} // namespace granshear::test
