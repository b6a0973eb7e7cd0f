// What summary.json says of a run's averages (observe/RunSummary): means with their errors and
// sample counts, and MODEL.md §5's momentum balance — steady when the top and bottom wall
// stresses agree within two combined standard errors and the bulk Σ agrees with their mean.

#include "observe/RunSummary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace granshear {
namespace {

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

} // namespace
} // namespace granshear
