/// `granshear check` judged on answers we know: a walled, damped packing evolved by velocity
/// Verlet and dumped as LAMMPS would dump it. granshear's own answers must agree; one force off
/// by 1e-6, full-step velocities without the half-step rebuild, or numbers written with %g must
/// not.

#include "Support.hpp"
#include "check/CheckInput.hpp"
#include "integrate/VelocityVerlet.hpp"
#include "registry/EngineRegistry.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <unistd.h>

using namespace granshear;

namespace {

/// A file of this test's own: ctest runs the tests of this binary in parallel processes.
std::string tempPath(const std::string& name) {
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    return (std::filesystem::temp_directory_path() /
            ("granshear_check_" + test + "_" + std::to_string(::getpid()) + "_" + name))
        .string();
}

/// A LAMMPS custom dump frame of `s` with forces `r` (boundary disks' forces zeroed, as
/// fix setforce leaves them), numbers written with `fmt`. The file's ids are shuffled.
std::string dumpFrame(const State& s, const Result& r, long step, double h, const char* fmt) {
    char b[512];
    const bool walled = !s.box.periodicY;
    std::string o = "ITEM: TIMESTEP\n" + std::to_string(step) + "\nITEM: NUMBER OF ATOMS\n" +
                    std::to_string(s.size()) + "\nITEM: BOX BOUNDS pp " + (walled ? "ff" : "pp") +
                    " pp\n";
    std::snprintf(b, sizeof b, "0 %.17g\n%.17g %.17g\n-0.5 0.5\n", s.box.Lx, walled ? -h : 0.0,
                  s.box.Ly + (walled ? h : 0.0));
    o += b;
    o += "ITEM: ATOMS id type x y radius vx vy fx fy\n";
    const std::string line = std::string("%lld %d ") + fmt + " " + fmt + " " + fmt + " " + fmt +
                             " " + fmt + " " + fmt + " " + fmt + "\n";
    for (std::size_t k = 0; k < s.size(); ++k) {
        const std::size_t i = (k * 7) % s.size(); // another order than the state's
        const bool bulk = s.role[i] == Role::Bulk;
        const int type = bulk ? 1 : s.role[i] == Role::Bottom ? 3 : 5;
        std::snprintf(b, sizeof b, line.c_str(), static_cast<long long>(s.id[i]), type, s.x[i],
                      s.y[i], 0.5 * s.diameter[i], s.vx[i], s.vy[i], bulk ? r.fx[i] : 0.0,
                      bulk ? r.fy[i] : 0.0);
        o += b;
    }
    return o;
}

struct DumpedRun {
    std::string dump, values;
    double dt = 0.05;
};

/// Three frames (steps 0, 20, 40) of a sheared walled packing of equal disks (radius 0.5 in
/// the dump), with the wall forces and the bulk virial in a fix ave/time-style table.
DumpedRun shearedRun(const char* fmt = "%.17g") {
    State s = test::randomState(80, 0.9, true, 1.0, 11, 0.05, 0.02);
    for (double& d : s.diameter) d = 1.0;
    auto engine = makeEngine("cells");
    engine->prepare(s, Interaction{});
    DumpedRun run;
    VelocityVerlet vv(*engine, run.dt, TopDrive{TopDrive::Mode::Velocity, 0.02, 0.0});
    vv.start(s, Request::all());
    std::string dump, table = "# Time-averaged data for fix walls\n# TimeStep f_top c_sxy\n";
    for (long step = 0; step <= 40; ++step) {
        if (step > 0) vv.step(s, Request::all());
        if (step % 20) continue;
        dump += dumpFrame(s, vv.result(), step, 1.2, fmt);
        char b[128];
        std::snprintf(b, sizeof b, "%ld %.17g %.17g\n", step, vv.result().topForceX,
                      -vv.result().virialBulk.xy);
        table += b;
    }
    run.dump = tempPath("run.dump");
    run.values = tempPath("values.txt");
    std::ofstream(run.dump) << dump;
    std::ofstream(run.values) << table;
    return run;
}

CheckVerdict judge(const CheckInputSpec& spec) {
    const CheckInputs in = loadCheckInputs(spec);
    CheckSettings settings;
    settings.diameters = {1.0}; // shearedRun's disks
    return runCheck(in.frames, settings);
}

const QuantityVerdict& find(const CheckVerdict& v, const std::string& q, const std::string& e) {
    for (const QuantityVerdict& x : v.quantities)
        if (x.quantity == q && x.engine == e) return x;
    throw std::runtime_error("no verdict for " + q + " on " + e);
}

} // namespace

