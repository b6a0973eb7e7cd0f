// Whole-file outputs (io/AtomicFile): written to a hidden temporary beside the target and renamed
// over it, so a failure leaves the old file and no temporary; output paths checked before any
// work (a directory, a symlink, a device, the input itself, a missing directory); "-" is
// standard output; write failures say disk full or file-size limit.

#include "Support.hpp"
#include "io/AtomicFile.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <sys/resource.h>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>
#include <vector>

namespace granshear {
namespace {

namespace fs = std::filesystem;

/// The names in dir (temporaries are hidden: ".name.XXXXXX").
std::vector<std::string> namesIn(const fs::path& dir) {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
}

template <class E, class F>
void expectError(F f, std::initializer_list<std::string> parts) {
    try {
        f();
        ADD_FAILURE() << "no error";
    } catch (const E& e) {
        const std::string msg = e.what();
        for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
    }
}

void expectRefusedOutput(const std::string& path, const std::vector<std::string>& inputs,
                         const std::string& why) {
    expectError<std::invalid_argument>([&] { checkOutputPath(path, inputs); },
                                       {"output " + path + ": ", why});
}

TEST(AtomicFile, WritesANewFileAndReplacesAnOldOne) {
    const fs::path dir = test::freshTestDirectory("atomic");
    const fs::path p = dir / "summary.json";
    writeFileAtomically(p.string(), "first\n");
    EXPECT_EQ(test::readFile(p), "first\n");
    writeFileAtomically(p.string(), "second\n");
    EXPECT_EQ(test::readFile(p), "second\n");
    struct stat st {};
    ASSERT_EQ(::stat(p.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0644u);
    EXPECT_EQ(namesIn(dir), std::vector<std::string>{"summary.json"}); // no temporary left
}

TEST(AtomicFile, PiecesAreWrittenInOrder) {
    const fs::path dir = test::freshTestDirectory("atomic");
    const fs::path p = dir / "dump.data";
    writeFileAtomically(p.string(), [](const TextSink& put) {
        for (int k = 0; k < 1000; ++k) put(std::to_string(k) + "\n");
    });
    std::string want;
    for (int k = 0; k < 1000; ++k) want += std::to_string(k) + "\n";
    EXPECT_EQ(test::readFile(p), want);
    EXPECT_EQ(namesIn(dir), std::vector<std::string>{"dump.data"});
}

TEST(AtomicFile, AProducerThatThrowsLeavesTheOldFile) {
    const fs::path dir = test::freshTestDirectory("atomic");
    const fs::path p = dir / "summary.json";
    test::writeFile(p, "old\n");
    EXPECT_THROW(writeFileAtomically(p.string(),
                                     [](const TextSink& put) {
                                         put("half of the new");
                                         throw std::logic_error("the producer failed");
                                     }),
                 std::logic_error);
    EXPECT_EQ(test::readFile(p), "old\n");
    EXPECT_EQ(namesIn(dir), std::vector<std::string>{"summary.json"});
}

TEST(AtomicFile, ADiskFullFailureIsNamedAndLeavesTheOldFile) {
    const fs::path dir = test::freshTestDirectory("atomic");
    const fs::path p = dir / "summary.json";
    test::writeFile(p, "old\n");
    expectError<std::runtime_error>(
        [&] {
            writeFileAtomically(p.string(), [](const TextSink& put) {
                put("half");
                throw std::system_error(ENOSPC, std::generic_category());
            });
        },
        {"cannot write " + p.string(), "disk full: free space and --resume"});
    EXPECT_EQ(test::readFile(p), "old\n");
    EXPECT_EQ(namesIn(dir), std::vector<std::string>{"summary.json"});
}

TEST(AtomicFile, TheFileSizeLimitIsNamedAndLeavesTheOldFile) {
    // A real failing write(2): past RLIMIT_FSIZE it fails with EFBIG (SIGXFSZ ignored).
    const fs::path dir = test::freshTestDirectory("atomic");
    const fs::path p = dir / "summary.json";
    test::writeFile(p, "old\n");
    rlimit before{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &before), 0);
    rlimit small = before;
    small.rlim_cur = 4096;
    const auto previous = std::signal(SIGXFSZ, SIG_IGN);
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    std::string message;
    try {
        writeFileAtomically(p.string(), std::string(10000, 'x'));
    } catch (const std::runtime_error& e) {
        message = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &before);
    std::signal(SIGXFSZ, previous);
    EXPECT_NE(message.find("cannot write " + p.string()), std::string::npos) << message;
    EXPECT_NE(message.find("the file-size limit, ulimit -f, was reached"), std::string::npos)
        << message;
    EXPECT_EQ(test::readFile(p), "old\n");
    EXPECT_EQ(namesIn(dir), std::vector<std::string>{"summary.json"});
}

TEST(AtomicFile, NeverReplacesADirectoryOrASymlink) {
    const fs::path dir = test::freshTestDirectory("atomic");
    fs::create_directory(dir / "out");
    expectError<std::runtime_error>(
        [&] { writeFileAtomically((dir / "out").string(), "x"); },
        {"cannot write " + (dir / "out").string(), "no longer a regular file"});
    EXPECT_TRUE(fs::is_directory(dir / "out"));
    test::writeFile(dir / "victim", "untouched\n");
    fs::create_symlink(dir / "victim", dir / "link");
    expectError<std::runtime_error>([&] { writeFileAtomically((dir / "link").string(), "x"); },
                                    {"no longer a regular file"});
    EXPECT_TRUE(fs::is_symlink(dir / "link"));
    EXPECT_EQ(test::readFile(dir / "victim"), "untouched\n");
    EXPECT_EQ(namesIn(dir), (std::vector<std::string>{"link", "out", "victim"}));
}

TEST(AtomicFile, AMissingDirectoryIsNamed) {
    const fs::path p = test::freshTestDirectory("atomic") / "no" / "summary.json";
    expectError<std::runtime_error>([&] { writeFileAtomically(p.string(), "x"); },
                                    {"cannot create a temporary file beside " + p.string()});
}

TEST(AtomicFile, CheckOutputPathAcceptsNewAndRegularFilesAndStandardOutput) {
    const fs::path dir = test::freshTestDirectory("atomic");
    EXPECT_NO_THROW(checkOutputPath("-"));
    EXPECT_NO_THROW(checkOutputPath("-", {"-"}));
    EXPECT_NO_THROW(checkOutputPath((dir / "new.json").string()));
    test::writeFile(dir / "old.json", "old\n");
    EXPECT_NO_THROW(checkOutputPath((dir / "old.json").string(), {(dir / "in.data").string()}));
    // A bare name is in the working directory.
    EXPECT_NO_THROW(checkOutputPath("granshear-test-new-file.json"));
}

TEST(AtomicFile, CheckOutputPathRefusesADirectory) {
    const fs::path dir = test::freshTestDirectory("atomic");
    expectRefusedOutput(dir.string(), {}, "is a directory");
}

TEST(AtomicFile, CheckOutputPathRefusesASymlink) {
    const fs::path dir = test::freshTestDirectory("atomic");
    test::writeFile(dir / "victim", "x");
    fs::create_symlink(dir / "victim", dir / "link");
    expectRefusedOutput((dir / "link").string(), {}, "is a symbolic link");
    fs::create_symlink(dir / "nowhere", dir / "dangling");
    expectRefusedOutput((dir / "dangling").string(), {}, "is a symbolic link");
}

TEST(AtomicFile, CheckOutputPathRefusesADevice) {
    expectRefusedOutput("/dev/null", {}, "is a device or special file");
}

TEST(AtomicFile, CheckOutputPathRefusesTheInputItself) {
    const fs::path dir = test::freshTestDirectory("atomic");
    const fs::path in = dir / "packing.data";
    test::writeFile(in, "input\n");
    expectRefusedOutput(in.string(), {in.string()}, "is the input file " + in.string());
    // Spelt otherwise, or through a hard link: the same file.
    const std::string other = (dir / "." / "packing.data").string();
    expectRefusedOutput(other, {"", in.string()}, "is the input file");
    fs::create_hard_link(in, dir / "hard.data");
    expectRefusedOutput((dir / "hard.data").string(), {in.string()}, "is the input file");
    // A symlink to the input is refused as the input, first.
    fs::create_symlink(in, dir / "soft.data");
    expectRefusedOutput((dir / "soft.data").string(), {in.string()}, "is the input file");
    EXPECT_EQ(test::readFile(in), "input\n");
}

TEST(AtomicFile, CheckOutputPathRefusesAnEmptyPathAndAMissingDirectory) {
    expectRefusedOutput("", {}, "an empty path");
    const fs::path p = test::freshTestDirectory("atomic") / "no" / "out.json";
    expectRefusedOutput(p.string(), {},
                        "its directory " + p.parent_path().string() + " does not exist");
    // A file where the directory should be.
    const fs::path f = test::freshTestDirectory("atomic") / "file";
    test::writeFile(f, "x");
    expectRefusedOutput((f / "out.json").string(), {}, "does not exist");
}

TEST(AtomicFile, CheckOutputPathRefusesAnUnwritableDirectory) {
    if (::geteuid() == 0) GTEST_SKIP() << "root may write anywhere: access(2) cannot refuse";
    const fs::path dir = test::freshTestDirectory("atomic") / "ro";
    fs::create_directory(dir);
    fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
    expectRefusedOutput((dir / "out.json").string(), {}, "is not writable");
    fs::permissions(dir, fs::perms::owner_all);
}

TEST(AtomicFile, SameFile) {
    const fs::path dir = test::freshTestDirectory("atomic");
    test::writeFile(dir / "a", "a");
    test::writeFile(dir / "b", "b");
    EXPECT_TRUE(sameFile((dir / "a").string(), (dir / "a").string()));
    EXPECT_TRUE(sameFile((dir / "a").string(), (dir / "." / "a").string()));
    EXPECT_FALSE(sameFile((dir / "a").string(), (dir / "b").string()));
    // Files not there yet are the same when their paths are.
    EXPECT_TRUE(sameFile((dir / "x").string(), (dir / "sub" / ".." / "x").string()));
    EXPECT_FALSE(sameFile((dir / "x").string(), (dir / "y").string()));
}

TEST(AtomicFile, WriteOutputToADashIsStandardOutput) {
    const fs::path dir = test::freshTestDirectory("atomic");
    const fs::path cwd = fs::current_path();
    fs::current_path(dir); // a file "-" would land here
    ::testing::internal::CaptureStdout();
    writeOutput("-", "to stdout\n");
    EXPECT_EQ(::testing::internal::GetCapturedStdout(), "to stdout\n");
    fs::current_path(cwd);
    EXPECT_FALSE(fs::exists(dir / "-"));
    writeOutput((dir / "out.txt").string(), "to a file\n");
    EXPECT_EQ(test::readFile(dir / "out.txt"), "to a file\n");
}

TEST(AtomicFile, WriteOutputToAFullStandardOutputFails) {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
    std::fflush(stdout);
    const int saved = ::dup(STDOUT_FILENO);
    const int full = ::open("/dev/full", O_WRONLY);
    ASSERT_GE(saved, 0);
    ASSERT_GE(full, 0);
    ::dup2(full, STDOUT_FILENO);
    ::close(full);
    std::string message;
    try {
        writeOutput("-", "lost\n");
    } catch (const std::runtime_error& e) {
        message = e.what();
    }
    std::clearerr(stdout);
    ::dup2(saved, STDOUT_FILENO);
    ::close(saved);
    EXPECT_EQ(message, "cannot write to standard output");
}

TEST(AtomicFile, WriteAllAndWriteFailure) {
    if (fs::exists("/dev/full")) {
        const int fd = ::open("/dev/full", O_WRONLY);
        ASSERT_GE(fd, 0);
        errno = 0;
        EXPECT_FALSE(writeAll(fd, "x"));
        EXPECT_EQ(errno, ENOSPC);
        EXPECT_TRUE(writeAll(fd, "")); // nothing to write is no failure
        ::close(fd);
    }
    EXPECT_NE(writeFailure(ENOSPC).find("(disk full: free space and --resume)"), std::string::npos);
    EXPECT_NE(writeFailure(EDQUOT).find("(disk full"), std::string::npos);
    EXPECT_NE(writeFailure(EFBIG).find("(the file-size limit, ulimit -f, was reached)"),
              std::string::npos);
    EXPECT_EQ(writeFailure(EIO), std::strerror(EIO));
}

} // namespace
} // namespace granshear
