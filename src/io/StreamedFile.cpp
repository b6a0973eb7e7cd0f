#include "io/StreamedFile.hpp"

#include "io/AtomicFile.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <limits>
#include <new>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

namespace granshear {

namespace {
constexpr std::size_t kBufferBytes = std::size_t{1} << 20;
}

void Xxh3StateDeleter::operator()(XXH3_state_s* s) const {
    XXH3_freeState(s);
}

namespace {
using Hash = std::unique_ptr<XXH3_state_s, Xxh3StateDeleter>;

Hash freshHash() {
    Hash h(XXH3_createState());
    if (!h || XXH3_64bits_reset(h.get()) != XXH_OK) throw std::bad_alloc();
    return h;
}

/// Feeds the first `length` bytes of `fd` (fewer where the file ends) to `h`; returns how many
/// it read, or −1 with errno set when a read fails.
std::int64_t hashFrom(int fd, XXH3_state_s* h, std::uint64_t length) {
    std::string block(kBufferBytes, '\0');
    std::uint64_t done = 0;
    while (done < length) {
        const auto want =
            static_cast<std::size_t>(std::min<std::uint64_t>(kBufferBytes, length - done));
        const ssize_t got = ::pread(fd, block.data(), want, static_cast<off_t>(done));
        if (got < 0) return -1;
        if (got == 0) break;
        XXH3_64bits_update(h, block.data(), static_cast<std::size_t>(got));
        done += static_cast<std::uint64_t>(got);
    }
    return static_cast<std::int64_t>(done);
}
} // namespace

StreamedFile::~StreamedFile() {
    if (fd_ >= 0) {
        try {
            flush();
        } catch (const std::exception&) { // a destructor cannot report; sync() does
        }
        ::close(fd_);
    }
}

void StreamedFile::create(const std::string& path) {
    path_ = path;
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
    written_ = 0;
    buffer_.clear();
    hash_ = freshHash();
}

void StreamedFile::resumeAt(const std::string& path, std::uint64_t length,
                            std::optional<std::uint64_t> checksum) {
    // Checked on a descriptor of its own: nothing is kept (or flushed at destruction) unless
    // the file is the one the checkpoint vouches for.
    Hash hash = freshHash();
    const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) throw std::runtime_error("cannot reopen " + path + ": " + std::strerror(errno));
    const auto fail = [&](const std::string& why) {
        ::close(fd);
        throw std::runtime_error(why);
    };
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
        fail(path + " is not a regular file: not the file the run wrote");
    if (st.st_nlink != 1)
        fail(path + " has " + std::to_string(st.st_nlink) +
             " hard links: appending would change a file outside the run");
    if (static_cast<std::uint64_t>(st.st_size) < length)
        fail(path + " is shorter than at the checkpoint (" + std::to_string(length) +
             " bytes): it was changed or cut");
    // The bytes the checkpoint vouches for, read back through the running checksum.
    const std::int64_t read = hashFrom(fd, hash.get(), length);
    if (read < 0) fail("cannot read " + path + ": " + std::strerror(errno));
    if (static_cast<std::uint64_t>(read) < length) fail("cannot read " + path + ": it ended early");
    if (checksum && XXH3_64bits_digest(hash.get()) != *checksum)
        fail(path + ": its first " + std::to_string(length) +
             " bytes are not those the checkpoint recorded: it was changed");
    if (::ftruncate(fd, static_cast<off_t>(length)) != 0 ||
        ::lseek(fd, static_cast<off_t>(length), SEEK_SET) < 0)
        fail("cannot cut " + path + " back to its checkpoint: " + std::strerror(errno));
    path_ = path;
    fd_ = fd;
    hash_ = std::move(hash);
    written_ = length;
    buffer_.clear();
}

void StreamedFile::append(const std::string& records) {
    buffer_ += records;
    if (buffer_.size() >= kBufferBytes) flush();
}

void StreamedFile::flush() {
    if (!writeAll(fd_, buffer_))
        throw std::runtime_error("cannot write " + path_ + ": " + writeFailure(errno));
    XXH3_64bits_update(hash_.get(), buffer_.data(), buffer_.size());
    written_ += buffer_.size();
    buffer_.clear();
}

FileDigest digestOfFile(const std::string& path) {
    const Hash h = freshHash();
    // O_NONBLOCK: a FIFO put in an output's place is refused below, not waited on forever.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
    if (fd < 0) throw std::runtime_error(path + ": cannot be read: " + std::strerror(errno));
    struct stat st {};
    const bool regular = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
    const std::int64_t read =
        regular ? hashFrom(fd, h.get(), std::numeric_limits<std::uint64_t>::max()) : -1;
    ::close(fd);
    if (read < 0) throw std::runtime_error(path + ": not a readable regular file");
    return {static_cast<std::uint64_t>(read), XXH3_64bits_digest(h.get())};
}

std::uint64_t StreamedFile::checksum() const {
    return XXH3_64bits_digest(hash_.get());
}

std::uint64_t StreamedFile::sync() {
    flush();
    if (::fsync(fd_) != 0)
        throw std::runtime_error("cannot sync " + path_ + ": " + std::strerror(errno));
    return written_;
}

} // namespace granshear