TEST(Check, AgreesWithItsOwnVelocityVerletDumpAfterTheHalfStepRebuild) {
    const DumpedRun run = shearedRun();
    CheckInputSpec spec;
    spec.state = run.dump;
    spec.values = run.values;
    spec.valueMap = {"top_force_x=f_top", "bulk_virial_xy=-c_sxy"};
    spec.halfStepDt = run.dt;
    const CheckVerdict v = judge(spec);
    EXPECT_TRUE(v.agree()) << v.table();
    EXPECT_EQ(v.frames, 3u);
    EXPECT_EQ(v.engines, (std::vector<std::string>{"cells", "reference"}));
    // The bulk forces of 3 frames, both components; the boundary disks are not compared.
    long bulk = 0;
    for (const CheckFrame& f : loadCheckInputs(spec).frames)
        for (Role r : f.state.role) bulk += r == Role::Bulk;
    EXPECT_EQ(find(v, "force", "cells").compared, 2 * bulk);
    EXPECT_EQ(find(v, "top_force_x", "reference").compared, 3);
    const auto j = v.json();
    EXPECT_EQ(j["verdict"], "agree");
    EXPECT_NE(v.junit().find("failures=\"0\""), std::string::npos);
}

TEST(Check, ADiskWiderThanTheBoxIsRefusedNamingTheFileLineAtomAndRadius) {
    // A radius of 1e6 failed as "engine 'cells': box.Lx = ... is too small", naming no file,
    // line or atom.
    const DumpedRun run = shearedRun();
    std::ifstream in(run.dump);
    std::string text, line;
    long lineNo = 0, hugeLine = 0;
    std::string id;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!hugeLine && lineNo > 9) { // the first frame's first atom: id type x y radius ...
            std::istringstream f(line);
            std::string type, x, y, radius, rest;
            f >> id >> type >> x >> y >> radius;
            std::getline(f, rest);
            line = id + " " + type + " " + x + " " + y + " 1e6" + rest;
            hugeLine = lineNo;
        }
        text += line + "\n";
    }
    std::ofstream(run.dump) << text;
    CheckInputSpec spec;
    spec.state = run.dump;
    try {
        loadCheckInputs(spec);
        ADD_FAILURE() << "a radius of 1e6 was accepted";
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(run.dump + ":" + std::to_string(hugeLine) + ":"), std::string::npos)
            << msg;
        EXPECT_NE(msg.find("atom id " + id +
                           ": radius 1e6: its diameter 2e6 is wider than the "
                           "box allows: at most L_x/2 = "),
                  std::string::npos)
            << msg;
    }
}

TEST(Check, FullStepVelocitiesAreNotWhatTheDampingSaw) {
    const DumpedRun run = shearedRun();
    CheckInputSpec spec;
    spec.state = run.dump;
    const CheckVerdict v = judge(spec); // no rebuild: frames 20 and 40 disagree
    EXPECT_FALSE(v.agree());
    EXPECT_GT(find(v, "force", "cells").worstStep, 0);
}

TEST(Check, OneForceOffByOneMillionthIsADisagreementNamingTheAtom) {
    const DumpedRun run = shearedRun();
    const CheckInputs clean = [&] {
        CheckInputSpec spec;
        spec.state = run.dump;
        spec.halfStepDt = run.dt;
        return loadCheckInputs(spec);
    }();
    std::vector<CheckFrame> frames = clean.frames;
    CheckFrame& f = frames[1];
    std::size_t i = 0;
    while (f.state.role[i] != Role::Bulk) ++i;
    f.fx[i] += 1e-6;
    CheckSettings settings;
    settings.diameters = {1.0};
    const CheckVerdict v = runCheck(frames, settings);
    EXPECT_FALSE(v.agree());
    for (const char* engine : {"cells", "reference"}) {
        const QuantityVerdict& q = find(v, "force", engine);
        EXPECT_FALSE(q.ok());
        EXPECT_EQ(q.worstId, f.state.id[i]);
        EXPECT_EQ(q.worstStep, 20);
        EXPECT_NEAR(q.maxAbs, 1e-6, 1e-9);
    }
    EXPECT_NE(v.table().find("atom id " + std::to_string(f.state.id[i])), std::string::npos);
    EXPECT_NE(v.junit().find("<failure"), std::string::npos);
    EXPECT_EQ(v.json()["verdict"], "disagree");
    // A looser stated tolerance accepts it.
    CheckSettings loose = settings;
    loose.factor["force"] = 1e-2;
    const CheckVerdict lv = runCheck(frames, loose);
    EXPECT_TRUE(find(lv, "force", "cells").ok() && find(lv, "force", "reference").ok());
}

