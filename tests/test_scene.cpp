// Scene files (scene/Scene, MODEL.md §2): the paper's defaults, and refusals that name the key
// and its range.

#include "Support.hpp"

#include "scene/Scene.hpp"

namespace granshear::test {
namespace {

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

TEST(Scene, RunKeysSetTheEngineOptions) {
    using Loop = EngineOptions::PairTest;
    const Scene plain = parseScene("", "t");
    EXPECT_EQ(plain.run.engineOptions().pairTest, Loop::Auto);
    EXPECT_EQ(plain.run.engineOptions().skin, EngineOptions{}.skin);
    for (auto [text, loop] : {std::pair{"branch", Loop::Branch}, {"weigh", Loop::Weigh}}) {
        const Scene sc =
            parseScene(std::string("[run]\nskin = 0.125\npair_loop = \"") + text + "\"\n", "t");
        EXPECT_EQ(sc.run.engineOptions().pairTest, loop) << text;
        EXPECT_EQ(sc.run.engineOptions().skin, 0.125);
    }
    expectRefusal("[run]\npair_loop = \"fast\"\n", "pair_loop");
    using Set = EngineOptions::Instructions;
    EXPECT_EQ(plain.run.engineOptions().instructions, Set::Auto);
    for (auto [text, set] : {std::pair{"baseline", Set::Baseline}, {"avx2", Set::Avx2}})
        EXPECT_EQ(parseScene(std::string("[run]\ninstructions = \"") + text + "\"\n", "t")
                      .run.engineOptions()
                      .instructions,
                  set)
            << text;
    expectRefusal("[run]\ninstructions = \"sse9\"\n", "instructions");
}

} // namespace
} // namespace granshear::test
