// Scene files, packing files and preparation (MODEL.md §2, §2b): defaults, refusals that name the
// key and its range, bit-exact round trips, and the split of the quench box into walls.

#include "Support.hpp"

#include "io/DataFile.hpp"
#include "protocols/Preparation.hpp"
#include "protocols/RunPlan.hpp"
#include "quench/Minimizer.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"
#include "scene/Scene.hpp"
#include "scene/SceneSchema.hpp"

#include <nlohmann/json.hpp>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <unistd.h>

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
    expectRefusal("[packing]\nwalls = false\n[shear]\nmode = \"velocity\"\n", "needs walls");
    expectRefusal("[packing\nN0 = 3\n", "malformed TOML");
    EXPECT_THROW(loadScene("/nonexistent/scene.toml"), SceneError);
}

// The scene schema: one table drives the parser, the printer and `scene --schema`.

/// Whether two scenes give every schema key the same value (doubles compared bit for bit).
::testing::AssertionResult sameScene(const Scene& a, const Scene& b) {
    for (const auto& k : sceneSchema()) {
        const auto va = k.get(a), vb = k.get(b);
        const auto* da = std::get_if<double>(&va);
        const bool same = da ? std::bit_cast<std::uint64_t>(*da) ==
                                   std::bit_cast<std::uint64_t>(std::get<double>(vb))
                             : va == vb;
        if (!same || k.isSet(a) != k.isSet(b))
            return ::testing::AssertionFailure() << "[" << k.table << "] " << k.name << " differs";
    }
    if (a.packing.seedKnown != b.packing.seedKnown)
        return ::testing::AssertionFailure() << "seedKnown differs";
    return ::testing::AssertionSuccess();
}

/// A value the key allows: anywhere in a real's range (any exponent for an unbounded end).
SceneKey::Value genAllowed(const SceneKey& k) {
    using Type = SceneKey::Type;
    switch (k.type) {
    case Type::Real: {
        double v;
        if (std::isfinite(k.lo) && std::isfinite(k.hi)) {
            const double u = std::ldexp(double(*rc::gen::arbitrary<std::uint64_t>() >> 11), -53);
            v = k.lo + u * (k.hi - k.lo);
        } else {
            const double mant =
                1.0 + std::ldexp(double(*rc::gen::arbitrary<std::uint64_t>() >> 11), -53);
            v = std::ldexp(mant, *rc::gen::inRange(-60, 60));
            if (!std::isfinite(k.lo) && *rc::gen::arbitrary<bool>()) v = -v;
            if (std::isfinite(k.lo)) v += k.lo;
        }
        if ((k.loOpen && v <= k.lo) || v < k.lo || (k.hiOpen && v >= k.hi) || v > k.hi)
            v = k.hi; // the closed upper end (every bounded real range here has one)
        return v;
    }
    case Type::Integer:
        return *rc::gen::inRange<std::int64_t>(k.intLo,
                                               k.intHi == INT64_MAX ? k.intHi : k.intHi + 1);
    case Type::Boolean:
        return *rc::gen::arbitrary<bool>();
    case Type::String:
        if (!k.choices.empty()) return *rc::gen::elementOf(k.choices);
        // Any text a path may hold, quotes, backslashes and control characters included.
        return *rc::gen::container<std::string>(rc::gen::inRange<char>(1, 127));
    }
    return {};
}

TEST(SceneSchema, EveryValidSceneRoundTripsExactly) {
    EXPECT_TRUE(rc::check([] {
        Scene s;
        for (const auto& k : sceneSchema()) k.set(s, genAllowed(k));
        // The rules across keys: a moving top needs walls, the profile needs a moving top,
        // and a run ends at either a strain (velocity mode only) or a time.
        if (s.shear.mode != ShearSpec::Mode::None) s.packing.walls = true;
        if (s.shear.mode == ShearSpec::Mode::None) s.shear.linearProfile = false;
        if (s.shear.mode != ShearSpec::Mode::Velocity || *rc::gen::arbitrary<bool>())
            s.run.strain = 0.0;
        else
            s.run.time = 0.0;
        const std::string text = sceneToToml(s);
        const Scene back = parseScene(text, "round");
        RC_ASSERT(sameScene(s, back));
        RC_ASSERT(sceneToToml(back) == text);
    }));
}

