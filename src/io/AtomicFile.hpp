#pragma once
/// \file AtomicFile.hpp
/// Files appear whole or not at all: text is written to "<path>.tmp", flushed, then renamed, so a
/// killed run never leaves a truncated file that looks complete.

#include <string>

namespace granshear {

/// Throws std::runtime_error naming the path when it cannot write.
void writeFileAtomically(const std::string& path, const std::string& contents);

} // namespace granshear