TEST(Check, NumbersWrittenWithPercentGAreNotJudgedAtRoundOffTolerances) {
    const DumpedRun run = shearedRun("%g");
    CheckInputSpec spec;
    spec.state = run.dump;
    spec.halfStepDt = run.dt;
    CheckSettings settings;
    settings.diameters = {1.0};
    settings.printed.state = run.dump;
    const CheckVerdict v = runCheck(loadCheckInputs(spec).frames, settings);
    EXPECT_EQ(v.verdict(), "not_judged") << v.table();
    EXPECT_NE(v.notJudgedReason().find("too few digits"), std::string::npos) << v.notJudgedReason();
    EXPECT_NE(v.notJudgedReason().find("dump_modify ID format float %.17g"), std::string::npos);
    EXPECT_GT(find(v, "force", "cells").rounding, 1.0);
}

TEST(Check, RefusesInputsItCannotJudge) {
    const DumpedRun run = shearedRun();
    CheckInputSpec spec;
    spec.state = run.dump;
    spec.values = run.values;
    spec.valueMap = {"top_force_x=f_nope"};
    EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument);
    spec.valueMap = {"stress=f_top"};
    EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument);
    spec.valueMap = {};
    spec.values.clear();
    spec.roles = TypeRoles::fromAssignments({"bulk=1", "top=5"}); // type 3 has no role
    EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument);
    // A state with no answers: nothing to compare is not a pass.
    State s = test::randomState(20, 0.5, false, 1.0, 1);
    CheckFrame bare;
    bare.state = s;
    CheckSettings settings;
    settings.diameters = {1.0, 1.4};
    EXPECT_THROW(runCheck({bare}, settings), std::invalid_argument);
}

namespace {
std::string writeText(const std::string& name, const std::string& text) {
    const std::string path = tempPath(name);
    std::ofstream(path) << text;
    return path;
}
std::string readText(const std::string& path) {
    std::ifstream in(path);
    return {std::istreambuf_iterator<char>(in), {}};
}
} // namespace

TEST(Check, NothingComparedIsNeverAgreement) {
    // A frame of boundary disks only: their forces are the wall fixes', so nothing is compared.
    const std::string dump =
        writeText("allboundary.dump",
                  "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp ff pp\n"
                  "0 10\n-2 12\n-0.5 0.5\nITEM: ATOMS id type x y radius vx vy fx fy\n"
                  "1 3 1.5 -1.25 0.5 0 0 123.456789012345 0\n"
                  "2 5 4.5 11.25 0.5 0 0 123.456789012345 0\n");
    CheckInputSpec spec;
    spec.state = dump;
    const CheckInputs in = loadCheckInputs(spec);
    EXPECT_THROW(runCheck(in.frames, CheckSettings{}), std::invalid_argument);
    QuantityVerdict q;
    EXPECT_FALSE(q.ok()); // compared 0
}

TEST(Check, OneFastDiskDoesNotLoosenEveryOtherDisksTolerance) {
    const DumpedRun run = shearedRun();
    CheckInputSpec spec;
    spec.state = run.dump;
    CheckInputs in = loadCheckInputs(spec);
    CheckFrame f = in.frames[0];
    std::size_t fast = 0;
    while (f.state.role[fast] != Role::Bulk) ++fast;
    f.state.vx[fast] = 1e6;
    auto engine = makeEngine("cells");
    engine->prepare(f.state, Interaction{});
    Result r;
    engine->evaluate(f.state, Request::all(), r);
    f.fx = r.fx, f.fy = r.fy;
    for (std::size_t i = 0; i < f.state.size(); ++i)
        if (i != fast) f.fx[i] += 1e-6; // every other disk wrong
    EXPECT_FALSE(runCheck({f}, CheckSettings{}).agree());
    EXPECT_EQ(runCheck({f}, CheckSettings{}).verdict(), "disagree");
}

