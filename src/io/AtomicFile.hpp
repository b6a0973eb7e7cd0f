#pragma once
/// \file AtomicFile.hpp
/// Whole-file outputs appear whole or not at all, and never land anywhere but where they were
/// asked to: the text goes to a new temporary file with an unpredictable name in the target's
/// directory (created exclusively, so a planted file or symlink is never followed), is flushed
/// and fsync'ed, then renamed over the target — only when the target is a regular file or does
/// not exist. A killed run therefore never leaves a truncated file under its final name.

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace granshear {

/// Throws std::invalid_argument naming the path when it cannot take an output: it is a
/// directory, a device, a symlink, or one of `inputs`, or its directory does not exist or is
/// not writable. "-" (standard output) is accepted. Call it before any work.
void checkOutputPath(const std::string& path, const std::vector<std::string>& inputs = {});

/// The name writeFileAtomically's temporary of a file named `name` starts from, beside it
/// (mkostemp fills in the X's): ".NAME.XXXXXX".
std::string temporaryName(const std::string& name);

/// Why files `names` in directory `dir`, or their temporaries, cannot be opened: a component
/// longer than NAME_MAX, or a path longer than PATH_MAX allows, with the length and the limit;
/// empty when they fit. The kernel refuses such a name only when it is opened, after the work.
std::string pathTooLong(const std::string& dir, const std::vector<std::string>& names);

/// Whether two paths name one file (same device and inode, or the same canonical path).
bool sameFile(const std::string& a, const std::string& b);

/// Writes all of `bytes` to the open descriptor (retrying short writes and EINTR); false with
/// errno set when the write fails (a full disk, say).
bool writeAll(int fd, std::string_view bytes);

/// Why a write failed, from its errno, with what to do: "disk full" for ENOSPC and EDQUOT,
/// "the file-size limit (ulimit -f)" for EFBIG.
std::string writeFailure(int err);

/// Receives an output's text piece by piece.
using TextSink = std::function<void(std::string_view)>;

/// Throws std::runtime_error naming the path when it cannot write.
void writeFileAtomically(const std::string& path, const std::string& contents);
/// The same for text too large to hold twice: `produce` hands it to the sink in pieces, each
/// written as it comes.
void writeFileAtomically(const std::string& path,
                         const std::function<void(const TextSink&)>& produce);

/// writeFileAtomically, or standard output for "-".
void writeOutput(const std::string& path, const std::string& contents);

} // namespace granshear
