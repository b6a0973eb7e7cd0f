// Outputs that grow as a run goes (io/StreamedFile): appended whole records held in a buffer,
// written out past 1 MiB and at every sync (the checkpoint), the file's length as the
// checkpoint records it; a resume cuts the file back to that length and refuses one cut shorter;
// symlinks are never followed and a full device is named as such.

#include "Support.hpp"
#include "io/StreamedFile.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <sys/stat.h>

namespace granshear {
namespace {

namespace fs = std::filesystem;

/// Runs f, which must throw std::runtime_error mentioning every one of `parts`.
template <class F>
void expectRuntimeError(F f, std::initializer_list<std::string> parts) {
    try {
        f();
        ADD_FAILURE() << "no error";
    } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
    }
}

TEST(StreamedFile, AppendsAreBufferedUntilSync) {
    const fs::path p = test::freshTestDirectory("streamed") / "timeseries.csv";
    StreamedFile f;
    EXPECT_FALSE(f.isOpen());
    f.create(p.string());
    EXPECT_TRUE(f.isOpen());
    EXPECT_EQ(f.length(), 0u);
    f.append("a,b\n");
    f.append("1,2\n");
    EXPECT_EQ(f.length(), 8u);
    EXPECT_EQ(fs::file_size(p), 0u); // still in the buffer
    EXPECT_EQ(f.sync(), 8u);
    EXPECT_EQ(test::readFile(p), "a,b\n1,2\n");
    EXPECT_EQ(f.length(), 8u);
    f.append("3,4\n");
    EXPECT_EQ(f.sync(), 12u);
    EXPECT_EQ(test::readFile(p), "a,b\n1,2\n3,4\n");
}

TEST(StreamedFile, TheBufferIsWrittenOutPastOneMebibyte) {
    const fs::path p = test::freshTestDirectory("streamed") / "dump.lammpstrj";
    StreamedFile f;
    f.create(p.string());
    const std::string record(1000, 'x');
    std::uint64_t total = 0;
    while (total < (std::uint64_t{1} << 20) - record.size()) {
        f.append(record);
        total += record.size();
    }
    EXPECT_EQ(fs::file_size(p), 0u);
    f.append(record); // passes 1 MiB: all of it goes out, no sync needed
    total += record.size();
    EXPECT_EQ(fs::file_size(p), total);
    EXPECT_EQ(f.length(), total);
}

TEST(StreamedFile, TheDestructorWritesWhatIsBuffered) {
    const fs::path p = test::freshTestDirectory("streamed") / "timeseries.csv";
    {
        StreamedFile f;
        f.create(p.string());
        f.append("kept\n");
    }
    EXPECT_EQ(test::readFile(p), "kept\n");
}

TEST(StreamedFile, CreateEmptiesAnExistingFile) {
    const fs::path p = test::freshTestDirectory("streamed") / "timeseries.csv";
    test::writeFile(p, "an older run's rows\n");
    StreamedFile f;
    f.create(p.string());
    EXPECT_EQ(fs::file_size(p), 0u);
    f.append("new\n");
    f.sync();
    EXPECT_EQ(test::readFile(p), "new\n");
}

TEST(StreamedFile, CreateRefusesASymlinkAndAMissingDirectory) {
    const fs::path dir = test::freshTestDirectory("streamed");
    test::writeFile(dir / "victim", "untouched\n");
    fs::create_symlink(dir / "victim", dir / "link");
    StreamedFile f;
    expectRuntimeError([&] { f.create((dir / "link").string()); },
                       {"cannot create", (dir / "link").string()});
    EXPECT_EQ(test::readFile(dir / "victim"), "untouched\n");
    StreamedFile g;
    expectRuntimeError([&] { g.create((dir / "no" / "such.csv").string()); },
                       {"cannot create", (dir / "no" / "such.csv").string()});
    EXPECT_FALSE(g.isOpen());
}

TEST(StreamedFile, ResumeCutsBackToTheCheckpointLength) {
    const fs::path p = test::freshTestDirectory("streamed") / "timeseries.csv";
    std::uint64_t checkpoint = 0;
    {
        StreamedFile f;
        f.create(p.string());
        f.append("row 1\nrow 2\n");
        checkpoint = f.sync();
        f.append("row 3 written after the checkpoint\n");
        f.sync();
        f.append("row 4, half wri"); // a killed run's partial record
    }
    ASSERT_EQ(checkpoint, 12u);
    ASSERT_GT(fs::file_size(p), checkpoint);
    StreamedFile resumed;
    resumed.resumeAt(p.string(), checkpoint);
    EXPECT_EQ(resumed.length(), checkpoint);
    EXPECT_EQ(test::readFile(p), "row 1\nrow 2\n");
    resumed.append("row 3\n");
    EXPECT_EQ(resumed.sync(), 18u);
    EXPECT_EQ(test::readFile(p), "row 1\nrow 2\nrow 3\n");
}

TEST(StreamedFile, ResumeAtTheWholeLengthOrZeroKeepsOrEmpties) {
    const fs::path p = test::freshTestDirectory("streamed") / "timeseries.csv";
    test::writeFile(p, "abc\n");
    {
        StreamedFile f;
        f.resumeAt(p.string(), 4);
        f.append("def\n");
    }
    EXPECT_EQ(test::readFile(p), "abc\ndef\n");
    StreamedFile g;
    g.resumeAt(p.string(), 0);
    EXPECT_EQ(fs::file_size(p), 0u);
    EXPECT_EQ(g.length(), 0u);
}

TEST(StreamedFile, ResumeRefusesAFileCutShorterThanTheCheckpoint) {
    const fs::path p = test::freshTestDirectory("streamed") / "timeseries.csv";
    test::writeFile(p, "row 1\n");
    StreamedFile f;
    expectRuntimeError([&] { f.resumeAt(p.string(), 7); },
                       {p.string(), "shorter than at the checkpoint (7 bytes)"});
    EXPECT_EQ(test::readFile(p), "row 1\n"); // refused, not cut or extended
}

TEST(StreamedFile, ResumeRefusesAMissingFileAndASymlink) {
    const fs::path dir = test::freshTestDirectory("streamed");
    StreamedFile f;
    expectRuntimeError([&] { f.resumeAt((dir / "gone.csv").string(), 0); },
                       {"cannot reopen", (dir / "gone.csv").string()});
    test::writeFile(dir / "victim", "untouched\n");
    fs::create_symlink(dir / "victim", dir / "link");
    StreamedFile g;
    expectRuntimeError([&] { g.resumeAt((dir / "link").string(), 0); }, {(dir / "link").string()});
    EXPECT_EQ(test::readFile(dir / "victim"), "untouched\n");
}

TEST(StreamedFile, AResumeWithTheRecordedChecksumContinuesIt) {
    const fs::path dir = test::freshTestDirectory("streamed");
    StreamedFile whole;
    whole.create((dir / "whole.csv").string());
    whole.append("row 1\nrow 2\n");
    whole.append("row 3\n");
    whole.sync();
    std::uint64_t length = 0, sum = 0;
    {
        StreamedFile first;
        first.create((dir / "resumed.csv").string());
        first.append("row 1\nrow 2\n");
        length = first.sync();
        sum = first.checksum();
        first.append("dropped\n");
    }
    StreamedFile resumed;
    resumed.resumeAt((dir / "resumed.csv").string(), length, sum);
    EXPECT_EQ(resumed.checksum(), sum);
    resumed.append("row 3\n");
    resumed.sync();
    EXPECT_EQ(test::readFile(dir / "resumed.csv"), test::readFile(dir / "whole.csv"));
    EXPECT_EQ(resumed.checksum(), whole.checksum());
    EXPECT_NE(sum, whole.checksum());
}

TEST(StreamedFile, ResumeRefusesBytesChangedAtTheSameLength) {
    const fs::path p = test::freshTestDirectory("streamed") / "timeseries.csv";
    std::uint64_t length = 0, sum = 0;
    {
        StreamedFile f;
        f.create(p.string());
        f.append("1,2\n3,4\n");
        length = f.sync();
        sum = f.checksum();
    }
    test::writeFile(p, "1,2\n3,5\nlater\n"); // one digit changed before the checkpoint length
    StreamedFile g;
    expectRuntimeError([&] { g.resumeAt(p.string(), length, sum); },
                       {p.string(), "are not those the checkpoint recorded"});
    EXPECT_FALSE(g.isOpen());
    EXPECT_EQ(test::readFile(p), "1,2\n3,5\nlater\n"); // refused before cutting
    // Without a checksum the same file is only cut back.
    StreamedFile h;
    h.resumeAt(p.string(), length);
    EXPECT_EQ(test::readFile(p), "1,2\n3,5\n");
}

TEST(StreamedFile, ResumeRefusesAHardLinkedFileAndADirectory) {
    const fs::path dir = test::freshTestDirectory("streamed");
    test::writeFile(dir / "timeseries.csv", "row\n");
    fs::create_hard_link(dir / "timeseries.csv", dir / "elsewhere.csv");
    StreamedFile f;
    expectRuntimeError([&] { f.resumeAt((dir / "timeseries.csv").string(), 4); },
                       {(dir / "timeseries.csv").string(), "2 hard links"});
    EXPECT_EQ(test::readFile(dir / "elsewhere.csv"), "row\n");
    fs::create_directory(dir / "sub");
    StreamedFile g;
    expectRuntimeError([&] { g.resumeAt((dir / "sub").string(), 0); }, {(dir / "sub").string()});
}

TEST(StreamedFile, ADigestOfAFifoIsRefusedNotWaitedOn) {
    // A FIFO in an output's place: open() without O_NONBLOCK waited forever for a writer (a
    // --resume of a finished run hung).
    const fs::path dir = test::freshTestDirectory("streamed");
    const std::string fifo = (dir / "timeseries.csv").string();
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
    expectRuntimeError([&] { digestOfFile(fifo); }, {fifo, "not a readable regular file"});
}

TEST(StreamedFile, AFullDeviceIsNamedAtSync) {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
    StreamedFile f;
    f.create("/dev/full");
    f.append("row\n"); // buffered: nothing written yet
    EXPECT_EQ(f.length(), 4u);
    expectRuntimeError([&] { f.sync(); },
                       {"cannot write /dev/full", "disk full: free space and --resume"});
    // Nothing was counted as written.
    EXPECT_EQ(f.length(), 4u);
}

TEST(StreamedFile, AFullDeviceIsNamedWhenTheBufferOverflows) {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
    StreamedFile f;
    f.create("/dev/full");
    expectRuntimeError([&] { f.append(std::string((std::size_t{1} << 20) + 1, 'x')); },
                       {"cannot write /dev/full", "disk full"});
}

} // namespace
} // namespace granshear
