/// LAMMPS data files read as LAMMPS's read_data reads them (MODEL.md §2b): the box from its bounds,
/// ids in any order, optional velocities, foreign numberings of types; and every malformed or
/// self-contradicting file refused with its file, line and field.

#include "Support.hpp"
#include "io/DataFile.hpp"
#include "io/Sha256.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <unistd.h>

using namespace granshear;

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
    // The process id keeps ctest's parallel test processes apart.
    const auto path = (std::filesystem::temp_directory_path() /
                       ("granshear_df_" + std::to_string(::getpid()) + "_" + name))
                          .string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

/// A periodic file as LAMMPS's write_data would write it: no granshear comment, the box not at
/// the origin, atoms in shuffled id order with gaps, velocities in yet another order.
const char* kForeign = "LAMMPS data file via write_data, version 29 Sep 2021, timestep = 0\n"
                       "\n"
                       "4 atoms\n"
                       "2 atom types\n"
                       "\n"
                       "-3.5 3.5 xlo xhi\n"
                       "-1 6 ylo yhi\n"
                       "-0.5 0.5 zlo zhi\n"
                       "\n"
                       "Pair Coeffs # granular\n"
                       "\n"
                       "1 hooke 1 0.0375 tangential linear_nohistory 0 0 damping velocity\n"
                       "2 hooke 0.51 0.0375 tangential linear_nohistory 0 0 damping velocity\n"
                       "\n"
                       "Atoms # sphere\n"
                       "\n"
                       "40 2 1.4 0.696 -3 5 0 0 0 0\n"
                       "7 1 1 1.9098593171027443 0.25 0.5 0 1 -1 0\n"
                       "12 1 1 1.9098593171027443 4.0 2 0 0 0 0\n"
                       "3 2 1.4 0.696 1.0 0.5 0 0 0 0\n"
                       "\n"
                       "Velocities\n"
                       "\n"
                       "12 0.5 0 0 0 0 0\n"
                       "3 -0.25 0.125 0 0 0 0\n"
                       "40 0 1 0 0 0 0\n"
                       "7 1 2 0 0 0 0\n";

void expectRefused(const std::string& name, const std::string& text, const std::string& line,
                   const std::string& words, const TypeRoles& roles = TypeRoles::standard()) {
    const std::string path = writeTemp(name, text);
    try {
        readDataFile(path, nullptr, roles);
        ADD_FAILURE() << name << ": accepted";
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path + ":" + line + ":"), std::string::npos) << name << ": " << msg;
        EXPECT_NE(msg.find(words), std::string::npos) << name << ": " << msg;
    }
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto k = text.find(from);
    EXPECT_NE(k, std::string::npos) << from;
    return text.replace(k, from.size(), to);
}

} // namespace

TEST(DataFile, ReadsAForeignFileInIdOrderWithItsBoxAndIds) {
    PackingInfo info;
    const State s = readDataFile(writeTemp("foreign.data", kForeign), &info);
    ASSERT_EQ(s.size(), 4u);
    EXPECT_EQ(s.id, (std::vector<std::int64_t>{3, 7, 12, 40}));
    EXPECT_EQ(s.box.Lx, 7.0);
    EXPECT_EQ(s.box.Ly, 7.0);
    EXPECT_TRUE(s.box.periodicY);
    // Positions relative to (xlo, ylo); x = 4.0 lies beyond xhi and is wrapped, as LAMMPS does.
    EXPECT_EQ(s.x[0], 4.5);
    EXPECT_EQ(s.y[0], 1.5);
    EXPECT_EQ(s.x[2], 0.5);
    EXPECT_EQ(s.imageX[2], 1);
    EXPECT_EQ(s.imageX[1], 1);
    EXPECT_EQ(s.imageY[1], -1);
    EXPECT_EQ(s.vx[0], -0.25);
    EXPECT_EQ(s.vy[3], 1.0);
    EXPECT_EQ(s.diameter[3], 1.4);
    EXPECT_NEAR(s.mass[1], 1.0, 1e-15); // density 1/((4π/3)(1/2)³)
    EXPECT_FALSE(info.seed.has_value());
    EXPECT_EQ(info.N0, 4);
}

