// What summary.json says of a run (observe/RunSummary): means with their errors and sample
// counts, MODEL.md §5's momentum balance — steady when the top and bottom wall stresses agree
// within two combined standard errors and the bulk Σ agrees with their mean — and every key
// path held to io/OutputSchema's declaration.

#include "observe/RunSummary.hpp"

#include "Support.hpp"
#include "io/OutputSchema.hpp"
#include "protocols/Preparation.hpp"
#include "protocols/ShearRun.hpp"
#include "scene/SceneSchema.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <string>

namespace granshear {
namespace {

namespace fs = std::filesystem;

MeanError me(double mean, double error, long samples = 50) {
    return {mean, error, samples};
}

bool startsWith(const std::string& s, const std::string& prefix) {
    return s.rfind(prefix, 0) == 0;
}

TEST(RunSummary, MeanJsonWithoutSamplesIsNullNotZero) {
    const nlohmann::json none = meanJson(MeanError{});
    EXPECT_TRUE(none.at("mean").is_null());
    EXPECT_TRUE(none.at("error").is_null());
    EXPECT_EQ(none.at("samples"), 0);
    const nlohmann::json some = meanJson(me(1.5, 0.25, 7));
    EXPECT_EQ(some.at("mean"), 1.5);
    EXPECT_EQ(some.at("error"), 0.25);
    EXPECT_EQ(some.at("samples"), 7);
}

TEST(RunSummary, MomentumBalanceNeedsTwoWallSamples) {
    EXPECT_TRUE(momentumBalance(me(1, 0), me(1, 0, 1), me(1, 0, 1)).is_null());
    EXPECT_TRUE(momentumBalance(me(1, 0), me(1, 0, 0), me(1, 0, 0)).is_null());
    EXPECT_FALSE(momentumBalance(me(1, 0), me(1, 0, 2), me(1, 0, 2)).is_null());
    // Both walls need their two samples (the bottom's error is otherwise no error).
    EXPECT_TRUE(momentumBalance(me(1, 0), me(1, 0, 2), me(1, 0, 1)).is_null());
}

TEST(RunSummary, MomentumBalanceSteadyWhenWallsAndBulkAgree) {
    const nlohmann::json b = momentumBalance(me(1.02, 0.05), me(1.0, 0.1), me(1.05, 0.1));
    EXPECT_EQ(b.at("steady"), true);
    EXPECT_TRUE(startsWith(b.at("verdict").get<std::string>(), "steady:")) << b.dump();
    EXPECT_DOUBLE_EQ(b.at("walls_differ_by").get<double>(), 1.0 - 1.05);
    EXPECT_DOUBLE_EQ(b.at("walls_allowed").get<double>(), 2.0 * std::hypot(0.1, 0.1));
    EXPECT_DOUBLE_EQ(b.at("bulk_minus_walls").get<double>(), 1.02 - 1.025);
    EXPECT_DOUBLE_EQ(b.at("bulk_allowed").get<double>(),
                     2.0 * std::hypot(0.05, 0.5 * std::hypot(0.1, 0.1)));
}

TEST(RunSummary, MomentumBalanceNotSteadyWhenTheWallsDisagree) {
    const nlohmann::json b = momentumBalance(me(1.5, 0.05), me(1.0, 0.1), me(2.0, 0.1));
    EXPECT_EQ(b.at("steady"), false);
    EXPECT_TRUE(startsWith(b.at("verdict").get<std::string>(), "NOT steady:")) << b.dump();
    EXPECT_DOUBLE_EQ(b.at("walls_differ_by").get<double>(), -1.0);
}

TEST(RunSummary, MomentumBalanceNotSteadyWhenTheBulkDisagrees) {
    // The walls agree exactly; Σ is 1 off with errors of 0.1.
    const nlohmann::json b = momentumBalance(me(2.0, 0.1), me(1.0, 0.1), me(1.0, 0.1));
    EXPECT_EQ(b.at("steady"), false);
    EXPECT_TRUE(startsWith(b.at("verdict").get<std::string>(), "NOT steady:")) << b.dump();
    EXPECT_DOUBLE_EQ(b.at("walls_differ_by").get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(b.at("bulk_minus_walls").get<double>(), 1.0);
}

TEST(RunSummary, MomentumBalanceAtExactlyTwoStandardErrorsIsSteady) {
    // Errors 3 and 4 combine to 5 exactly: walls allowed 10, bulk allowed 2·hypot(0, 2.5) = 5.
    const nlohmann::json at = momentumBalance(me(10.0, 0.0), me(10.0, 3.0), me(0.0, 4.0));
    EXPECT_EQ(at.at("walls_allowed"), 10.0);
    EXPECT_EQ(at.at("bulk_allowed"), 5.0);
    EXPECT_EQ(at.at("steady"), true) << at.dump();
    // A hair beyond either bound is not.
    EXPECT_EQ(momentumBalance(me(10.0, 0.0), me(10.0, 3.0), me(-1e-9, 4.0)).at("steady"), false);
    EXPECT_EQ(momentumBalance(me(10.0 + 1e-9, 0.0), me(10.0, 3.0), me(0.0, 4.0)).at("steady"),
              false);
}

TEST(RunSummary, MomentumBalanceOfNonFiniteMeansIsNotSteady) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(momentumBalance(me(nan, 0.1), me(1.0, 0.1), me(1.0, 0.1)).at("steady"), false);
    EXPECT_EQ(momentumBalance(me(1.0, 0.1), me(nan, 0.1), me(1.0, 0.1)).at("steady"), false);
    EXPECT_EQ(momentumBalance(me(1.0, nan), me(1.0, 0.1), me(1.0, 0.1)).at("steady"), false);
}

/// Every key path of a summary: objects descended into, but the scene (whose keys the scene
/// schema declares) kept whole, and a null section left as one path.
void keyPaths(const nlohmann::json& j, const std::string& path, std::set<std::string>& out) {
    if (!j.is_object() || path == "scene") {
        out.insert(path);
        return;
    }
    for (const auto& [key, value] : j.items())
        keyPaths(value, path.empty() ? key : path + "." + key, out);
}

TEST(RunSummary, EverySummaryKeyIsDeclaredAndEveryDeclaredKeyIsWritten) {
    // Two runs between them write every section: velocity mode with a dump (momentum balance)
    // and force mode without one (outcome; a null dump).
    const fs::path dir = test::freshTestDirectory("summary_schema");
    std::set<std::string> seen;
    nlohmann::json summary;
    for (const char* shear : {"[run]\nstrain = 0.01\ndump_every = 20\nsample_every = 5\n",
                              "[shear]\nmode = \"force\"\nstress = 1e-3\n[run]\ntime = 5\n"}) {
        const Scene sc = parseScene(std::string("[packing]\nN0 = 32\nseed = 4\n") + shear, "t");
        const std::string out = (dir / std::to_string(seen.size())).string();
        runScene(sc, preparePacking(sc), out);
        summary = nlohmann::json::parse(test::readFile(out + "/summary.json"));
        keyPaths(summary, "", seen);
        // The scene's keys are the scene schema's, table by table.
        std::set<std::string> sceneKeys, declaredScene;
        for (const auto& [table, keys] : summary["scene"].items())
            for (const auto& [key, value] : keys.items()) sceneKeys.insert(table + "." + key);
        for (const SceneKey& k : sceneSchema())
            if (sceneKeys.count(std::string(k.table) + "." + k.name))
                declaredScene.insert(std::string(k.table) + "." + k.name);
        EXPECT_EQ(sceneKeys, declaredScene) << "a scene key summary.json writes is undeclared";
    }
    std::set<std::string> declared;
    for (const OutputField& f : outputSchema())
        if (std::string(f.file) == "summary.json") declared.insert(f.name);
    for (const std::string& s : seen) EXPECT_TRUE(declared.count(s)) << s << " is undeclared";
    for (const std::string& d : declared) {
        const bool written = std::any_of(seen.begin(), seen.end(), [&](const std::string& s) {
            return s == d || s.rfind(d + ".", 0) == 0;
        });
        EXPECT_TRUE(written) << d << " is declared but no run wrote it";
    }
    // The writer holds a summary to the schema: an extra key, or one missing, is refused.
    EXPECT_NO_THROW(summaryText(summary));
    nlohmann::json extra = summary;
    extra["geometry"]["L_z"] = 1.0;
    EXPECT_THROW(summaryText(extra), std::logic_error);
    nlohmann::json lacking = summary;
    lacking["performance"].erase("threads");
    EXPECT_THROW(summaryText(lacking), std::logic_error);
    nlohmann::json nulled = summary;
    nulled["outcome"] = nullptr; // a null section stands for all its keys
    EXPECT_NO_THROW(summaryText(nulled));
}

} // namespace
} // namespace granshear