TEST(Check, ValuesRowsMatchFramesExactly) {
    const DumpedRun run = shearedRun();
    const std::string good = readText(run.values);
    CheckInputSpec spec;
    spec.state = run.dump;
    spec.halfStepDt = run.dt;
    spec.valueMap = {"top_force_x=f_top"};
    const auto refused = [&](const std::string& name, const std::string& text) {
        spec.values = writeText(name, text);
        EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument) << name;
    };
    refused("dup.txt", good + "20 5 5\n"); // a second row for step 20
    refused("frac.txt", good.substr(0, good.rfind("40 ")) + "40.5 1 1\n"); // not an integer
    refused("missing.txt", good.substr(0, good.rfind("40 ")));             // step 40 has no row
    refused("extra.txt", good + "60 1 1\n");                               // no frame at step 60
    spec.values = run.values;
    EXPECT_NO_THROW(loadCheckInputs(spec));
}

TEST(Check, DumpsAreReadStrictly) {
    const DumpedRun run = shearedRun();
    const std::string good = readText(run.dump);
    CheckInputSpec spec;
    const auto refused = [&](const std::string& name, const std::string& from,
                             const std::string& to) {
        std::string text = good;
        const auto k = text.find(from);
        ASSERT_NE(k, std::string::npos) << from;
        spec.state = writeText(name, text.replace(k, from.size(), to));
        EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument) << name;
    };
    refused("flags.dump", "BOX BOUNDS pp ff pp", "BOX BOUNDS zz qq rr");
    refused("xfixed.dump", "BOX BOUNDS pp ff pp", "BOX BOUNDS ff ff pp");
    refused("count.dump", "NUMBER OF ATOMS\n", "NUMBER OF ATOMS\n1");
    refused("columns.dump", "radius vx vy fx fy", "radius vx vy fx fy extra");
    refused("nan.dump", " 0.5 ", " nan ");
    // Ids keep all 64 bits: 2^53 + 1 and 2^53 are two atoms.
    std::string text = good;
    const auto first = text.find("ITEM: ATOMS");
    const auto line = text.find('\n', first) + 1;
    const auto sp = text.find(' ', line);
    text.replace(line, sp - line, "9007199254740993");
    spec.state = writeText("bigid.dump", text);
    const CheckInputs in = loadCheckInputs(spec);
    EXPECT_EQ(in.frames[0].state.id.back(), 9007199254740993);
}

namespace {
/// The dump with `from` replaced by `to` on every line that holds it.
std::string replacedEverywhere(std::string text, const std::string& from, const std::string& to) {
    for (std::size_t k = text.find(from); k != std::string::npos;
         k = text.find(from, k + to.size()))
        text.replace(k, from.size(), to);
    return text;
}
/// A dump of `s` with granshear's own forces (a correct code's answer), numbers printed with fmt.
struct OwnDump {
    std::string path;
    Result result;
};
OwnDump ownForcesDump(const std::string& name, const State& s, const char* fmt) {
    auto engine = makeEngine("cells");
    OwnDump d;
    d.result = test::evaluateAll(*engine, s);
    d.path = writeText(name, dumpFrame(s, d.result, 0, 0.0, fmt));
    return d;
}
CheckSettings unitDisks() {
    CheckSettings s;
    s.diameters = {1.0};
    return s;
}
} // namespace

TEST(Check, ADumpsWrongMassesAreADisagreementOnMassNeverAdopted) {
    // LAMMPS `set type * density 1.0`: a radius-0.5 disk weighs (4π/3)/8 = 0.5236, not 1.
    const DumpedRun run = shearedRun();
    std::string text =
        replacedEverywhere(readText(run.dump), "radius vx vy fx fy", "radius vx vy fx fy mass");
    std::string out;
    bool atoms = false;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) {
        if (l.rfind("ITEM:", 0) == 0)
            atoms = l.rfind("ITEM: ATOMS", 0) == 0;
        else if (atoms)
            l += " 0.52359877559829882";
        out += l + "\n";
    }
    CheckInputSpec spec;
    spec.state = writeText("mass.dump", out);
    spec.halfStepDt = run.dt;
    const CheckInputs inputs = loadCheckInputs(spec);
    EXPECT_EQ(inputs.frames[0].state.mass[0], 1.0); // the scene's, not the dump's
    const CheckVerdict v = runCheck(inputs.frames, unitDisks());
    EXPECT_EQ(v.verdict(), "disagree") << v.table();
    const QuantityVerdict& m = find(v, "mass", "input");
    EXPECT_FALSE(m.ok());
    EXPECT_EQ(m.otherValue, 0.52359877559829882);
    EXPECT_NE(v.table().find("mass: atom id"), std::string::npos) << v.table();
    EXPECT_NE(v.table().find("(type "), std::string::npos) << v.table();
    EXPECT_TRUE(find(v, "force", "cells").ok()); // only the mass is wrong
}