TEST(SceneSchema, DefaultSceneNamesEveryKeyInDeclarationOrderWithUnits) {
    const std::string text = defaultSceneText();
    std::size_t at = 0;
    std::string table;
    for (const auto& k : sceneSchema()) {
        if (table != k.table) {
            table = k.table;
            at = text.find("[" + table + "]\n", at);
            ASSERT_NE(at, std::string::npos) << table;
        }
        const std::string set = std::string("\n").append(k.name).append(" = ");
        const std::string unset = std::string("\n# ").append(k.name).append(": ");
        const std::size_t found = std::min(text.find(set, at), text.find(unset, at));
        ASSERT_NE(found, std::string::npos) << k.name << " missing or out of order";
        at = found + 1;
        const std::string line = text.substr(at, text.find('\n', at) - at);
        if (k.isSet(Scene{})) {
            EXPECT_NE(line.find(std::string("  # ") + (*k.unit ? k.unit : "—")), std::string::npos)
                << line;
        }
    }
    // The default is the struct's: parsing the text gives Scene{} exactly.
    EXPECT_TRUE(sameScene(parseScene(text, "default"), Scene{}));
}

TEST(SceneSchema, UnknownSeedIsLeftOut) {
    Scene s;
    s.packing.from = "it's \"quoted\".data";
    s.packing.seedKnown = false;
    const std::string text = sceneToToml(s);
    EXPECT_EQ(text.find("\nseed = "), std::string::npos) << text;
    EXPECT_NE(text.find("\n# seed: "), std::string::npos) << text;
    EXPECT_EQ(parseScene(text, "t").packing.from, s.packing.from);
}

TEST(SceneSchema, EveryKeyRefusesWrongTypesAndValuesOutsideItsRange) {
    for (const auto& k : sceneSchema()) {
        const std::string head = std::string("[") + k.table + "]\n" + k.name + " = ";
        const bool number = k.type == SceneKey::Type::Real || k.type == SceneKey::Type::Integer;
        expectRefusal(head + (number ? "\"x\"" : "[1]") + "\n", std::string(k.name) + " must be");
        if (k.type == SceneKey::Type::Real) {
            const std::string allowed = "is out of range: allowed " + k.allowedText();
            expectRefusal(head + "nan\n", "nan " + allowed);
            if (std::isfinite(k.lo)) { // the value is quoted exactly (shortest round trip)
                const std::string below = shortestReal(k.lo - 0.12345678901234567);
                expectRefusal(head + below + "\n", "= " + below + " " + allowed);
            }
            if (std::isfinite(k.hi)) expectRefusal(head + "1e305\n", "= 1e305 " + allowed);
        }
        if (k.type == SceneKey::Type::Integer && k.intLo > INT64_MIN)
            expectRefusal(head + std::to_string(k.intLo - 1) + "\n",
                          std::to_string(k.intLo - 1) + " is out of range: allowed integers in [");
        if (!k.choices.empty())
            expectRefusal(head + "\"nope\"\n", "\"nope\" is not allowed: one of");
    }
}

/// A message states its numbers the short way: no bound as DBL_MAX's 309 digits (or a type's
/// largest integer's 19), and an end without bound is no bound at all, never "inf". `given`,
/// the value quoted as it was written, is left out.
void expectShortNumbers(std::string msg, const std::string& given = "") {
    if (!given.empty())
        for (auto at = msg.find(given); at != std::string::npos; at = msg.find(given))
            msg.erase(at, given.size());
    EXPECT_FALSE(std::regex_search(msg, std::regex("[0-9]{18}"))) << msg;
    EXPECT_FALSE(std::regex_search(msg, std::regex("\\binf\\b|1\\.79769"))) << msg;
}

TEST(SceneSchema, RangesOpenAtOneEndStateNoBoundThere) {
    for (const auto& k : sceneSchema()) expectShortNumbers(k.allowedText());
    EXPECT_EQ(rangeText(0.0, std::numeric_limits<double>::infinity(), true, true), "> 0");
    EXPECT_EQ(rangeText(0.0, std::numeric_limits<double>::infinity(), false, true), ">= 0");
    EXPECT_EQ(rangeText(-std::numeric_limits<double>::infinity(), 1.0, true, false), "<= 1");
    EXPECT_EQ(rangeText(0.0, 2.0, true, false), "(0, 2]");
    expectRefusal("[interaction]\nepsilon = -1\n", "epsilon = -1 is out of range: allowed > 0");
    expectRefusal("[run]\naverage_from = -0.5\n", "allowed >= 0");
    expectRefusal("[shear]\nstress = inf\n", "stress = inf is out of range: allowed any finite");
    expectRefusal("[packing]\nseed = -1\n", "allowed integers in [0, 2^63 - 1]");
}

