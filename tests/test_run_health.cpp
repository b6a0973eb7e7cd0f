// protocols/RunHealth: the run-time health check's every verdict, and its likely causes.

#include "protocols/RunHealth.hpp"

#include "Support.hpp"
#include "core/Reach.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace granshear::test {
namespace {

bool says(const std::string& msg, const std::string& what) {
    return msg.find(what) != std::string::npos;
}

struct Healthy {
    Scene scene = parseScene("[packing]\nN0 = 64\n", "t.toml");
    State state = randomState(40, 0.8, true, 1.0, 3);
    std::size_t bulk = static_cast<std::size_t>(
        std::find(state.role.begin(), state.role.end(), Role::Bulk) - state.role.begin());
    RunHealth health{scene, 0.54, 2.0};
    EnergyAccount energy{1.0, 1.0, 0.0};
};

TEST(RunHealth, ASoundStateHasNoFailure) {
    Healthy h;
    EXPECT_EQ(h.health.failure(h.state, 10, h.energy), "");
    // Energy may grow by the work supplied, and by a tenth of |start| + |supplied| more.
    EXPECT_EQ(h.health.failure(h.state, 10, {1.5 + 0.14, 1.0, 0.5}), "");
}

TEST(RunHealth, ANonFinitePositionOrVelocityNamesTheStepAndDisk) {
    Healthy h;
    h.state.vx[h.bulk] = std::numeric_limits<double>::quiet_NaN();
    const std::string msg = h.health.failure(h.state, 7, h.energy);
    EXPECT_TRUE(says(msg, "unstable at step 7: disk id " + std::to_string(h.state.id[h.bulk]) +
                              " has a non-finite position or velocity"))
        << msg;
    EXPECT_FALSE(storable(h.state));
}

TEST(RunHealth, ABulkDiskOutsideTheWallsHasLeftTheScene) {
    Healthy h;
    h.state.y[h.bulk] = h.state.box.Ly + 2.0 + 1e-9; // just past L_y + h
    EXPECT_TRUE(says(h.health.failure(h.state, 3, h.energy), "left the walled box"));
    EXPECT_TRUE(storable(h.state)); // finite and within the reach: kept for the post-mortem
    h.state.y[h.bulk] = h.state.box.Ly + 2.0; // on the edge: still in
    EXPECT_EQ(h.health.failure(h.state, 3, h.energy), "");
}

TEST(RunHealth, AnImageCountBeyondTheReachHasLeftTheScene) {
    Healthy h;
    h.state.imageX[h.bulk] = kReachPeriods + 1;
    EXPECT_TRUE(says(h.health.failure(h.state, 3, h.energy), "crossed more than 2^20 periods"));
    EXPECT_FALSE(storable(h.state));
    h.state.imageX[h.bulk] = kReachPeriods;
    EXPECT_TRUE(storable(h.state));
    h.state.x[h.bulk] = kReachPeriods * h.state.box.Lx; // a position at the reach: not storable
    EXPECT_FALSE(storable(h.state));
}

// failure() looks for the disk to blame only when one branch-free pass over all of them finds
// one: every kind of fault, on every disk and in every array, must reach that search.
TEST(RunHealth, EveryFaultOnEveryDiskIsFound) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    Healthy h;
    for (std::size_t i = 0; i < h.state.size(); ++i) {
        for (auto a : {&State::x, &State::y, &State::vx, &State::vy})
            for (double bad : {nan, -nan, inf, -inf}) {
                State s = h.state;
                (s.*a)[i] = bad;
                EXPECT_TRUE(says(h.health.failure(s, 1, h.energy), "non-finite")) << i;
            }
        for (auto a : {&State::imageX, &State::imageY})
            for (int far : {kReachPeriods + 1, -kReachPeriods - 1, std::numeric_limits<int>::max(),
                            std::numeric_limits<int>::min()}) {
                State s = h.state;
                (s.*a)[i] = far;
                EXPECT_TRUE(says(h.health.failure(s, 1, h.energy), "2^20 periods")) << i;
            }
        for (int edge : {kReachPeriods, -kReachPeriods}) {
            State s = h.state;
            s.imageX[i] = s.imageY[i] = edge;
            EXPECT_EQ(h.health.failure(s, 1, h.energy), "") << i;
        }
        State s = h.state;
        s.y[i] = -2.0 - 1e-9; // just below -h
        EXPECT_EQ(says(h.health.failure(s, 1, h.energy), "left the walled box"),
                  s.role[i] == Role::Bulk)
            << i;
    }
}

TEST(RunHealth, EnergyGrownBeyondTheWorkSuppliedNamesTheFastestDisk) {
    Healthy h;
    h.state.vx[h.bulk] = 5.0; // the fastest by far
    const std::string msg = h.health.failure(h.state, 9, {1.0 + 0.5 + 0.21, 1.0, 0.5});
    EXPECT_TRUE(says(msg, "total energy grew by")) << msg;
    EXPECT_TRUE(says(msg, "fastest disk id " + std::to_string(h.state.id[h.bulk]))) << msg;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(says(h.health.failure(h.state, 9, {nan, 1.0, 0.5}), "total energy grew"));
}

TEST(RunHealth, TheLikelyCauseIsDtOnlyWhenDtCouldBeToBlame) {
    Healthy h;
    EXPECT_TRUE(says(h.health.likelyCause(), "the time step is too large for this scene"));
    const RunHealth above(h.scene, h.scene.run.dt / 2, 2.0);
    EXPECT_TRUE(says(above.likelyCause(), "dt above the stability bound"));
    const Scene unquenched = parseScene("[packing]\nN0 = 64\nminimizer = \"none\"\n", "t.toml");
    const RunHealth raw(unquenched, 0.54, 2.0);
    EXPECT_TRUE(says(raw.likelyCause(), "the packing was not quenched")) << raw.likelyCause();
    EXPECT_TRUE(says(raw.likelyCause(), "whatever the time step"));
}

} // namespace
} // namespace granshear::test
