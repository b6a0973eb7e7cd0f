// Both engines against the golden reference data of tests/golden/ (made by
// tests/golden/regenerate.py from LAMMPS and from the analytic law; no LAMMPS needed here): the
// forces, virials, wall forces, energy and contacts of seven named states — dilute random,
// quenched φ = 0.85, compressed φ = 1.1, walled, a coincident pair, pairs 1e-12 from contact,
// granshear test-state's discriminating state —
// a 100-step damped trajectory and 200 steps of shear at constant velocity and at constant
// force, each compared at the tolerance its own file states. The directory is enumerated: every
// state file in it is checked on every engine, and a file no test reads fails.

#include "Support.hpp"

#include "integrate/VelocityVerlet.hpp"
#include "io/DataFile.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

namespace granshear::test {
namespace {

using nlohmann::json;

const std::string kDir = GRANSHEAR_GOLDEN_DIR;

json load(const std::string& file) {
    std::ifstream in(kDir + "/" + file);
    if (!in) throw std::runtime_error(kDir + "/" + file + ": cannot read the golden file");
    return json::parse(in);
}

/// Every *.json of the golden directory, sorted (empty when it cannot be read: then
/// GoldenFiles.EveryFileIsReadByATest fails).
std::vector<std::string> goldenFiles(const std::string& extension = ".json") {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(kDir, ec))
        if (e.path().extension() == extension) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

/// A state file: one evaluation of a granshear data file against per-disk forces, virials,
/// energy and contacts (and wall forces when walled). Each is checked by Golden/State, whatever
/// its name, as it appears in the directory.
bool isStateFile(const json& g) {
    return g.contains("state") && g.contains("forces");
}

/// The golden files that are no states, each read by the test named here.
const std::map<std::string, std::string> kRunFiles = {
    {"trajectory.json", "DampedTrajectory"},
    {"shear_velocity.json", "ConstantVelocityShear"},
    {"shear_force.json", "ConstantForceShear"},
};

/// The state files of the directory, without ".json" (the names of their Golden/State cases).
std::vector<std::string> stateNames() {
    std::vector<std::string> names;
    for (const std::string& file : goldenFiles()) {
        std::ifstream in(kDir + "/" + file);
        const json g = json::parse(in, nullptr, false);
        if (!g.is_discarded() && isStateFile(g))
            names.push_back(file.substr(0, file.size() - std::string(".json").size()));
    }
    return names;
}

State stateOf(const json& g) {
    return readDataFile(kDir + "/" + g.at("data_file").get<std::string>());
}

Interaction interactionOf(const json& g) {
    return {g.at("interaction").at("epsilon").get<double>(),
            g.at("interaction").at("damping").get<double>()};
}

/// The file's stated absolute tolerance of quantity q.
double tolerance(const json& g, const std::string& q) {
    return g.at("tolerance").at(q).at("abs").get<double>();
}

/// granshear's own data files number the disks 1..N in order: atom id k is index k − 1.
std::size_t indexOfId(const json& id) {
    return id.get<std::size_t>() - 1;
}

/// Largest |ours − golden| of one quantity, where it occurred, and the verdict against the
/// file's tolerance (printed, so that a passing run also shows the margins).
struct Worst {
    Worst(std::string f, std::string q) : file(std::move(f)), quantity(std::move(q)) {}
    std::string file, quantity;
    double diff = 0.0;
    std::string where = "-";
    void see(double ours, double golden, const std::string& at) {
        const double d = std::abs(ours - golden);
        if (!(d <= diff)) { // also catches NaN
            diff = d;
            where = at;
        }
    }
    void check(const json& g) const {
        const double tol = tolerance(g, quantity);
        std::printf("golden: %-20s %-20s max |diff| %.3g (tolerance %.1g) at %s\n", file.c_str(),
                    quantity.c_str(), diff, tol, where.c_str());
        EXPECT_LE(diff, tol) << file << ": " << quantity << " differs from the golden value by "
                             << diff << " at " << where << " ("
                             << g.at("tolerance").at(quantity).at("meaning").get<std::string>()
                             << "; source: " << g.at(quantity).value("source", "?") << ")";
    }
};

void compareTensor(const std::string& file, const json& g, const std::string& q, const Tensor2& w) {
    Worst worst{file, q};
    const json& t = g.at(q);
    worst.see(w.xx, t.at("xx").get<double>(), "xx");
    worst.see(w.xy, t.at("xy").get<double>(), "xy");
    worst.see(w.yx, t.at("yx").get<double>(), "yx");
    worst.see(w.yy, t.at("yy").get<double>(), "yy");
    worst.check(g);
}

/// One evaluation of a named state against every quantity its file holds.
void checkState(Engine& e, const std::string& name) {
    const std::string file = name + ".json";
    SCOPED_TRACE(file);
    const json g = load(file);
    const State s = stateOf(g);
    const Result r = evaluateAll(e, s, interactionOf(g));

    const json& f = g.at("forces");
    ASSERT_EQ(f.at("id").size(), s.size());
    Worst forces{file, "forces"};
    for (std::size_t k = 0; k < s.size(); ++k) {
        const std::size_t i = indexOfId(f.at("id")[k]);
        ASSERT_LT(i, s.size());
        const std::string at = "id " + std::to_string(i + 1);
        forces.see(r.fx[i], f.at("fx")[k].get<double>(), at + " x");
        forces.see(r.fy[i], f.at("fy")[k].get<double>(), at + " y");
    }
    forces.check(g);

    compareTensor(file, g, "virial_all", r.virialAll);
    compareTensor(file, g, "virial_bulk", r.virialBulk);

    Worst energy{file, "potential_energy"};
    energy.see(r.potentialEnergy, g.at("potential_energy").at("value").get<double>(), "sum");
    energy.check(g);

    const json& c = g.at("contacts");
    EXPECT_EQ(r.contactPairs, c.at("pairs").get<long>()) << file << ": contact pairs";
    ASSERT_EQ(c.at("per_disk").size(), s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
        EXPECT_EQ(r.contacts[i], c.at("per_disk")[i].get<int>())
            << file << ": contacts of id " << i + 1;

    if (g.contains("wall_forces")) {
        const json& w = g.at("wall_forces");
        Worst walls{file, "wall_forces"};
        walls.see(r.topForceX, w.at("top_x").get<double>(), "top x");
        walls.see(r.topForceY, w.at("top_y").get<double>(), "top y");
        walls.see(r.bottomForceX, w.at("bottom_x").get<double>(), "bottom x");
        walls.see(r.bottomForceY, w.at("bottom_y").get<double>(), "bottom y");
        walls.check(g);
    }
}

template <typename Kind>
class Golden : public ::testing::Test {
protected:
    std::unique_ptr<Engine> engine = Kind::make();
};
TYPED_TEST_SUITE(Golden, EngineKinds, EngineKindNames);

// Each state file of the directory on each engine (its "description" says what it holds: e.g.
// dilute_random, a random placement at φ = 0.3, no quench; coincident, two disks at r = 0, zero
// force, energy ε/2 and one contact; near_contact, one pair 1e-12 inside contact and one 1e-12
// outside; test_state, granshear test-state's discriminating walled state).
class GoldenState : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

std::unique_ptr<Engine> makeKind(const std::string& kind) {
    if (kind == EngineKindNames::GetName<ReferenceKind>(0)) return ReferenceKind::make();
    if (kind == EngineKindNames::GetName<CellsKind>(0)) return CellsKind::make();
    if (kind == EngineKindNames::GetName<CellsBlockedKind>(0)) return CellsBlockedKind::make();
    throw std::invalid_argument("no engine kind " + kind);
}

TEST_P(GoldenState, MatchesEveryQuantity) {
    const auto& [kind, name] = GetParam();
    checkState(*makeKind(kind), name);
}
INSTANTIATE_TEST_SUITE_P(
    Golden, GoldenState,
    ::testing::Combine(::testing::Values(EngineKindNames::GetName<ReferenceKind>(0),
                                         EngineKindNames::GetName<CellsKind>(0),
                                         EngineKindNames::GetName<CellsBlockedKind>(0)),
                       ::testing::ValuesIn(stateNames())),
    [](const auto& p) { return std::get<0>(p.param) + "_" + std::get<1>(p.param); });

// The quenched packing with random velocities, damped, run by velocity Verlet as LAMMPS's fix nve:
// positions (nearest image) and velocities every 10 steps.
TYPED_TEST(Golden, DampedTrajectory) {
    const std::string file = "trajectory.json";
    const json g = load(file);
    State s = stateOf(g);
    Engine& e = *this->engine;
    e.prepare(s, interactionOf(g));
    VelocityVerlet vv(e, g.at("dt").get<double>());
    vv.start(s);
    const json& fr = g.at("frames");
    const json& steps = fr.at("step");
    ASSERT_EQ(fr.at("id").size(), s.size());
    const double Lx = s.box.Lx, Ly = s.box.Ly;
    Worst worst{file, "frames"};
    std::size_t next = 0;
    for (long k = 0; next < steps.size(); ++k) {
        if (k > 0) vv.step(s);
        if (k != steps[next].get<long>()) continue;
        for (std::size_t n = 0; n < s.size(); ++n) {
            const std::size_t i = indexOfId(fr.at("id")[n]);
            const std::string at = "step " + std::to_string(k) + " id " + std::to_string(i + 1);
            const double dx = s.x[i] - fr.at("x")[next][n].get<double>();
            const double dy = s.y[i] - fr.at("y")[next][n].get<double>();
            worst.see(dx - Lx * std::round(dx / Lx), 0.0, at + " x");
            worst.see(dy - Ly * std::round(dy / Ly), 0.0, at + " y");
            worst.see(s.vx[i], fr.at("vx")[next][n].get<double>(), at + " vx");
            worst.see(s.vy[i], fr.at("vy")[next][n].get<double>(), at + " vy");
        }
        ++next;
    }
    worst.check(g);
}

/// Runs a shear file's steps from its walled state, calling sample(step, state, result) at step 0
/// (after start) and after every step.
template <typename Sample>
void runShear(Engine& e, const json& g, const TopDrive& drive, Sample sample) {
    State s = stateOf(g);
    ASSERT_FALSE(s.box.periodicY);
    ASSERT_EQ(s.box.Lx, g.at("Lx").get<double>());
    ASSERT_EQ(s.box.Ly, g.at("Ly").get<double>());
    e.prepare(s, interactionOf(g));
    VelocityVerlet vv(e, g.at("dt").get<double>(), drive);
    const Request req{.bulkVirial = true};
    vv.start(s, req);
    const json& steps = g.at("step");
    ASSERT_EQ(steps.size(), g.at("steps").get<std::size_t>() + 1);
    for (std::size_t n = 0; n < steps.size(); ++n) {
        ASSERT_EQ(steps[n].get<long>(), static_cast<long>(n));
        if (n > 0) vv.step(s, req);
        sample(n, s, vv.result());
    }
}

// Constant-velocity shear of the walled packing: both wall stresses and the bulk pair virial
// every step for 200 steps.
TYPED_TEST(Golden, ConstantVelocityShear) {
    const std::string file = "shear_velocity.json";
    const json g = load(file);
    const double Lx = g.at("Lx").get<double>();
    Worst top{file, "top_wall_stress"}, bottom{file, "bottom_wall_stress"},
        virial{file, "bulk_pair_virial_xy"};
    const TopDrive drive{TopDrive::Mode::Velocity, g.at("u").get<double>(), 0.0};
    runShear(*this->engine, g, drive, [&](std::size_t n, const State&, const Result& r) {
        const std::string at = "step " + std::to_string(n);
        top.see(-r.topForceX / Lx, g.at("top_wall_stress").at("values")[n].get<double>(), at);
        bottom.see(r.bottomForceX / Lx, g.at("bottom_wall_stress").at("values")[n].get<double>(),
                   at);
        virial.see(r.virialBulk.xy, g.at("bulk_pair_virial_xy").at("values")[n].get<double>(), at);
    });
    top.check(g);
    bottom.check(g);
    virial.check(g);
}

// Constant-force shear from rest (F0 = Σ L_x on the top boundary): the top's mean unwrapped x and
// its velocity every step for 200 steps.
TYPED_TEST(Golden, ConstantForceShear) {
    const std::string file = "shear_force.json";
    const json g = load(file);
    Worst x{file, "top_x"}, vx{file, "top_vx"};
    const TopDrive drive{TopDrive::Mode::Force, 0.0, g.at("F0").get<double>()};
    runShear(*this->engine, g, drive, [&](std::size_t n, const State& s, const Result&) {
        double sx = 0.0, sv = 0.0;
        long nTop = 0;
        for (std::size_t i = 0; i < s.size(); ++i)
            if (s.role[i] == Role::Top) {
                sx += s.unwrappedX(i);
                sv += s.vx[i];
                ++nTop;
            }
        ASSERT_EQ(nTop, g.at("N_top").get<long>());
        const std::string at = "step " + std::to_string(n);
        x.see(sx / static_cast<double>(nTop), g.at("top_x").at("values")[n].get<double>(), at);
        vx.see(sv / static_cast<double>(nTop), g.at("top_vx").at("values")[n].get<double>(), at);
    });
    x.check(g);
    vx.check(g);
}

// Every quantity a golden file holds a tolerance for says where its values came from.
TEST(GoldenFiles, EveryQuantityNamesItsSourceAndTolerance) {
    const std::vector<std::string> files = goldenFiles();
    ASSERT_FALSE(files.empty()) << "no golden files in " << kDir;
    for (const std::string& file : files) {
        const json g = load(file);
        ASSERT_TRUE(g.contains("lammps")) << file;
        ASSERT_TRUE(g.contains("tolerance")) << file;
        for (const auto& [q, tol] : g.at("tolerance").items()) {
            EXPECT_TRUE(g.contains(q) && g.at(q).contains("source")) << file << ": " << q;
            EXPECT_TRUE(tol.contains("abs") && tol.contains("meaning")) << file << ": " << q;
        }
    }
}

/// Whether this binary registered a test `suite`.`name` (a typed or parameterized suite's
/// name is matched up to its first '/' from the end: "Golden/reference" is "Golden").
bool registered(const std::string& suite, const std::string& name) {
    const ::testing::UnitTest& u = *::testing::UnitTest::GetInstance();
    for (int i = 0; i < u.total_test_suite_count(); ++i) {
        const ::testing::TestSuite& ts = *u.GetTestSuite(i);
        const std::string s = ts.name();
        if (s != suite && s.rfind(suite + "/", 0) != 0) continue;
        for (int j = 0; j < ts.total_test_count(); ++j)
            if (ts.GetTestInfo(j)->name() == name) return true;
    }
    return false;
}

// A golden file nobody reads is a check nobody makes: every *.json of tests/golden/ is a state
// (read by Golden/GoldenState on every engine) or a run file read by its named test, and every
// *.data there is some file's data_file.
TEST(GoldenFiles, EveryFileIsReadByATest) {
    const std::vector<std::string> files = goldenFiles();
    ASSERT_FALSE(files.empty()) << "no golden files in " << kDir;
    const std::vector<std::string> states = stateNames();
    std::set<std::string> dataFiles;
    for (const std::string& file : files) {
        SCOPED_TRACE(file);
        const json g = load(file);
        if (g.contains("data_file")) dataFiles.insert(g.at("data_file").get<std::string>());
        const std::string stem = file.substr(0, file.size() - 5);
        if (isStateFile(g)) {
            EXPECT_FALSE(kRunFiles.count(file)) << file << " is a state and a run file";
            EXPECT_NE(std::find(states.begin(), states.end(), stem), states.end());
            for (const char* kind : {"reference", "cells", "cells_blocks7_weigh_baseline"})
                EXPECT_TRUE(registered("Golden/GoldenState",
                                       "MatchesEveryQuantity/" + std::string(kind) + "_" + stem))
                    << file << " is not checked on " << kind;
        } else if (const auto run = kRunFiles.find(file); run != kRunFiles.end()) {
            EXPECT_TRUE(registered("Golden", run->second))
                << file << ": no test Golden." << run->second << " reads it";
        } else {
            ADD_FAILURE() << file << " in " << kDir
                          << " is read by no test: no state (\"state\" and \"forces\") and not "
                             "in kRunFiles of tests/test_engine_golden.cpp";
        }
    }
    for (const auto& [file, test] : kRunFiles)
        EXPECT_NE(std::find(files.begin(), files.end(), file), files.end())
            << file << " (read by Golden." << test << ") is not in " << kDir;
    for (const std::string& data : goldenFiles(".data"))
        EXPECT_TRUE(dataFiles.count(data)) << data << " in " << kDir << " is no file's data_file";
}

} // namespace
} // namespace granshear::test
