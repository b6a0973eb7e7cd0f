// The ownership of a run directory (io/RunDirectory): a new run takes only a missing or empty one,
// markers are never written through symbolic links, overwrite clears only granshear's own files,
// one owner at a time, resume needs a granshear run directory.

#include "io/RunDirectory.hpp"
#include "protocols/ShearRun.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace granshear {
namespace {

namespace fs = std::filesystem;

class RunDirectoryTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir = (fs::temp_directory_path() /
               ("granshear_rundir_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name())))
                  .string();
        fs::remove_all(dir);
    }
    void TearDown() override { fs::remove_all(dir); }
    void put(const std::string& name) { std::ofstream(fs::path(dir) / name) << "x\n"; }
    std::string refusal(RunDirectory::Claim claim) {
        try {
            RunDirectory d(dir, claim, runOutputs());
        } catch (const std::invalid_argument& e) {
            return e.what();
        }
        return {};
    }
    std::string dir;
};

TEST_F(RunDirectoryTest, ANewRunTakesOnlyAMissingOrEmptyDirectory) {
    EXPECT_EQ(refusal(RunDirectory::Claim::New), "");
    EXPECT_TRUE(fs::exists(fs::path(dir) / RunDirectory::kMarker));
    EXPECT_EQ(refusal(RunDirectory::Claim::New), ""); // only its marker: still empty
    put("summary.json");
    EXPECT_NE(refusal(RunDirectory::Claim::New).find("is not empty"), std::string::npos);
    // A refused claim of a directory that is not granshear's leaves no marker in it, so that a
    // later --overwrite cannot take the directory for a run's.
    fs::remove_all(dir);
    fs::create_directories(dir);
    put("summary.json");
    EXPECT_NE(refusal(RunDirectory::Claim::New).find("not a granshear run directory"),
              std::string::npos);
    EXPECT_FALSE(fs::exists(fs::path(dir) / RunDirectory::kMarker));
    EXPECT_NE(refusal(RunDirectory::Claim::Overwrite).find("not a granshear run directory"),
              std::string::npos);
}

TEST_F(RunDirectoryTest, AMarkerThatIsASymbolicLinkIsNeverWrittenThrough) {
    fs::create_directories(dir);
    const fs::path victim = fs::path(dir).parent_path() / "granshear_rundir_victim";
    std::ofstream(victim) << "data\n";
    fs::create_symlink(victim, fs::path(dir) / RunDirectory::kMarker);
    EXPECT_NE(refusal(RunDirectory::Claim::New).find("not a regular file"), std::string::npos);
    EXPECT_NE(refusal(RunDirectory::Claim::Overwrite).find("not a regular file"),
              std::string::npos);
    std::ifstream in(victim);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "data");
    fs::remove(victim);
}

TEST_F(RunDirectoryTest, AnInputInsideTheDirectoryIsRefused) {
    { const RunDirectory made(dir, RunDirectory::Claim::New, runOutputs()); }
    put("final.data");
    const std::string input = (fs::path(dir) / "final.data").string();
    try {
        RunDirectory d(dir, RunDirectory::Claim::Overwrite, runOutputs(), {"", input});
        ADD_FAILURE() << "claimed";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("holds the input"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(fs::exists(input));
}

TEST_F(RunDirectoryTest, OverwriteClearsOnlyGranshearsOwnFiles) {
    fs::create_directories(dir);
    put("notes.txt");
    EXPECT_NE(refusal(RunDirectory::Claim::Overwrite).find("not a granshear run directory"),
              std::string::npos);
    EXPECT_FALSE(fs::exists(fs::path(dir) / RunDirectory::kMarker)); // none left in passing
    fs::remove(fs::path(dir) / "notes.txt");
    EXPECT_EQ(refusal(RunDirectory::Claim::New), "");
    put("checkpoint.txt");
    put("dump.lammpstrj");
    put(".summary.json.Ab12Cd"); // a temporary of a killed atomic write
    {
        RunDirectory d(dir, RunDirectory::Claim::Overwrite, runOutputs());
        // Nothing is removed until the run is about to write (a refusal or an interrupt in
        // between leaves the previous run whole).
        EXPECT_TRUE(fs::exists(fs::path(dir) / "checkpoint.txt"));
        d.clearStaleOutputs();
    }
    EXPECT_FALSE(fs::exists(fs::path(dir) / "checkpoint.txt"));
    EXPECT_FALSE(fs::exists(fs::path(dir) / "dump.lammpstrj"));
    EXPECT_FALSE(fs::exists(fs::path(dir) / ".summary.json.Ab12Cd"));
    put("checkpoint.txt");
    put("mine.csv");
    EXPECT_NE(refusal(RunDirectory::Claim::Overwrite).find("did not write (mine.csv)"),
              std::string::npos);
    EXPECT_TRUE(fs::exists(fs::path(dir) / "checkpoint.txt")); // nothing removed
}

TEST_F(RunDirectoryTest, OneOwnerAtATime) {
    const RunDirectory first(dir, RunDirectory::Claim::New, runOutputs());
    EXPECT_NE(refusal(RunDirectory::Claim::Resume).find("in use by another granshear process"),
              std::string::npos);
    EXPECT_NE(refusal(RunDirectory::Claim::Overwrite).find("in use"), std::string::npos);
}

TEST_F(RunDirectoryTest, ResumeNeedsAGranshearRunDirectory) {
    EXPECT_NE(refusal(RunDirectory::Claim::Resume).find("does not exist"), std::string::npos);
    fs::create_directories(dir);
    EXPECT_NE(refusal(RunDirectory::Claim::Resume).find("not a granshear run directory"),
              std::string::npos);
    { const RunDirectory made(dir, RunDirectory::Claim::New, runOutputs()); }
    EXPECT_EQ(refusal(RunDirectory::Claim::Resume), "");
    fs::remove_all(dir);
    std::ofstream(dir) << "a file\n";
    EXPECT_NE(refusal(RunDirectory::Claim::New).find("is not a directory"), std::string::npos);
    fs::remove(dir);
}

} // namespace
} // namespace granshear
