#pragma once
/// \file Sha256.hpp
/// SHA-256 (OpenSSL), recorded as the provenance of packings a run starts from.

#include <string>
#include <string_view>

namespace granshear {

/// Lower-case hex digest of `bytes`.
std::string sha256(std::string_view bytes);

} // namespace granshear