TEST(Check, DiametersMustBeTheScenes) {
    const DumpedRun run = shearedRun();
    CheckInputSpec spec;
    spec.state = run.dump;
    spec.halfStepDt = run.dt;
    CheckSettings settings; // the scene's 1 and 1.4: the dump's 1 is one of them
    EXPECT_TRUE(find(runCheck(loadCheckInputs(spec).frames, settings), "diameter", "input").ok());
    settings.diameters = {1.1, 1.4};
    const CheckVerdict v = runCheck(loadCheckInputs(spec).frames, settings);
    EXPECT_EQ(v.verdict(), "disagree");
    EXPECT_FALSE(find(v, "diameter", "input").ok());
}

TEST(Check, WallsGivenOneTypeAreRefusedOrTakenByHeight) {
    const DumpedRun run = shearedRun();
    // Every top disk (type 5) written as type 3, the bottom's type.
    std::string text = readText(run.dump), out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) {
        const auto sp = l.find(' ');
        if (sp != std::string::npos && l.compare(sp, 3, " 5 ") == 0) l.replace(sp, 3, " 3 ");
        out += l + "\n";
    }
    CheckInputSpec spec;
    spec.state = writeText("merged.dump", out);
    spec.halfStepDt = run.dt;
    try {
        loadCheckInputs(spec);
        ADD_FAILURE() << "merged walls were read";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("one type for both walls"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("--roles-by-y"), std::string::npos);
    }
    spec.rolesByY = true;
    const CheckVerdict v = runCheck(loadCheckInputs(spec).frames, unitDisks());
    EXPECT_EQ(v.verdict(), "agree") << v.table();
}

TEST(Check, SwappedRolesAreRefusedByTheirHeights) {
    const DumpedRun run = shearedRun();
    CheckInputSpec spec;
    spec.state = run.dump;
    spec.roles = TypeRoles::fromAssignments({"bulk=1", "bottom=5", "top=3"});
    try {
        loadCheckInputs(spec);
        ADD_FAILURE() << "swapped roles were read";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("swapped"), std::string::npos) << e.what();
    }
    spec.roles = TypeRoles::fromAssignments({"bulk=1,3", "top=5"}); // no bottom wall
    EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument);
}

TEST(Check, AWallForceWithoutThatWallsDisksIsNotCompared) {
    State s = test::randomState(40, 0.9, false, 1.0, 5);
    auto engine = makeEngine("cells");
    const Result r = test::evaluateAll(*engine, s);
    CheckFrame f;
    f.state = s;
    f.fx = r.fx;
    f.fy = r.fy;
    f.values["top_force_x"] = 0.0; // a periodic frame has no top disks
    f.values["virial_xy"] = r.virialAll.xy;
    const CheckVerdict v = runCheck({f}, CheckSettings{});
    ASSERT_EQ(v.notCompared.size(), 1u);
    EXPECT_EQ(v.notCompared[0].first, "top_force_x");
    for (const QuantityVerdict& q : v.quantities) EXPECT_NE(q.quantity, "top_force_x");
    EXPECT_EQ(v.verdict(), "agree") << v.table();
    EXPECT_NE(v.table().find("top_force_x: not compared (no top disks"), std::string::npos);
    EXPECT_EQ(v.json()["not_compared"][0]["quantity"], "top_force_x");
}

