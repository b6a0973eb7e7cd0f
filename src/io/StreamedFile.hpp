#pragma once
/// \file StreamedFile.hpp
/// An output that grows as a run goes (timeseries.csv, dump.lammpstrj): appended in whole
/// records, held in a small buffer, written and fsync'ed at every checkpoint. The checkpoint
/// records the file's length at that moment; a resumed run cuts the file back to it, so what a
/// killed run wrote after its last checkpoint is dropped and rewritten identically.

#include <cstdint>
#include <string>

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
    /// throws std::runtime_error naming the path when it is shorter than that.
    void resumeAt(const std::string& path, std::uint64_t length);
    /// Appends whole records; written out when the buffer passes 1 MiB.
    void append(const std::string& records);
    /// Writes out what is buffered and fsyncs; returns the file's length.
    std::uint64_t sync();
    std::uint64_t length() const { return written_ + buffer_.size(); }
    bool isOpen() const { return fd_ >= 0; }

private:
    void flush();
    std::string path_, buffer_;
    int fd_ = -1;
    std::uint64_t written_ = 0;
};

} // namespace granshear
