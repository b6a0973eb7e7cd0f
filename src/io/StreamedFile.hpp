#pragma once
/// \file StreamedFile.hpp
/// An output that grows as a run goes (timeseries.csv, dump.lammpstrj): appended in whole
/// records, held in a small buffer, written and fsync'ed at every checkpoint. The checkpoint
/// records the file's length at that moment; a resumed run cuts the file back to it, so what a
/// killed run wrote after its last checkpoint is dropped and rewritten identically.
///
/// The file keeps an XXH3-64 of every byte it has written, so a checkpoint records its length
/// and its checksum; on resume the file must be the one written (a regular file of this
/// directory, no link, those bytes first) before anything is appended to it.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

struct XXH3_state_s;

namespace granshear {
/// Frees an XXH3 streaming state (xxhash.h stays out of this header).
struct Xxh3StateDeleter {
    void operator()(XXH3_state_s* s) const;
};
} // namespace granshear

namespace granshear {

class StreamedFile {
public:
    StreamedFile() = default;
    StreamedFile(const StreamedFile&) = delete;
    StreamedFile& operator=(const StreamedFile&) = delete;
    ~StreamedFile();

    /// Creates (or empties) the file.
    void create(const std::string& path);
    /// Opens an existing file and cuts it to `length` bytes (its length at a checkpoint);
    /// throws std::runtime_error naming the path when it is shorter than that, is no regular
    /// file, is a symbolic link or has another hard link (an append would change a file outside
    /// the run), or, given `checksum`, when its first `length` bytes are not those written.
    void resumeAt(const std::string& path, std::uint64_t length,
                  std::optional<std::uint64_t> checksum = std::nullopt);
    /// Appends whole records; written out when the buffer passes 1 MiB.
    void append(const std::string& records);
    /// Writes out what is buffered and fsyncs; returns the file's length.
    std::uint64_t sync();
    std::uint64_t length() const { return written_ + buffer_.size(); }
    /// XXH3-64 of the bytes written out so far (all of them after sync()).
    std::uint64_t checksum() const;
    bool isOpen() const { return fd_ >= 0; }

private:
    void flush();
    std::string path_, buffer_;
    int fd_ = -1;
    std::uint64_t written_ = 0;
    std::unique_ptr<XXH3_state_s, Xxh3StateDeleter> hash_;
};

/// A whole output's length and XXH3-64, as a final checkpoint records them.
struct FileDigest {
    std::uint64_t bytes = 0;
    std::uint64_t xxh3 = 0;
};
/// The digest of the regular file at `path` (no symbolic link); throws std::runtime_error
/// naming it when it is missing, a link, not a regular file or unreadable.
FileDigest digestOfFile(const std::string& path);

} // namespace granshear