TEST(Check, PrecisionFollowsTheTolerance) {
    // A compressed frame dumped with %.8g: positions below 4 keep 8 digits (|δx| ≤ 5e-8), which
    // the force tolerance 1e-5 F allows and the round-off tolerance 1e-10 F does not.
    State s = test::randomState(16, 1.3, false, 1.0, 3, 0.01);
    auto engine = makeEngine("cells");
    const Result r = test::evaluateAll(*engine, s);
    auto judged = [&](const Result& answer, double tol) {
        CheckInputSpec spec;
        spec.state = writeText("p8.dump", dumpFrame(s, answer, 0, 0.0, "%.8g"));
        CheckSettings settings;
        settings.printed.state = spec.state;
        if (tol > 0.0) settings.factor["force"] = tol;
        return runCheck(loadCheckInputs(spec).frames, settings);
    };
    const CheckVerdict strict = judged(r, 0.0);
    EXPECT_EQ(strict.verdict(), "not_judged") << strict.table();
    EXPECT_NE(strict.notJudgedReason().find("positions of"), std::string::npos)
        << strict.notJudgedReason();
    const CheckVerdict loose = judged(r, 1e-5);
    EXPECT_EQ(loose.verdict(), "agree") << loose.table();
    // A code with the geometric-mean k of small-large pairs is still caught at that tolerance.
    Result wrong = r;
    ModelFrame mf;
    const auto pairs = framePairs(s, 0.0);
    mf.state = &s;
    mf.pairs = &pairs;
    const Result d = modelChange(WrongModel::KGeometric, mf);
    for (std::size_t i = 0; i < s.size(); ++i) wrong.fx[i] += d.fx[i], wrong.fy[i] += d.fy[i];
    const CheckVerdict caught = judged(wrong, 1e-5);
    EXPECT_EQ(caught.verdict(), "disagree") << caught.table();
}

// Regressions of a hostile-input pass over the gate (issue 22).

TEST(Check, DiametersOffByLessThanAMillionthAreJudgedAndNotEvaluated) {
    // A code whose disks are 9e-7 too large must not agree with itself: granshear evaluates the
    // scene's diameters.
    State s = test::randomState(40, 1.0, false, 1.0, 8, 0.02);
    for (double& d : s.diameter) d *= 1.0 + 9e-7;
    CheckInputSpec spec;
    spec.state = ownForcesDump("bigger.dump", s, "%.17g").path;
    const CheckVerdict v = runCheck(loadCheckInputs(spec).frames, CheckSettings{});
    EXPECT_EQ(v.verdict(), "disagree") << v.table();
    EXPECT_FALSE(find(v, "diameter", "input").ok());
    EXPECT_FALSE(find(v, "force", "cells").ok());
}

TEST(Check, AFixedPointTableIsCreditedOnlyWithItsDecimals) {
    // "%.12f" keeps 4 digits of 4.8945e-9: its rounding, 5e-13, is not 13 digits' 5e-22.
    State s = test::randomState(30, 0.9, false, 1.0, 2, 0.0);
    const OwnDump dump = ownForcesDump("fixed.dump", s, "%.17g");
    char row[128];
    std::snprintf(row, sizeof row, "virial_xx,energy\n%.12f,%.12f\n", dump.result.virialAll.xx,
                  4.8945e-9);
    const std::string path = writeText("fixed.csv", row);
    CheckInputSpec spec;
    spec.state = dump.path;
    spec.values = path;
    CheckSettings settings;
    settings.printed.values = path;
    const CheckVerdict v = runCheck(loadCheckInputs(spec).frames, settings);
    const QuantityVerdict& e = find(v, "energy", "cells");
    EXPECT_GE(e.rounding * e.tolerance, 5e-13) << v.table(); // the value's own, and positions'
    EXPECT_LT(e.rounding * e.tolerance, 1e-12) << v.table();
}

TEST(Check, ScaledCoordinatesCarryTheirRebuildsRounding) {
    const DumpedRun run = shearedRun();
    // Every x y rewritten as xs ys = (x − lo)/L at 17 digits.
    std::string text = readText(run.dump), out;
    std::istringstream in(text);
    double lo[2] = {0, 0}, L[2] = {1, 1};
    int boxLine = -1;
    bool atoms = false;
    for (std::string l; std::getline(in, l);) {
        if (l.rfind("ITEM: BOX", 0) == 0)
            boxLine = 0;
        else if (boxLine >= 0 && boxLine < 2) {
            std::istringstream b(l);
            double a, c;
            b >> a >> c;
            lo[boxLine] = a, L[boxLine] = c - a;
            ++boxLine;
        }
        if (l.rfind("ITEM:", 0) == 0) {
            atoms = l.rfind("ITEM: ATOMS", 0) == 0;
            if (atoms) l = replacedEverywhere(l, " x y ", " xs ys ");
        } else if (atoms) {
            std::istringstream a(l);
            std::string id, type;
            double x, y;
            a >> id >> type >> x >> y;
            std::string rest;
            std::getline(a, rest);
            char b[128];
            std::snprintf(b, sizeof b, "%s %s %.17g %.17g", id.c_str(), type.c_str(),
                          (x - lo[0]) / L[0], (y - lo[1]) / L[1]);
            l = b + rest;
        }
        out += l + "\n";
    }
    CheckInputSpec spec;
    spec.state = writeText("scaled.dump", out);
    spec.halfStepDt = run.dt;
    CheckSettings settings = unitDisks();
    settings.factor["force"] = 1e-12;
    EXPECT_NE(runCheck(loadCheckInputs(spec).frames, settings).verdict(), "disagree");
}

