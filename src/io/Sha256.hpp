#pragma once
/// \file Sha256.hpp
/// SHA-256 of a file (OpenSSL), recorded as the provenance of packings a run starts from.

#include <string>

namespace granshear {

/// Lower-case hex digest; throws std::runtime_error naming the path when it cannot be read.
std::string sha256OfFile(const std::string& path);

} // namespace granshear