TEST(DataFile, AcceptsCrlfCommentsBlankLinesAndNoVelocities) {
    std::string text = kForeign;
    text = text.substr(0, text.find("Velocities"));
    std::string crlf;
    for (char c : text) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    crlf = replaced(crlf, "4 atoms", "4 atoms # counted\r\n");
    const PackingFile f = loadDataFile(writeTemp("crlf.data", crlf));
    EXPECT_FALSE(f.hasVelocities);
    EXPECT_EQ(f.state.vx, std::vector<double>(4, 0.0));
    EXPECT_EQ(f.state.id.back(), 40);
    EXPECT_EQ(f.sha256.size(), 64u);
}

TEST(DataFile, WalledWithoutTheCommentWhenBoundaryTypesArePresent) {
    // h = −ylo = 1.5, L_y = yhi − h = 8: the MODEL.md §2b rule for files without granshear's line.
    const std::string text = "title\n\n3 atoms\n6 atom types\n0 10 xlo xhi\n-1.5 9.5 ylo yhi\n\n"
                             "Atoms\n\n1 3 1 1.9 5 -1 0\n2 1 1 1.9 5 4 0\n3 6 1.4 0.7 5 9 0\n";
    PackingInfo info;
    const State s = readDataFile(writeTemp("walled.data", text), &info);
    EXPECT_FALSE(s.box.periodicY);
    EXPECT_EQ(s.box.Ly, 8.0);
    EXPECT_EQ(info.h, 1.5);
    EXPECT_EQ(s.role, (std::vector<Role>{Role::Bottom, Role::Bulk, Role::Top}));
    EXPECT_EQ(s.y[0], -1.0); // walled y keeps its frame: the bulk spans [0, L_y)
    // The same file with another numbering of types.
    const std::string other =
        replaced(replaced(text, "1 3 1 1.9", "1 2 1 1.9"), "3 6 1.4", "3 4 1.4");
    const State t = readDataFile(writeTemp("walled_roles.data", other), nullptr,
                                 TypeRoles::fromAssignments({"bulk=1", "bottom=2", "top=3,4"}));
    EXPECT_EQ(t.role, s.role);
    expectRefused("walled_unmapped.data", other, "12", "type 4 has no role",
                  TypeRoles::fromAssignments({"bulk=1", "bottom=2", "top=3"}));
    expectRefused("walled_ylo.data", replaced(text, "-1.5 9.5", "0 9.5"), "6", "ylo < 0");
    expectRefused("walled_outside.data", replaced(text, "5 9 0", "5 9.75 0"), "12",
                  "outside the walled box");
}

TEST(DataFile, TheCommentLineMustAgreeWithTheBox) {
    State s = test::randomState(40, 0.8, true, 1.0, 5);
    const PackingInfo info{36, 2.0, 0.8, 9};
    const std::string text = formatDataFile(s, info);
    char lx[64];
    std::snprintf(lx, sizeof lx, "Lx %.17g", s.box.Lx);
    expectRefused("lie.data", replaced(text, lx, "Lx 14.0"), "1", "says Lx 14");
    expectRefused("walls0.data", replaced(text, "walls 1", "walls 0"), "1", "walls 0");
    expectRefused("badseed.data", replaced(text, "seed 9", "seed 9x"), "1", "seed = '9x'");
}

