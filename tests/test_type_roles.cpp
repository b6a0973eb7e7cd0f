// Which LAMMPS atom types are bulk, bottom and top disks (io/TypeRoles): MODEL.md §2b's standard
// numbering, `--role role=type,...` assignments and every way they are refused (naming the text
// and why), and the types granshear writes.

#include "io/TypeRoles.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace granshear {
namespace {

/// fromAssignments refuses `assignments`, naming `text` (the bad assignment) and `why`.
void expectRefused(const std::vector<std::string>& assignments, const std::string& text,
                   const std::string& why) {
    try {
        const TypeRoles t = TypeRoles::fromAssignments(assignments);
        ADD_FAILURE() << "accepted '" << text << "' as " << t.describe();
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("--role '" + text + "'"), std::string::npos) << msg;
        EXPECT_NE(msg.find(why), std::string::npos) << msg;
        EXPECT_NE(msg.find("expected role=type"), std::string::npos) << msg;
    }
}

TEST(TypeRoles, StandardIsModelSection2b) {
    const TypeRoles t = TypeRoles::standard();
    EXPECT_EQ(t.roleOf(1), Role::Bulk);
    EXPECT_EQ(t.roleOf(2), Role::Bulk);
    EXPECT_EQ(t.roleOf(3), Role::Bottom);
    EXPECT_EQ(t.roleOf(4), Role::Bottom);
    EXPECT_EQ(t.roleOf(5), Role::Top);
    EXPECT_EQ(t.roleOf(6), Role::Top);
    EXPECT_FALSE(t.roleOf(0));
    EXPECT_FALSE(t.roleOf(7));
    EXPECT_FALSE(t.roleOf(-1));
    EXPECT_EQ(t.describe(), "bulk=1,2 bottom=3,4 top=5,6");
}

TEST(TypeRoles, AssignmentsGiveTheirTypesAndNoOthers) {
    const TypeRoles t = TypeRoles::fromAssignments({"top=4", "bulk=2,1", "bottom=3"});
    EXPECT_EQ(t.roleOf(1), Role::Bulk);
    EXPECT_EQ(t.roleOf(2), Role::Bulk);
    EXPECT_EQ(t.roleOf(3), Role::Bottom);
    EXPECT_EQ(t.roleOf(4), Role::Top);
    EXPECT_FALSE(t.roleOf(5));
    EXPECT_FALSE(t.roleOf(6));
    // Described in role order, types ascending, whatever the order given.
    EXPECT_EQ(t.describe(), "bulk=1,2 bottom=3 top=4");
    // Roles may be left out, and a role may be given in several assignments.
    const TypeRoles split = TypeRoles::fromAssignments({"bulk=7", "bulk=9"});
    EXPECT_EQ(split.describe(), "bulk=7,9");
    EXPECT_FALSE(split.roleOf(8));
    EXPECT_EQ(TypeRoles::fromAssignments({}).describe(), "");
    EXPECT_FALSE(TypeRoles::fromAssignments({}).roleOf(1));
    // The largest long is a type like any other.
    EXPECT_EQ(TypeRoles::fromAssignments({"top=9223372036854775807"}).roleOf(9223372036854775807L),
              Role::Top);
}

TEST(TypeRoles, RefusesAnAssignmentWithoutEquals) {
    expectRefused({"bulk"}, "bulk", "no '='");
    expectRefused({"bulk=1", "top:5"}, "top:5", "no '='");
    expectRefused({""}, "", "no '='");
}

TEST(TypeRoles, RefusesAnUnknownRole) {
    expectRefused({"middle=1"}, "middle=1", "unknown role 'middle'");
    expectRefused({"Bulk=1"}, "Bulk=1", "unknown role 'Bulk'");
    expectRefused({" bulk=1"}, " bulk=1", "unknown role ' bulk'");
    expectRefused({"=1"}, "=1", "unknown role ''");
}

TEST(TypeRoles, RefusesNoTypes) {
    expectRefused({"bulk="}, "bulk=", "no types");
}

TEST(TypeRoles, RefusesATypeThatIsNoIntegerAtLeastOne) {
    for (const char* item : {"0", "-1", "1.5", "x", "1x", " 1", "1 ", "+1", "0x2"})
        expectRefused({std::string("bulk=") + item}, std::string("bulk=") + item,
                      std::string("type '") + item + "' is not an integer");
    expectRefused({"bulk=,1"}, "bulk=,1", "type '' is not an integer");
    expectRefused({"bulk=1,,2"}, "bulk=1,,2", "type '' is not an integer");
    // Beyond a long: from_chars' overflow is refused, not wrapped.
    expectRefused({"bulk=99999999999999999999"}, "bulk=99999999999999999999",
                  "type '99999999999999999999' is not an integer");
}

TEST(TypeRoles, RefusesATrailingComma) {
    expectRefused({"bulk=1,"}, "bulk=1,", "a trailing comma");
}

TEST(TypeRoles, RefusesATypeGivenTwice) {
    expectRefused({"bulk=1,1"}, "bulk=1,1", "type 1 is given twice");
    expectRefused({"bulk=1,2", "top=2"}, "top=2", "type 2 is given twice");
    expectRefused({"bulk=3", "bulk=3"}, "bulk=3", "type 3 is given twice");
}

TEST(TypeRoles, StandardTypeIsModelSection2b) {
    EXPECT_EQ(standardType(Role::Bulk, false), 1);
    EXPECT_EQ(standardType(Role::Bulk, true), 2);
    EXPECT_EQ(standardType(Role::Bottom, false), 3);
    EXPECT_EQ(standardType(Role::Bottom, true), 4);
    EXPECT_EQ(standardType(Role::Top, false), 5);
    EXPECT_EQ(standardType(Role::Top, true), 6);
    // Written files read back with the standard roles.
    for (Role r : {Role::Bulk, Role::Bottom, Role::Top})
        for (bool large : {false, true})
            EXPECT_EQ(TypeRoles::standard().roleOf(standardType(r, large)), r);
}

} // namespace
} // namespace granshear
