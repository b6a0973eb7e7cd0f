// Scene files, packing files and preparation (SPEC §2, §2b): defaults, refusals that name the
// key and its range, bit-exact round trips, and the split of the quench box into walls.

#include "Support.hpp"

#include "io/DataFile.hpp"
#include "protocols/Preparation.hpp"
#include "quench/Minimizer.hpp"
#include "quench/Placement.hpp"
#include "scene/Scene.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace granshear::test {
namespace {

void expectRefusal(const std::string& text, const std::string& mustMention) {
    try {
        parseScene(text, "bad.toml");
        ADD_FAILURE() << "accepted: " << text;
    } catch (const SceneError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("bad.toml"), std::string::npos) << msg;
        EXPECT_NE(msg.find(mustMention), std::string::npos) << msg;
    }
}

TEST(Scene, DefaultSceneIsThePapers) {
    const Scene s = parseScene(defaultSceneText(), "default");
    EXPECT_EQ(s.packing.N0, 1024);
    EXPECT_DOUBLE_EQ(s.packing.phi, 0.85);
    EXPECT_EQ(s.shear.mode, ShearSpec::Mode::Velocity);
    EXPECT_DOUBLE_EQ(s.shear.rate, 1e-3);
    EXPECT_DOUBLE_EQ(s.interaction.damping, 0.0375);
    EXPECT_DOUBLE_EQ(s.run.dt, 0.05);
    // An empty scene takes the same defaults, and the filled-in scene parses back to itself.
    const Scene e = parseScene("", "empty");
    EXPECT_EQ(sceneToToml(e), sceneToToml(s));
    EXPECT_EQ(sceneToToml(parseScene(sceneToToml(s), "round")), sceneToToml(s));
}

TEST(Scene, RefusesBadInputNamingKeyAndRange) {
    expectRefusal("[packing]\nN0 = 1\n", "N0");
    expectRefusal("[packing]\nN0 = 1\n", "[2,");
    expectRefusal("[packing]\nphi = 0\n", "phi");
    expectRefusal("[packing]\nphi = -0.5\n", "allowed (0");
    expectRefusal("[packing]\nN0 = \"many\"\n", "must be an integer");
    expectRefusal("[packing]\nNO = 10\n", "NO is not a known key");
    expectRefusal("[pack]\nN0 = 10\n", "[pack] is not a known table");
    expectRefusal("[interaction]\ndamping = -1\n", "damping");
    expectRefusal("[interaction]\nepsilon = nan\n", "epsilon");
    expectRefusal("[run]\ndt = 0\n", "dt");
    expectRefusal("[run]\nstrain = -1\n", "strain");
    expectRefusal("[run]\nstrain = 1\ntime = 5\n", "exclusive");
    expectRefusal("[shear]\nmode = \"force\"\n", "time is required");
    expectRefusal("[shear]\nmode = \"sideways\"\n", "one of");
    expectRefusal("[run]\nengine = \"gpu\"\n", "engine");
    expectRefusal("[packing]\nwalls = false\n", "needs walls");
    expectRefusal("[packing\nN0 = 3\n", "malformed TOML");
    EXPECT_THROW(loadScene("/nonexistent/scene.toml"), SceneError);
}