TEST(DataFile, RefusesEveryMalformedClassNamingFileLineAndField) {
    const std::string t = kForeign;
    expectRefused("comma.data", replaced(t, "0.25 0.5 0 1 -1 0", "0,25 0.5 0 1 -1 0"), "18",
                  "x = '0,25' is not a number");
    expectRefused("suffix.data", replaced(t, "4.0 2 0", "9.35abc 2 0"), "19", "'9.35abc'");
    expectRefused("count.data", replaced(t, "4 atoms", "92.5 atoms"), "3", "not an integer");
    expectRefused("type.data", replaced(t, "12 1 1", "12 2.5 1"), "19", "type = '2.5'");
    expectRefused("typerange.data", replaced(t, "12 1 1", "12 3 1"), "19", "out of range 1..2");
    expectRefused("nan.data", replaced(t, "4.0 2 0", "nan 2 0"), "19", "must be finite");
    expectRefused("inf.data", replaced(t, "-0.25 0.125", "-0.25 inf"), "25", "vy");
    expectRefused("huge.data", replaced(t, "4 atoms", "4000000 atoms"), "3", "cannot fit");
    expectRefused("dup.data", replaced(t, "12 1 1", "7 1 1"), "19", "appears twice in Atoms");
    expectRefused("dupv.data", replaced(t, "12 0.5 0", "7 0.5 0"), "27", "twice in Velocities");
    expectRefused("missingv.data", t.substr(0, t.rfind("7 1 2")), "26",
                  "Velocities ends after 3 of 4");
    expectRefused("unknownv.data", replaced(t, "12 0.5 0", "13 0.5 0"), "24", "not in Atoms");
    expectRefused("short.data", t.substr(0, t.find("3 2 1.4 0.696 1.0")), "19",
                  "Atoms ends after 3 of 4");
    expectRefused("fields.data", replaced(t, "4.0 2 0 0 0 0", "4.0 2 0 0"), "19", "7 or 10 fields");
    expectRefused("z.data", replaced(t, "4.0 2 0", "4.0 2 0.5"), "19", "z must be 0");
    expectRefused("vz.data", replaced(t, "12 0.5 0 0", "12 0.5 0 1"), "24", "vz must be 0");
    expectRefused("tri.data",
                  replaced(t, "-0.5 0.5 zlo zhi\n", "-0.5 0.5 zlo zhi\n0 0 0 xy xz yz\n"), "9",
                  "triclinic");
    expectRefused("style.data", replaced(t, "Atoms # sphere", "Atoms # atomic"), "15",
                  "atom style 'atomic'");
    expectRefused("bonds.data", replaced(t, "2 atom types", "2 atom types\n3 bonds"), "5",
                  "disks only");
    expectRefused("masses.data", replaced(t, "Pair Coeffs # granular", "Masses"), "10", "Masses");
    expectRefused("box.data", replaced(t, "-3.5 3.5 xlo", "3.5 3.5 xlo"), "6", "xhi must be > xlo");
    expectRefused("neg.data", replaced(t, "12 1 1 1.9", "12 1 -1 1.9"), "19",
                  "diameter must be > 0");
    expectRefused("noatoms.data", "title\n\n2 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n", "5",
                  "no 'atoms' count");
    EXPECT_THROW(readDataFile(std::filesystem::temp_directory_path().string()),
                 std::invalid_argument);                            // a directory
    EXPECT_THROW(readDataFile("/dev/zero"), std::invalid_argument); // a device
}

TEST(DataFile, GranshearFilesRoundTripWithTheirIds) {
    State s = test::randomState(30, 0.8, false, 1.0, 2);
    for (std::size_t i = 0; i < s.size(); ++i) s.id[i] = static_cast<std::int64_t>(1000 - 3 * i);
    const std::string path = writeTemp("ids.data", formatDataFile(s, PackingInfo{30, 0, 0.8, 2}));
    const State t = readDataFile(path);
    // Read back in id order.
    for (std::size_t k = 0; k < t.size(); ++k) {
        const std::size_t i = s.size() - 1 - k;
        EXPECT_EQ(t.id[k], s.id[i]);
        EXPECT_EQ(t.x[k], s.x[i]);
        EXPECT_EQ(t.vy[k], s.vy[i]);
    }
}

TEST(DataFile, RefusesWhatAHostileReviewFound) {
    const std::string t = kForeign;
    // A periodic coordinate 1e17 box lengths away is a corrupt number, not a position.
    expectRefused("far.data", replaced(t, "4.0 2 0", "1e17 2 0"), "19", "2^20 box lengths");
    expectRefused("types.data", replaced(t, "2 atom types", "9223372036854775807 atom types"), "4",
                  "out of range 1..1000000");
    expectRefused("negatoms.data", replaced(t, "4 atoms", "-3 atoms"), "3", "at least 2");
    expectRefused("tinymass.data", replaced(t, "12 1 1 1.9", "12 1 1e-300 1.9"), "19",
                  "not a positive normal number");
    // A 5 MB field is quoted, not echoed.
    const std::string longField(5000000, '7');
    const std::string path = writeTemp("long.data", replaced(t, "4.0 2 0", longField + "x 2 0"));
    try {
        readDataFile(path);
        ADD_FAILURE() << "accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_LT(std::string(e.what()).size(), 300u);
    }
    State s = test::randomState(40, 0.8, true, 1.0, 5);
    long bulk = 0;
    for (Role r : s.role) bulk += r == Role::Bulk;
    const std::string text = formatDataFile(s, PackingInfo{bulk + 1, 2.0, 0.8, 9});
    expectRefused("n0.data", text, "1", "says N0 " + std::to_string(bulk + 1));
}

