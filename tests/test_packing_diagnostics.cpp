// What a quench reports of its packing (observe/PackingDiagnostics, MODEL.md §2), on every engine:
// rattlers removed repeatedly, boundary disks never rattlers, z over the disks that remain.

#include "Support.hpp"

#include "observe/PackingDiagnostics.hpp"

namespace granshear::test {
namespace {

template <typename Kind>
class Rattlers : public ::testing::Test {
protected:
    std::unique_ptr<Engine> engine = Kind::make();
};
TYPED_TEST_SUITE(Rattlers, EngineKinds, EngineKindNames);

TYPED_TEST(Rattlers, AreRemovedUntilNoneIsLeft) {
    // Small disks (σ = 1): a square A B C D of side 0.5, all six pairs touching (3 contacts
    // each); E below A and B touching both; F below E touching E only. F (1 contact) is a
    // rattler; without it E keeps 2, so E is one too (one pass would miss it); without E, A B C D
    // keep 3 contacts each. A lone disk G touches nothing.
    State s;
    s.box = Box{12.0, 12.0, true};
    for (auto [x, y] : {std::pair{5.0, 5.0},
                        {5.5, 5.0},
                        {5.0, 5.5},
                        {5.5, 5.5},
                        {5.25, 4.2},
                        {5.25, 3.3},
                        {10.0, 10.0}})
        s.addDisk(x, y, 1.0);
    const Result r = evaluateAll(*this->engine, s); // prepares the engine for s
    ASSERT_EQ(r.contacts, (std::vector<int>{4, 4, 3, 3, 3, 1, 0}));
    const PackingDiagnostics d = diagnosePacking(*this->engine, s);
    EXPECT_EQ(d.rattlers, 3);                                  // F, E, G
    EXPECT_EQ(d.contactNumber, (3.0 + 3.0 + 3.0 + 3.0) / 4.0); // E's contacts with A, B dropped
    EXPECT_FALSE(d.unjammed);

    // The same with F a bottom boundary disk: held in place, it is no rattler and E keeps its
    // 3 contacts (A, B, F).
    s.box.periodicY = false;
    s.role[5] = Role::Bottom;
    this->engine->prepare(s, Interaction{});
    const PackingDiagnostics w = diagnosePacking(*this->engine, s);
    EXPECT_EQ(w.rattlers, 1); // G
    EXPECT_EQ(w.contactNumber, (4.0 + 4.0 + 3.0 + 3.0 + 3.0) / 5.0);
}

} // namespace
} // namespace granshear::test
