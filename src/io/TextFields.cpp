#include "io/TextFields.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sys/stat.h>

namespace granshear {

void FieldSource::fail(const std::string& what) const {
    throw std::invalid_argument(path + ":" + std::to_string(line) + ": " + what);
}

std::string quoted(std::string_view t) {
    std::string q(1, '\'');
    q.append(excerpt(t)); // appended, not "'" + s: GCC 12 warns falsely (-Wrestrict) on that form
    q.push_back('\'');
    return q;
}

double parseReal(std::string_view t, const FieldSource& at, const std::string& field) {
    double v = 0.0;
    const char* end = t.data() + t.size();
    const char* begin = t.data() + (!t.empty() && t.front() == '+' ? 1 : 0);
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    // "+-1" is no number: from_chars after the '+' read it as -1.
    if (t.empty() || ec != std::errc{} || ptr != end || (begin != t.data() && *begin == '-'))
        at.fail(field + " = " + quoted(t) + " is not a number");
    if (!std::isfinite(v)) at.fail(field + " = " + quoted(t) + " must be finite");
    return v;
}

std::int64_t parseInteger(std::string_view t, const FieldSource& at, const std::string& field) {
    std::int64_t v = 0;
    const char* end = t.data() + t.size();
    const char* begin = t.data() + (!t.empty() && t.front() == '+' ? 1 : 0);
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (ec == std::errc::result_out_of_range)
        at.fail(field + " = " + quoted(t) + " is out of the range of a 64-bit integer");
    if (t.empty() || ec != std::errc{} || ptr != end || (begin != t.data() && *begin == '-'))
        at.fail(field + " = " + quoted(t) + " is not an integer"); // "+-1" too
    return v;
}

int significantDigits(std::string_view t) {
    int digits = 0, pendingZeros = 0;
    bool leading = true;
    for (char c : t) {
        if (c == 'e' || c == 'E') break;
        if (c < '0' || c > '9') continue;
        if (c == '0') {
            if (!leading) ++pendingZeros; // trailing zeros count only when a digit follows
            continue;
        }
        leading = false;
        digits += pendingZeros + 1;
        pendingZeros = 0;
    }
    return digits;
}

double PrintedPrecision::halfUnitOf(std::string_view t) {
    const std::size_t e = t.find_first_of("eE");
    const std::string_view mantissa = t.substr(0, e);
    int exponent = 0;
    if (e != std::string_view::npos) {
        const std::string_view ex = t.substr(e + 1);
        std::from_chars(ex.data() + (!ex.empty() && ex[0] == '+'), ex.data() + ex.size(), exponent);
    }
    const std::size_t dot = mantissa.find('.');
    const int decimals =
        dot == std::string_view::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
    return 0.5 * std::pow(10.0, exponent - decimals);
}

void PrintedPrecision::add(std::string_view text, double value) {
    if (value != 0.0) digits_ = std::max(digits_, significantDigits(text));
    if (text.find_first_of("eE") != std::string_view::npos) return;
    const std::size_t dot = text.find('.');
    const int d = dot == std::string_view::npos ? 0 : static_cast<int>(text.size() - dot - 1);
    if (decimals_ >= 0 && d != decimals_) sameDecimals_ = false;
    decimals_ = std::max(decimals_, d);
    if (d > 0 && text.back() == '0') fixedEvidence_ = true;
    if (value != 0.0) {
        const int decade = static_cast<int>(std::floor(std::log10(std::abs(value))));
        if (decade < -4 || (decade_ != 1000 && decade != decade_)) fixedEvidence_ = true;
        if (decade_ == 1000) decade_ = decade;
    }
}

double PrintedPrecision::bound(double value, double ownHalfUnit) const {
    if (value == 0.0 || !std::isfinite(value)) return 0.0; // every format prints 0 exactly
    if (fixedPoint()) return ownHalfUnit;
    const double columnUnit =
        0.5 * std::pow(10.0, std::floor(std::log10(std::abs(value))) - digits_ + 1);
    return std::min(ownHalfUnit, columnUnit);
}

std::vector<std::string_view> splitFields(std::string_view line) {
    std::vector<std::string_view> out;
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    std::size_t k = 0;
    while (k < line.size()) {
        while (k < line.size() && (line[k] == ' ' || line[k] == '\t' || line[k] == '\r')) ++k;
        const std::size_t start = k;
        while (k < line.size() && line[k] != ' ' && line[k] != '\t' && line[k] != '\r') ++k;
        if (k > start) out.push_back(line.substr(start, k - start));
    }
    return out;
}

std::string excerpt(std::string_view text) {
    std::string out;
    for (char c : text.substr(0, 60)) out.push_back(static_cast<unsigned char>(c) < 32 ? '?' : c);
    if (text.size() > 60) out.append("...");
    return out;
}

void requireRegularFile(const std::string& path, std::size_t maxBytes) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw std::invalid_argument(path + ": cannot read the file");
    if (!S_ISREG(st.st_mode))
        throw std::invalid_argument(path + ": not a regular file (a directory, device or FIFO?)");
    if (static_cast<std::size_t>(st.st_size) > maxBytes)
        throw std::invalid_argument(path + ": " + std::to_string(st.st_size) +
                                    " bytes is larger than the limit of " +
                                    std::to_string(maxBytes) + " bytes");
}