TEST(DataFile, WhatTheReaderAcceptsItWritesBackReadably) {
    // tests/fuzz/fuzz_data_file's invariant: a packing read is written (formatDataFile) to a
    // file the reader takes back. Three files broke it (corpus/fuzz_data_file/regress_*).
    const std::string t = kForeign;
    // Finite bounds, an infinite box: "Lx inf" could not be read back.
    expectRefused("infbox.data", replaced(t, "-3.5 3.5 xlo", "-1e308 1e308 xlo"), "6",
                  "xhi - xlo must be finite");
    expectRefused("infboxy.data", replaced(t, "-1 6 ylo", "-1e308 1e308 ylo"), "7",
                  "yhi - ylo must be finite");
    // x within 2^20 periods and ix near 2^20: folded, the image flag left the range read.
    expectRefused("farimage.data", replaced(t, "4.0 2 0 0 0 0", "7000000 2 0 1000000 0 0"), "19",
                  "atom id 12: its image flags");
    // A walled file's top disk at yhi, where L_y + h (the yhi written) rounds below yhi.
    const std::string walled = "title\n\n3 atoms\n6 atom types\n\n0 6 xlo xhi\n"
                               "-3.955 28.797 ylo yhi\n\nAtoms\n\n"
                               "1 3 1 1.9 0.5 -3.955 0\n2 1 1 1.9 1.5 10 0\n"
                               "3 5 1 1.9 2.5 28.797 0\n";
    const PackingFile f = parseDataFile(walled, "top.data");
    const PackingFile back = parseDataFile(formatDataFile(f.state, f.info), "written.data");
    EXPECT_EQ(back.state.y, f.state.y);
    EXPECT_EQ(back.state.box.Ly, f.state.box.Ly);
    // Bytes in memory read as the same bytes in a file.
    const PackingFile fromFile = loadDataFile(writeTemp("foreign.data", t));
    const PackingFile fromBytes = parseDataFile(t, "foreign.data");
    EXPECT_EQ(fromBytes.state.x, fromFile.state.x);
    EXPECT_EQ(fromBytes.state.id, fromFile.state.id);
    EXPECT_EQ(fromBytes.sha256, fromFile.sha256);
}

