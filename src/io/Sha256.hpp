#pragma once
/// \file Sha256.hpp
/// SHA-256 (OpenSSL), recorded as the provenance of packings a run starts from.

#include <memory>
#include <string>
#include <string_view>

struct evp_md_ctx_st;

namespace granshear {

/// A digest taken over bytes handed to it in pieces.
class Sha256 {
public:
    Sha256();
    void update(std::string_view bytes);
    /// Lower-case hex digest of everything updated so far; the digest ends with it.
    std::string hex();

private:
    std::unique_ptr<evp_md_ctx_st, void (*)(evp_md_ctx_st*)> ctx_;
};

/// Lower-case hex digest of `bytes`.
std::string sha256(std::string_view bytes);

} // namespace granshear