TEST(Check, APairCloserThanItsPrintedPositionsIsNotJudged) {
    State s;
    s.box = Box{5.0, 5.0, true};
    s.addDisk(1.2345678901234567, 2.0, 1.0);
    s.addDisk(1.2345678901234567 + 5e-13, 2.0 + 3e-13, 1.0);
    s.addDisk(3.0, 2.5, 1.4);
    s.addDisk(3.9, 2.5, 1.4);
    CheckInputSpec spec;
    spec.state = ownForcesDump("close.dump", s, "%.15g").path;
    const CheckVerdict v = runCheck(loadCheckInputs(spec).frames, CheckSettings{});
    EXPECT_EQ(v.verdict(), "not_judged") << v.table();
}

TEST(Check, ARoleOfTypesFromBothWallsIsRefused) {
    const DumpedRun run = shearedRun();
    CheckInputSpec spec;
    spec.state = run.dump;
    spec.roles = TypeRoles::fromAssignments({"bulk=1", "top=5,3"}); // 3 is the bottom wall
    EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument);
    spec.roles = TypeRoles::fromAssignments({"bulk=1,2", "bottom=3,4", "top=5,6"});
    EXPECT_NO_THROW(loadCheckInputs(spec));
}

TEST(Check, WalledAndPeriodicFramesAreNotMixed) {
    const DumpedRun run = shearedRun();
    State p = test::randomState(20, 0.8, false, 1.0, 4);
    auto engine = makeEngine("cells");
    const std::string text =
        readText(run.dump) + dumpFrame(p, test::evaluateAll(*engine, p), 60, 0.0, "%.17g");
    CheckInputSpec spec;
    spec.state = writeText("mixed.dump", text);
    EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument);
}

TEST(Check, AMultiFrameForcesCsvIsMatchedToTheDumpsFramesByStep) {
    const DumpedRun run = shearedRun();
    // The dump without its fx fy columns, and those forces as step,id,fx,fy rows.
    std::string text = readText(run.dump), dump, csv = "step,id,fx,fy\n", step;
    std::istringstream in(text);
    bool atoms = false, stepNext = false;
    for (std::string l; std::getline(in, l);) {
        if (stepNext) step = l, stepNext = false;
        if (l.rfind("ITEM:", 0) == 0) {
            stepNext = l == "ITEM: TIMESTEP";
            atoms = l.rfind("ITEM: ATOMS", 0) == 0;
            if (atoms) l = "ITEM: ATOMS id type x y radius vx vy";
        } else if (atoms) {
            std::istringstream a(l);
            std::vector<std::string> w{std::istream_iterator<std::string>(a), {}};
            csv += step + "," + w[0] + "," + w[7] + "," + w[8] + "\n";
            l.clear();
            for (std::size_t k = 0; k < 7; ++k) l += (k ? " " : "") + w[k];
        }
        dump += l + "\n";
    }
    CheckInputSpec spec;
    spec.state = writeText("noforces.dump", dump);
    spec.forces = writeText("frames.csv", csv);
    spec.halfStepDt = run.dt;
    const CheckVerdict v = runCheck(loadCheckInputs(spec).frames, unitDisks());
    EXPECT_EQ(v.verdict(), "agree") << v.table();
    EXPECT_EQ(v.frames, 3u);
    // Without the step column, with a step of no frame, or beside the dump's own fx fy: refused.
    std::string noStep = replacedEverywhere(csv, "step,id,fx,fy", "id,fx,fy");
    spec.forces = writeText("nostep.csv", noStep);
    EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument);
    spec.forces = writeText("extra.csv", csv + "60,1,0,0\n");
    EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument);
    spec.state = run.dump;
    spec.forces = writeText("twice.csv", csv);
    EXPECT_THROW(loadCheckInputs(spec), std::invalid_argument);
}