namespace {
constexpr std::size_t kPiece = std::size_t{1} << 20;
constexpr std::size_t kMaxLine = std::size_t{1} << 20; // bytes; granshear's lines are < 1 kB
} // namespace

TextFile::TextFile(std::string path, std::size_t maxBytes)
    : path_(std::move(path)), maxBytes_(maxBytes) {
    requireRegularFile(path_, maxBytes);
    in_ = std::make_unique<std::ifstream>(path_, std::ios::binary);
    if (!*in_) throw std::invalid_argument(path_ + ": cannot read the file");
    in_->seekg(0, std::ios::end);
    size_ = static_cast<std::size_t>(in_->tellg());
    in_->seekg(0);
}

TextFile TextFile::fromBytes(std::string name, std::string bytes) {
    TextFile f;
    f.path_ = std::move(name);
    f.size_ = f.read_ = f.maxBytes_ = bytes.size();
    f.hash_.update(bytes);
    f.buf_ = std::move(bytes);
    return f;
}

bool TextFile::fill() {
    if (!in_ || !*in_) return false;
    const std::size_t kept = buf_.size();
    buf_.resize(kept + kPiece);
    in_->read(buf_.data() + kept, static_cast<std::streamsize>(kPiece));
    const auto got = static_cast<std::size_t>(in_->gcount());
    buf_.resize(kept + got);
    if (got == 0) return false;
    hash_.update(std::string_view(buf_).substr(kept));
    read_ += got;
    if (read_ > maxBytes_)
        throw std::invalid_argument(path_ + ": grew beyond the limit of " +
                                    std::to_string(maxBytes_) + " bytes while being read");
    return true;
}

bool TextFile::next(std::string_view& line) {
    std::size_t end = buf_.find('\n', pos_);
    while (end == std::string::npos) {
        buf_.erase(0, pos_); // the lines returned are done with: keep only the partial one
        pos_ = 0;
        // No line of a data file, dump or checkpoint is this long: a file of NUL bytes (or no
        // newlines) is refused here rather than read whole as one line.
        if (buf_.size() > kMaxLine)
            throw std::invalid_argument(path_ + ":" + std::to_string(line_ + 1) +
                                        ": a line longer than " + std::to_string(kMaxLine) +
                                        " bytes (not a text file of granshear's formats?)");
        const std::size_t from = buf_.size();
        if (!fill()) break;
        end = buf_.find('\n', from);
    }
    if (pos_ >= buf_.size()) return false;
    end = std::min(end, buf_.size());
    line = std::string_view(buf_).substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++line_;
    return true;
}

std::string TextFile::sha256() {
    buf_.clear(); // next() has nothing more to return
    pos_ = 0;
    while (fill()) buf_.clear();
    return hash_.hex();
}

std::string readTextFile(const std::string& path, std::size_t maxBytes) {
    TextFile file(path, maxBytes);
    file.buf_.reserve(file.bytes());
    while (file.fill()) {
    }
    return std::move(file.buf_);
}

std::string shortestReal(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    std::string t(buf, r.ptr);
    // "1e+06" -> "1e6", "4e-04" -> "4e-4": the same double, as people write it (valid TOML).
    const auto e = t.find('e');
    if (e == std::string::npos) return t;
    std::string mant = t.substr(0, e), exp = t.substr(e + 1);
    const bool negative = exp[0] == '-';
    if (exp[0] == '+' || exp[0] == '-') exp.erase(0, 1);
    exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
    return mant + "e" + (negative ? "-" : "") + exp;
}

void appendField(std::string& out, double v) {
    char buf[32]; // "-1.2345678901234567e-308" and more
    out.append(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17).ptr);
}

std::string rangeText(double lo, double hi, bool loOpen, bool hiOpen) {
    const bool below = std::isinf(lo), above = std::isinf(hi);
    if (below && above) return "any finite number";
    if (above) return (loOpen ? "> " : ">= ") + shortestReal(lo);
    if (below) return (hiOpen ? "< " : "<= ") + shortestReal(hi);
    return std::string(loOpen ? "(" : "[") + shortestReal(lo) + ", " + shortestReal(hi) +
           (hiOpen ? ")" : "]");
}

bool isUtf8(std::string_view text) {
    for (std::size_t i = 0; i < text.size();) {
        const auto b = static_cast<unsigned char>(text[i]);
        // The sequence length a lead byte announces, and the smallest code point it may carry.
        const std::size_t n = b < 0x80           ? 1
                              : (b >> 5) == 0x6  ? 2
                              : (b >> 4) == 0xE  ? 3
                              : (b >> 3) == 0x1E ? 4
                                                 : 0;
        if (n == 0 || i + n > text.size()) return false;
        std::uint32_t cp = n == 1 ? b : b & (0x7Fu >> n);
        for (std::size_t k = 1; k < n; ++k) {
            const auto c = static_cast<unsigned char>(text[i + k]);
            if ((c >> 6) != 0x2) return false;
            cp = (cp << 6) | (c & 0x3Fu);
        }
        constexpr std::uint32_t least[] = {0, 0, 0x80, 0x800, 0x10000};
        if (cp < least[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
        i += n;
    }
    return true;
}

void requireUtf8Path(const std::string& option, const std::string& path) {
    if (!isUtf8(path))
        throw std::invalid_argument(option + ": the path is not UTF-8 text, which the files "
                                             "recording it are: rename it");
}

} // namespace granshear