TEST(DataFile, GranshearFilesReadTheirMassesBackBitForBit) {
    // Disks of diameter 1.05 and masses 1 and 0.7: ρ = m/((4π/3) r³) written with 17 digits and
    // multiplied back gives m only to an ulp or two (1 comes back as 1 − 2^-53 at d = 1.05), so
    // the comment line records each type's mass and the reader takes it from there.
    State s = test::randomState(40, 0.8, true, 1.0, 5);
    for (std::size_t i = 0; i < s.size(); ++i) {
        const bool large = s.diameter[i] != 1.0;
        s.diameter[i] = large ? 1.05 : 1.0;
        s.mass[i] = large ? 1.0 : 0.7;
    }
    const long bulk = std::count(s.role.begin(), s.role.end(), Role::Bulk);
    const std::string text = formatDataFile(s, PackingInfo{bulk, 2.0, 0.8, 9});
    const std::string first = text.substr(0, text.find('\n'));
    EXPECT_NE(first.find(" mass1 0.69999999999999996 mass2 1 mass3 "), std::string::npos) << first;
    EXPECT_EQ(readDataFile(writeTemp("masses.data", text)).mass, s.mass);

    // The density formula's masses, as read from files without them (older granshear versions,
    // other codes): within a few ulp, and not all exact.
    const double ulps4 = 4.0 * std::numeric_limits<double>::epsilon();
    std::string old = text;
    old.erase(old.find(" mass1"), old.find('\n') - old.find(" mass1"));
    const State u = readDataFile(writeTemp("masses_old.data", old));
    bool anyOff = false;
    for (std::size_t i = 0; i < s.size(); ++i) {
        EXPECT_NEAR(u.mass[i], s.mass[i], ulps4 * s.mass[i]) << "disk " << i;
        anyOff = anyOff || u.mass[i] != s.mass[i];
    }
    EXPECT_TRUE(anyOff) << "the formula gives every mass back exactly: this test shows nothing";

    // A recorded mass the densities contradict, or of a type the file has not, is refused.
    const auto lineOf = [&](const std::string& needle) {
        return std::to_string(1 + std::count(text.begin(), text.begin() + text.find(needle), '\n'));
    };
    expectRefused("mass_lie.data", replaced(text, "mass2 1 ", "mass2 1.0000000001 "),
                  lineOf(" 2 1.05 "), "density = ");
    expectRefused("mass_type.data", replaced(text, "mass2 1 ", "mass2 1 mass9 1 "), "1",
                  "mass9: type 9 is out of range 1..6");
    expectRefused("mass_sign.data", replaced(text, "mass2 1 ", "mass2 -1 "), "1",
                  "mass2 must be a positive normal number");

    // A type whose disks differ in mass (a state read from another code) records none and is
    // read back by the formula.
    State mixed = s;
    for (std::size_t i = 0; i < mixed.size(); ++i)
        if (mixed.role[i] == Role::Bulk && mixed.diameter[i] == 1.0) {
            mixed.mass[i] = 0.8; // one type-1 disk
            break;
        }
    const std::string m = formatDataFile(mixed, PackingInfo{bulk, 2.0, 0.8, 9});
    EXPECT_EQ(m.substr(0, m.find('\n')).find(" mass1 "), std::string::npos);
    EXPECT_NE(m.substr(0, m.find('\n')).find(" mass2 1 "), std::string::npos);
    const State v = readDataFile(writeTemp("masses_mixed.data", m));
    for (std::size_t i = 0; i < s.size(); ++i)
        EXPECT_NEAR(v.mass[i], mixed.mass[i], ulps4 * mixed.mass[i]);
}

TEST(DataFile, AFileOfManyPiecesReadsAsItsBytesInMemory) {
    // 40,000 disks, CRLF line ends and ids in reverse: about 3 MiB, so the 1 MiB pieces of the
    // reader split lines (and CR from LF) at arbitrary places.
    std::string t = "big\n\n40000 atoms\n2 atom types\n0 400 xlo xhi\n0 100 ylo yhi\n\n"
                    "Atoms # sphere\n\n";
    for (int k = 40000; k >= 1; --k)
        t += std::to_string(k) + " " + std::to_string(1 + k % 2) + " 1 1.9098593171027440 " +
             std::to_string((k % 400) + 0.25) + " " + std::to_string((k / 400) + 0.5) + " 0\r\n";
    t += "\r\nVelocities\r\n\r\n";
    for (int k = 1; k <= 40000; ++k) t += std::to_string(k) + " 0.5 -0.25 0 0 0 0\r\n";
    const PackingFile fromFile = loadDataFile(writeTemp("pieces.data", t));
    const PackingFile fromBytes = parseDataFile(t, "pieces.data");
    EXPECT_EQ(fromFile.state.x, fromBytes.state.x);
    EXPECT_EQ(fromFile.state.y, fromBytes.state.y);
    EXPECT_EQ(fromFile.state.id.front(), 1);
    EXPECT_EQ(fromFile.state.vy, std::vector<double>(40000, -0.25));
    EXPECT_EQ(fromFile.sha256, sha256(t));
    // A repeated id is named at its second line, the first repeat in the file.
    std::string dup = replaced(t, "\r\n39000 ", "\r\n17 ");
    dup = replaced(dup, "\r\n30000 ", "\r\n5 ");
    expectRefused("pieces_dup.data", dup, std::to_string(10 + 40000 - 17),
                  "atom id 17 appears twice in Atoms (line " + std::to_string(10 + 40000 - 39000));
}

TEST(DataFile, RoundTripsBitForBit) {
    State s = test::randomState(60, 0.9, true, 1.0, 3, 0.1, 0.02);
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
    writeDataFile(path, test::randomState(10, 0.5, false, 1.0, 1), PackingInfo{10, 0.0, 0.5, 1});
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
    State s = test::randomState(10, 0.5, false, 1.0, 1);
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
