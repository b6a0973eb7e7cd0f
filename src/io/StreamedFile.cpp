#include "io/StreamedFile.hpp"

#include "io/AtomicFile.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <new>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

namespace granshear {

namespace {
constexpr std::size_t kBufferBytes = std::size_t{1} << 20;
}

void StreamedFile::HashDeleter::operator()(XXH3_state_s* s) const {
    XXH3_freeState(s);
}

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
    hash_.reset(XXH3_createState());
    if (!hash_ || XXH3_64bits_reset(hash_.get()) != XXH_OK) throw std::bad_alloc();
}

void StreamedFile::resumeAt(const std::string& path, std::uint64_t length,
                            std::optional<std::uint64_t> checksum) {
    // Checked on a descriptor of its own: nothing is kept (or flushed at destruction) unless
    // the file is the one the checkpoint vouches for.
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
    std::unique_ptr<XXH3_state_s, HashDeleter> hash(XXH3_createState());
    if (!hash || XXH3_64bits_reset(hash.get()) != XXH_OK) fail("out of memory");
    std::string block(kBufferBytes, '\0');
    for (std::uint64_t done = 0; done < length;) {
        const auto want =
            static_cast<std::size_t>(std::min<std::uint64_t>(kBufferBytes, length - done));
        const ssize_t got = ::pread(fd, block.data(), want, static_cast<off_t>(done));
        if (got <= 0)
            fail("cannot read " + path + ": " +
                 (got < 0 ? std::string(std::strerror(errno)) : "it ended early"));
        XXH3_64bits_update(hash.get(), block.data(), static_cast<std::size_t>(got));
        done += static_cast<std::uint64_t>(got);
    }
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
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) throw std::runtime_error(path + ": cannot be read: " + std::strerror(errno));
    struct stat st {};
    std::unique_ptr<XXH3_state_s, decltype(&XXH3_freeState)> h(XXH3_createState(), &XXH3_freeState);
    FileDigest d;
    std::string block(kBufferBytes, '\0');
    bool ok =
        ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && h && XXH3_64bits_reset(h.get()) == XXH_OK;
    while (ok) {
        const ssize_t got = ::read(fd, block.data(), block.size());
        if (got < 0) ok = false;
        if (got <= 0) break;
        XXH3_64bits_update(h.get(), block.data(), static_cast<std::size_t>(got));
        d.bytes += static_cast<std::uint64_t>(got);
    }
    ::close(fd);
    if (!ok) throw std::runtime_error(path + ": not a readable regular file");
    d.xxh3 = XXH3_64bits_digest(h.get());
    return d;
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
