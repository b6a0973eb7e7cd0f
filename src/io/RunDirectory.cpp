#include "io/RunDirectory.hpp"

#include "io/AtomicFile.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace granshear {

namespace fs = std::filesystem;

namespace {

/// A file granshear writes into a run directory, or a temporary of one (".NAME.XXXXXX", left
/// by a process killed inside writeFileAtomically).
bool isOwnFile(const std::string& name, const std::vector<std::string>& outputs) {
    for (const std::string& o : outputs) {
        if (name == o) return true;
        const std::string t = temporaryName(o), stem = t.substr(0, t.find_last_of('.') + 1);
        if (name.size() == t.size() && name.compare(0, stem.size(), stem) == 0) return true;
    }
    return false;
}

std::vector<std::string> entriesOf(const std::string& dir) {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.path().filename() != RunDirectory::kMarker)
            names.push_back(e.path().filename().string());
    if (ec) throw std::invalid_argument("run directory " + dir + ": cannot list: " + ec.message());
    std::sort(names.begin(), names.end());
    return names;
}

std::string listed(const std::vector<std::string>& names) {
    std::string out;
    for (std::size_t i = 0; i < names.size() && i < 4; ++i) out += (i ? ", " : "") + names[i];
    if (names.size() > 4) out += ", … (" + std::to_string(names.size()) + " entries)";
    return out;
}

} // namespace

RunDirectory::RunDirectory(const std::string& path, Claim claim,
                           const std::vector<std::string>& outputs,
                           const std::vector<std::string>& inputs)
    : path_(path) {
    auto refuse = [&](const std::string& why) {
        throw std::invalid_argument("run directory " + path + ": " + why);
    };
    if (path.empty()) refuse("an empty path");
    // Before anything is created: a name too long is refused by the kernel only when a file is
    // opened in the directory, after the quench.
    std::vector<std::string> files = outputs;
    files.emplace_back(kMarker);
    if (const std::string why = pathTooLong(path, files); !why.empty()) refuse(why);
    struct stat st {};
    const bool exists = ::stat(path.c_str(), &st) == 0;
    if (exists && !S_ISDIR(st.st_mode)) refuse("exists and is not a directory");
    // A link to nothing stats as absent, and creating it fails with "File exists".
    if (struct stat ls{}; !exists && ::lstat(path.c_str(), &ls) == 0 && S_ISLNK(ls.st_mode))
        refuse("is a symbolic link to a path that does not exist: give a directory, or a link "
               "to one");
    const std::string marker = (fs::path(path) / kMarker).string();
    struct stat ms {};
    const bool marked = exists && ::lstat(marker.c_str(), &ms) == 0;
    if (marked && !S_ISREG(ms.st_mode))
        refuse(std::string(kMarker) + " is not a regular file (a symbolic link?)");
    const std::string notOurs =
        std::string("is not a granshear run directory (no ") + kMarker + ")";
    if (claim == Claim::Resume && !exists) refuse("does not exist");
    if (claim == Claim::Resume && !marked) refuse(notOurs);
    if (const auto present = exists && !marked ? entriesOf(path) : std::vector<std::string>{};
        !present.empty()) {
        if (claim == Claim::Overwrite)
            refuse(notOurs + ": --overwrite clears only granshear's own run directories");
        refuse("is not empty (" + listed(present) + ") and not a granshear run directory");
    }
    // An input inside the directory would be removed (--overwrite) or replaced by the run.
    if (exists)
        for (const std::string& in : inputs) {
            std::error_code ec;
            const fs::path parent = fs::absolute(in, ec).parent_path();
            if (!in.empty() && fs::equivalent(parent, path, ec))
                refuse("holds the input " + in + ": give the run another directory");
        }
    if (!exists) {
        std::error_code ec;
        fs::create_directories(path, ec);
        if (ec) refuse("cannot be created: " + ec.message());
    }
    if (::access(path.c_str(), W_OK | X_OK) != 0) refuse("is not writable");

    // O_NOFOLLOW: a symbolic link put in the marker's place is never written through.
    // O_NOFOLLOW: a symbolic link put in the marker's place is never written through. O_EXCL
    // first, to know whether this claim made the marker (and so may take it back).
    fd_ = ::open(marker.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    const bool created = fd_ >= 0;
    if (!created && errno == EEXIST) fd_ = ::open(marker.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC);
    if (fd_ < 0) refuse(std::string("cannot open its marker: ") + std::strerror(errno));
    auto release = [&](const std::string& why) {
        if (created) ::unlink(marker.c_str()); // a refused claim leaves no marker it made
        ::close(fd_);
        fd_ = -1;
        refuse(why);
    };
    if (::fstat(fd_, &ms) != 0 || !S_ISREG(ms.st_mode))
        release(std::string(kMarker) + " is not a regular file");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        char owner[64] = {};
        const ssize_t n = ::pread(fd_, owner, sizeof owner - 1, 0);
        ::close(fd_);
        fd_ = -1;
        if (err == EWOULDBLOCK)
            refuse(std::string("is in use by another granshear process") +
                   (n > 0 ? " (" + std::string(owner, std::strcspn(owner, "\n")) + ")" : ""));
        if (created) ::unlink(marker.c_str());
        refuse(std::string("cannot be locked: ") + std::strerror(err) +
               " (file locks do not work on this file system, e.g. NFS without a lock daemon: "
               "use a local directory)");
    }
    // Owned from here on. What is in the directory is judged now, under the lock: another
    // process may have filled it between the checks above and the lock.
    const std::vector<std::string> entries = entriesOf(path);
    std::vector<std::string> foreign;
    for (const std::string& e : entries)
        if (!isOwnFile(e, outputs)) foreign.push_back(e);
    if (claim == Claim::New && !entries.empty())
        release("is not empty (" + listed(entries) +
                "): give a new directory, or --overwrite to replace the granshear run in it");
    if (claim == Claim::Overwrite) {
        if (!foreign.empty())
            release("holds files granshear did not write (" + listed(foreign) +
                    "): not cleared; remove them or give another directory");
        stale_ = entries;
    }
    const std::string owner = "pid " + std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, owner.data(), owner.size(), 0) < 0)
        release(std::string("cannot write its marker: ") + std::strerror(errno));
}

void RunDirectory::clearStaleOutputs() {
    for (const std::string& e : stale_) {
        std::error_code ec;
        fs::remove(fs::path(path_) / e, ec);
        if (ec)
            throw std::runtime_error("run directory " + path_ + ": cannot remove " + e + ": " +
                                     ec.message());
    }
    stale_.clear();
}

RunDirectory::~RunDirectory() {
    if (fd_ >= 0) ::close(fd_); // releases the lock; the marker stays, naming a run directory
}

} // namespace granshear
