#include "io/Sha256.hpp"

#include <openssl/evp.h>

#include <stdexcept>

namespace granshear {

namespace {
[[noreturn]] void unavailable() {
    throw std::runtime_error("SHA-256 is not available from OpenSSL");
}
} // namespace

Sha256::Sha256() : ctx_(EVP_MD_CTX_new(), EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) unavailable();
}

void Sha256::update(std::string_view bytes) {
    if (EVP_DigestUpdate(ctx_.get(), bytes.data(), bytes.size()) != 1) unavailable();
}

std::string Sha256::hex() {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    if (EVP_DigestFinal_ex(ctx_.get(), digest, &len) != 1) unavailable();
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (unsigned int k = 0; k < len; ++k) {
        out += digits[digest[k] >> 4];
        out += digits[digest[k] & 15];
    }
    return out;
}

std::string sha256(std::string_view bytes) {
    Sha256 h;
    h.update(bytes);
    return h.hex();
}

} // namespace granshear