TEST(DataFile, RoundTripsBitForBit) {
    State s = randomState(60, 0.9, true, 1.0, 3, 0.1, 0.02);
    s.imageX[5] = -3;
    for (double& m : s.mass) m = 1.7;
    const auto path = std::filesystem::temp_directory_path() / "granshear_roundtrip.data";
    writeDataFile(path.string(), s, PackingInfo{50, 2.0, 0.85, 42});
    PackingInfo info;
    const State t = readDataFile(path.string(), &info);
    EXPECT_EQ(t.x, s.x);
    EXPECT_EQ(t.y, s.y);
    EXPECT_EQ(t.vx, s.vx);
    EXPECT_EQ(t.vy, s.vy);
    EXPECT_EQ(t.diameter, s.diameter);
    EXPECT_EQ(t.role, s.role);
    EXPECT_EQ(t.imageX, s.imageX);
    for (std::size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(t.mass[i], 1.7, 1e-15);
    EXPECT_EQ(t.box.Lx, s.box.Lx);
    EXPECT_FALSE(t.box.periodicY);
    EXPECT_EQ(info.N0, 50);
    EXPECT_EQ(info.seed, 42u);
    for (const auto& e : std::filesystem::directory_iterator(path.parent_path()))
        EXPECT_NE(e.path().filename().string().rfind(".granshear_roundtrip.data.", 0), 0u)
            << "temporary left: " << e.path();
}

TEST(DataFile, RefusesMalformedFilesWithFileAndLine) {
    const auto path = (std::filesystem::temp_directory_path() / "granshear_bad.data").string();
    writeDataFile(path, randomState(10, 0.5, false, 1.0, 1), PackingInfo{10, 0.0, 0.5, 1});
    std::string text;
    {
        std::ifstream in(path);
        std::stringstream b;
        b << in.rdbuf();
        text = b.str();
    }
    const std::string broken = text.substr(0, text.find("Velocities") - 40); // cut mid-Atoms
    {
        std::ofstream out(path);
        out << broken;
    }
    try {
        readDataFile(path);
        ADD_FAILURE() << "accepted a truncated file";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_THROW(readDataFile("/nonexistent.data"), std::invalid_argument);
}

TEST(Preparation, SplitsTheQuenchBoxIntoWallsAndBulk) {
    Scene sc = parseScene("[packing]\nN0 = 200\nseed = 4\n", "small");
    const PreparedPacking p = preparePacking(sc);
    const double abar = meanDiskArea(1.4);
    const double L = std::sqrt(200 * abar / 0.85);
    EXPECT_DOUBLE_EQ(p.L, L);
    const long nTotal = 2 * std::llround(0.85 * L * (L + 4.0) / (2 * abar));
    EXPECT_EQ(p.nBulk + p.nTop + p.nBottom, nTotal);
    EXPECT_NEAR(static_cast<double>(p.nBulk), 200.0, 30.0);
    EXPECT_GT(p.nTop, 0);
    EXPECT_GT(p.nBottom, 0);
    EXPECT_TRUE(p.quench.converged);
    EXPECT_FALSE(p.state.box.periodicY);
    EXPECT_NEAR(p.phiQuench, 0.85, 0.01);
    for (std::size_t i = 0; i < p.state.size(); ++i) {
        const double y = p.state.y[i];
        const Role r = p.state.role[i];
        EXPECT_EQ(r, y > L ? Role::Top : y < 0.0 ? Role::Bottom : Role::Bulk);
        EXPECT_GE(y, -2.0);
        EXPECT_LT(y, L + 2.0);
    }
    // The same seed gives the same packing.
    EXPECT_EQ(preparePacking(sc).state.x, p.state.x);
}

TEST(Preparation, MinimizerNoneKeepsTheRandomPlacementTheQuenchStartsFrom) {
    const std::string tail =
        "N0 = 64\nseed = 3\nwalls = false\n[shear]\nmode = \"none\"\n[run]\ntime = 1\n";
    const Scene sc = parseScene("[packing]\n" + tail, "cg");
    const Scene raw = parseScene("[packing]\nminimizer = \"none\"\n" + tail, "none");
    const PreparedPacking quenched = preparePacking(sc), placed = preparePacking(raw);
    EXPECT_EQ(placed.quench.method, "none");
    EXPECT_EQ(placed.quench.iterations, 0);
    EXPECT_EQ(placed.state.size(), quenched.state.size());
    // Overlapping (energy far above the minimum's) and not at the quenched positions.
    EXPECT_GT(placed.diagnostics.energy, 10 * quenched.diagnostics.energy);
    EXPECT_GT(placed.diagnostics.maxForce, 1e-3);
    EXPECT_NE(placed.state.x, quenched.state.x);
    // Quenching the placement reproduces the quenched packing exactly.
    State s = placed.state;
    auto engine = makeEngine("cells", {});
    engine->prepare(s, sc.interaction);
    ASSERT_TRUE(minimizeConjugateGradient(*engine, s).converged);
    EXPECT_EQ(s.x, quenched.state.x);
}

} // namespace
} // namespace granshear::test
