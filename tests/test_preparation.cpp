// Preparation of a packing (protocols/Preparation, MODEL.md §2): the split of the quench box into
// walls and bulk, `minimizer = "none"`, and the quench tolerance in units of ε.

#include "Support.hpp"

#include "protocols/Preparation.hpp"
#include "quench/Minimizer.hpp"
#include "quench/Placement.hpp"
#include "registry/EngineRegistry.hpp"
#include "scene/Scene.hpp"

#include <cmath>

namespace granshear::test {
namespace {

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

TEST(Preparation, TheQuenchToleranceIsInUnitsOfEpsilon) {
    // force_tolerance is in ε/σ and the unjammed pressure in ε/σ²: at ε = 1e-12 the random
    // placement (forces ~1e-12) used to pass as converged at once, and as unjammed.
    const PreparedPacking soft = preparePacking(
        parseScene("[packing]\nN0 = 64\nseed = 4\n[interaction]\nepsilon = 1e-12\n", "t"));
    const PreparedPacking unit = preparePacking(parseScene("[packing]\nN0 = 64\nseed = 4\n", "t"));
    EXPECT_TRUE(soft.quench.converged);
    EXPECT_GT(soft.quench.iterations, 10);
    EXPECT_FALSE(soft.diagnostics.unjammed);
    EXPECT_NEAR(soft.quench.energy / 1e-12, unit.quench.energy, 1e-6 * unit.quench.energy);
}

} // namespace
} // namespace granshear::test