/// Every key at the extremes of its type, alone: accepted, or refused by the scene or by the
/// plan (before any work) with a message that names the key given and keeps its numbers short.
TEST(SceneSchema, ExtremeValuesOfEveryKeyAreRefusedNamingTheKeyAndShortNumbers) {
    const std::vector<std::string> reals = {
        "1e308", "-1e308", "5e-324", "-5e-324", "-0.0", "1e-300", "2.2250738585072014e-308", "0.0"};
    const std::vector<std::string> integers = {"9223372036854775807", "-9223372036854775808", "0",
                                               "-1", "9007199254740993"};
    for (const auto& k : sceneSchema()) {
        if (k.type != SceneKey::Type::Real && k.type != SceneKey::Type::Integer) continue;
        const std::string name = std::string("[") + k.table + "] " + k.name;
        for (const std::string& v : k.type == SceneKey::Type::Real ? reals : integers) {
            // Force mode for the keys only it reads; a run time unless the key is the length.
            const bool force =
                std::string_view(k.table) == "shear" && std::string_view(k.name) != "rate";
            const bool length =
                std::string_view(k.name) == "time" || std::string_view(k.name) == "strain";
            std::string text = std::string("[") + k.table + "]\n" + k.name + " = " + v + "\n";
            if (force) text += "mode = \"force\"\n";
            if (!length) text += "[run]\ntime = 10\n";
            if (std::string_view(k.table) == "run" && !length)
                text = "[run]\ntime = 10\n" + std::string(k.name) + " = " + v + "\n";
            try {
                planRun(parseScene(text, "extreme.toml"), nullptr);
            } catch (const SceneError& e) {
                const std::string msg = e.what();
                SCOPED_TRACE(text);
                expectShortNumbers(msg, v);
                EXPECT_NE(msg.find(name), std::string::npos) << msg;
            }
        }
    }
}

TEST(SceneSchema, JsonListsEveryKeyWithItsDefault) {
    const auto j = nlohmann::json::parse(sceneSchemaJson());
    ASSERT_EQ(j.size(), sceneSchema().size());
    const Scene d;
    for (std::size_t i = 0; i < j.size(); ++i) {
        const auto& k = sceneSchema()[i];
        EXPECT_EQ(j[i]["table"], k.table);
        EXPECT_EQ(j[i]["key"], k.name);
        EXPECT_EQ(j[i]["allowed"]["text"], k.allowedText());
        EXPECT_EQ(j[i]["changes_results"], k.changesResults);
        if (!k.isSet(d)) {
            EXPECT_TRUE(j[i]["default"].is_null()) << k.name;
        } else if (k.type == SceneKey::Type::Real) {
            EXPECT_EQ(j[i]["default"].get<double>(), std::get<double>(k.get(d))) << k.name;
        }
    }
    // The keys that do not change the numbers a run produces.
    std::vector<std::string> neutral;
    for (const auto& k : sceneSchema())
        if (!k.changesResults) neutral.emplace_back(k.name);
    EXPECT_EQ(neutral,
              (std::vector<std::string>{"from_sha256", "checkpoint_every", "checkpoint_minutes",
                                        "dump_every", "allow_unstable_dt", "progress", "threads"}));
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
    EXPECT_EQ(t.box.Ly, s.box.Ly); // not yhi − h, which can differ by an ulp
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

TEST(DataFile, RefusesADiskWiderThanTheBoxNamingTheLineAndAtom) {
    // `forces` on such a file said only "engine 'cells': box.Lx = ... is too small".
    const auto path = (std::filesystem::temp_directory_path() /
                       ("granshear_wide_" + std::to_string(::getpid()) + ".data"))
                          .string();
    State s = randomState(10, 0.5, false, 1.0, 1);
    s.diameter[3] = 2e6;
    writeDataFile(path, s, PackingInfo{10, 0.0, 0.5, 1});
    try {
        readDataFile(path);
        ADD_FAILURE() << "accepted a disk of diameter 2e6";
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path + ":"), std::string::npos) << msg;
        EXPECT_NE(msg.find("atom id " + std::to_string(s.id[3]) +
                           ": its diameter 2e6 is wider than the box allows: at most L_"),
                  std::string::npos)
            << msg;
    }
    std::filesystem::remove(path);
}

TEST(DataFile, ABoxTooSmallForTheEngineNamesTheWidestDisk) {
    // Within half the box but not within its skin: the engine's refusal names the disk.
    State s = randomState(10, 0.5, false, 1.0, 1);
    s.diameter[3] = 0.49 * std::min(s.box.Lx, s.box.Ly);
    try {
        makeEngine("cells")->prepare(s, Interaction{});
        ADD_FAILURE() << "accepted a disk of diameter " << s.diameter[3];
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("the widest disk is atom id " +
                                             std::to_string(s.id[3]) + ", diameter "),
                  std::string::npos)
            << e.what();
    }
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
