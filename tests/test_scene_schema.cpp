// The scene schema (scene/SceneSchema): one table drives the parser, the printer and
// `scene --schema`: every valid scene round-trips exactly, every key refuses wrong types and
// values outside its range.

#include "Support.hpp"

#include "protocols/RunPlan.hpp"
#include "scene/Scene.hpp"
#include "scene/SceneSchema.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <limits>
#include <sstream>
#include <string_view>

namespace granshear::test {
namespace {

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
              (std::vector<std::string>{"from_sha256", "pair_loop", "instructions",
                                        "checkpoint_every", "checkpoint_minutes", "dump_every",
                                        "allow_unstable_dt", "progress", "threads"}));
}

/// A message states its numbers the short way: no bound as DBL_MAX's 309 digits (or a type's
/// largest integer's 19), and an end without bound is no bound at all, never "inf". `given`,
/// the value quoted as it was written, is left out.
void expectShortNumbers(std::string msg, const std::string& given = "") {
    if (!given.empty())
        for (auto at = msg.find(given); at != std::string::npos; at = msg.find(given))
            msg.erase(at, given.size());
    // (By hand, not <regex>: GCC 12 warns inside <regex> at -O1, the sanitizer build's level.)
    std::size_t run = 0, longest = 0;
    for (char c : msg)
        longest =
            std::max(longest, run = std::isdigit(static_cast<unsigned char>(c)) ? run + 1 : 0);
    EXPECT_LT(longest, 18u) << msg;
    const auto word = [](unsigned char c) { return std::isalnum(c) || c == '_'; };
    for (auto at = msg.find("inf"); at != std::string::npos; at = msg.find("inf", at + 1)) {
        const bool before = at > 0 && word(static_cast<unsigned char>(msg[at - 1]));
        const bool after = at + 3 < msg.size() && word(static_cast<unsigned char>(msg[at + 3]));
        EXPECT_TRUE(before || after) << msg;
    }
    EXPECT_EQ(msg.find("1.79769"), std::string::npos) << msg;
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

} // namespace
} // namespace granshear::test
