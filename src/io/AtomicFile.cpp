#include "io/AtomicFile.hpp"

#include "io/TextFields.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>

namespace granshear {

namespace {
std::string directoryOf(const std::string& path) {
    const std::filesystem::path p(path);
    return p.has_parent_path() ? p.parent_path().string() : ".";
}
} // namespace

std::string temporaryName(const std::string& name) {
    std::string hidden(1, '.'); // appended: GCC 12 warns falsely (-Wrestrict) on "." + s
    return hidden.append(name).append(".XXXXXX");
}

std::string pathTooLong(const std::string& dir, const std::vector<std::string>& names) {
    const std::size_t extra = temporaryName("").size();
    const auto tooLong = [](const std::string& name, std::size_t allowed, const std::string& why) {
        return "the name " + granshear::quoted(name) + " is " + std::to_string(name.size()) +
               " characters long: allowed at most " + std::to_string(allowed) + " (NAME_MAX" + why +
               ")";
    };
    for (const auto& part : std::filesystem::path(dir))
        if (part.string().size() > NAME_MAX) return tooLong(part.string(), NAME_MAX, "");
    std::string longest;
    for (const std::string& n : names) {
        if (n.size() + extra > NAME_MAX)
            return tooLong(n, NAME_MAX - extra,
                           std::to_string(NAME_MAX).insert(0, 1, ' ') +
                               ", less its temporary's .NAME.XXXXXX"); // GCC 12 -Wrestrict
        longest = std::max(longest, temporaryName(n),
                           [](auto& x, auto& y) { return x.size() < y.size(); });
    }
    constexpr std::size_t limit = PATH_MAX - 1; // PATH_MAX counts the terminating NUL
    const std::size_t length = dir.size() + 1 + longest.size();
    if (length <= limit) return {};
    return "its files' paths would be up to " + std::to_string(length) + " characters (" +
           std::to_string(dir.size()) + " of the directory, " + std::to_string(1 + longest.size()) +
           " of /" + longest + "): allowed at most " + std::to_string(limit) +
           " (PATH_MAX), a directory path of at most " +
           std::to_string(limit - 1 - longest.size()) + " characters";
}

bool sameFile(const std::string& a, const std::string& b) {
    struct stat sa {
    }, sb{};
    if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0)
        return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    std::error_code ea, eb;
    return std::filesystem::weakly_canonical(a, ea) == std::filesystem::weakly_canonical(b, eb);
}

void checkOutputPath(const std::string& path, const std::vector<std::string>& inputs) {
    if (path == "-") return;
    auto refuse = [&](const std::string& why) {
        throw std::invalid_argument("output " + path + ": " + why);
    };
    if (path.empty()) refuse("an empty path");
    for (const std::string& in : inputs)
        if (!in.empty() && sameFile(path, in)) refuse("is the input file " + in);
    struct stat st {};
    if (::lstat(path.c_str(), &st) == 0) {
        if (S_ISLNK(st.st_mode)) refuse("is a symbolic link (outputs replace only regular files)");
        if (S_ISDIR(st.st_mode)) refuse("is a directory");
        if (!S_ISREG(st.st_mode)) refuse("is a device or special file, not a regular file");
    }
    const std::string dir = directoryOf(path);
    if (const std::string why = pathTooLong(dir, {std::filesystem::path(path).filename().string()});
        !why.empty())
        refuse(why);
    struct stat ds {};
    if (::stat(dir.c_str(), &ds) != 0 || !S_ISDIR(ds.st_mode))
        refuse("its directory " + dir + " does not exist");
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
        refuse("its directory " + dir + " is not writable");
}

bool writeAll(int fd, std::string_view bytes) {
    while (!bytes.empty()) {
        const ssize_t n = ::write(fd, bytes.data(), bytes.size());
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
}

std::string writeFailure(int err) {
    const std::string why = std::strerror(err);
    if (err == ENOSPC || err == EDQUOT) return why + " (disk full: free space and --resume)";
    if (err == EFBIG) return why + " (the file-size limit, ulimit -f, was reached)";
    return why;
}

void writeFileAtomically(const std::string& path, const std::string& contents) {
    writeFileAtomically(path, [&](const TextSink& put) { put(contents); });
}

void writeFileAtomically(const std::string& path,
                         const std::function<void(const TextSink&)>& produce) {
    std::string name = (std::filesystem::path(directoryOf(path)) /
                        temporaryName(std::filesystem::path(path).filename().string()))
                           .string();
    const int fd = ::mkostemp(name.data(), O_CLOEXEC); // O_CREAT | O_EXCL: never an old file
    if (fd < 0)
        throw std::runtime_error("cannot create a temporary file beside " + path + ": " +
                                 std::strerror(errno));
    auto fail = [&](const std::string& why) {
        ::unlink(name.c_str());
        throw std::runtime_error("cannot write " + path + ": " + why);
    };
    try {
        produce([&](std::string_view piece) {
            if (!writeAll(fd, piece)) throw std::system_error(errno, std::generic_category());
        });
    } catch (const std::system_error& e) {
        ::close(fd);
        fail(writeFailure(e.code().value()));
    } catch (...) {
        ::close(fd);
        ::unlink(name.c_str());
        throw;
    }
    ::fchmod(fd, 0644);
    if (::fsync(fd) != 0) {
        const std::string why = std::strerror(errno);
        ::close(fd);
        fail(why);
    }
    if (::close(fd) != 0) fail(std::strerror(errno));
    struct stat st {};
    if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
        fail("it is no longer a regular file (a symlink, directory or device was put there)");
    if (std::rename(name.c_str(), path.c_str()) != 0) fail(std::strerror(errno));
    const int dfd = ::open(directoryOf(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) { // the rename itself survives a crash once the directory is synced
        ::fsync(dfd);
        ::close(dfd);
    }
}

void writeOutput(const std::string& path, const std::string& contents) {
    if (path != "-") return writeFileAtomically(path, contents);
    if (std::fwrite(contents.data(), 1, contents.size(), stdout) != contents.size() ||
        std::fflush(stdout) != 0)
        throw std::runtime_error("cannot write to standard output");
}

} // namespace granshear
