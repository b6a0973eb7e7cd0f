#pragma once
/// \file TextFields.hpp
/// Strict reading of text input files: a number parses whole or the file is refused, with the
/// file, the line and the field named. Used by the data-file, dump and CSV readers.

#include "io/Sha256.hpp"

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace granshear {

/// Lines a reader reserves room for before it has read them: a header's count is a claim until
/// the lines are there (a sparse file of any apparent size costs nothing on disk).
inline constexpr std::int64_t kMaxReservedLines = 1 << 20;

/// Where a field came from, for messages: "path:line: <field>".
struct FieldSource {
    const std::string& path;
    long line = 0;

    [[noreturn]] void fail(const std::string& what) const;
};

/// Whole-field parses. The text must be a complete number with nothing before or after it:
/// `1,5`, `9.35abc`, `92.5` as an integer are refused, as are inf and nan for reals.
double parseReal(std::string_view text, const FieldSource& at, const std::string& field);
std::int64_t parseInteger(std::string_view text, const FieldSource& at, const std::string& field);

/// Numbers and bounds in messages and files people read (the scene's, the readers', the
/// checkpoint's refusals).
/// A number as the shortest text that reads back to the same double ("0.85", "1e-12").
std::string shortestReal(double v);

/// Appends a double as printf's "%.17g" writes it (what data files and dumps hold: every double
/// to the bit), or an integer in decimal. std::to_chars with that format and precision writes
/// printf's bytes without its multiprecision arithmetic.
void appendField(std::string& out, double v);
template <class Integer>
void appendField(std::string& out, Integer v) {
    static_assert(std::is_integral_v<Integer>, "a double or an integer");
    char buf[24];
    out.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}
/// Appends the fields with one space between them, and a newline.
template <class First, class... Rest>
void appendLine(std::string& out, const First& first, const Rest&... rest) {
    appendField(out, first);
    ((out += ' ', appendField(out, rest)), ...);
    out += '\n';
}

/// A range of reals as messages state it: "(0, 2]"; an infinite end is no bound at all, "> 0",
/// "<= 1", "any finite number" (never "1.797e308" or its 309 digits).
std::string rangeText(double lo, double hi, bool loOpen, bool hiOpen);

/// An integer bound as messages state it: a type's largest value reads "2^63 - 1", not its
/// 19 or 20 digits.
template <class T>
std::string integerText(T v) {
    if (v == std::numeric_limits<T>::max())
        return "2^" + std::to_string(std::numeric_limits<T>::digits) + " - 1";
    return std::to_string(v);
}

/// True when `text` is well-formed UTF-8 (no overlong forms, surrogates or code points beyond
/// U+10FFFF): what a path must be before scene.toml and summary.json, which are UTF-8, record it.
bool isUtf8(std::string_view text);
/// Refuses (std::invalid_argument naming `option`) a path that is not UTF-8: the TOML and JSON
/// files that record it are UTF-8 text, and a path they cannot hold could not be run again.
void requireUtf8Path(const std::string& option, const std::string& path);

/// Significant decimal digits written in a number's text ("0.000123" has 3, "1.5e-3" 2,
/// "0.10000000000000001" 17): how much of a double the writer kept.
int significantDigits(std::string_view text);

/// What printing may have moved the numbers of one column (issue 22 §3). Each number's text
/// bounds its own rounding by half the place value of its last digit, whatever the format. A
/// writer that drops trailing zeros (%g, %.17g) printed every number to the column's most
/// significant digits, so a short one ("2", "0.5") is exact to those digits. A fixed-point
/// writer (%.Nf) shows the same count of decimals in every number, and a small one keeps few
/// digits ("0.000000004895"): only its own last digit says what it kept. A column counts as
/// fixed-point when its numbers without an exponent all show the same decimals and something
/// only %.Nf prints says so: a trailing zero, a number below 1e-4 (%g gives it an exponent), or
/// numbers of different decades. In doubt it is taken as %g: that never loosens a tolerance.
class PrintedPrecision {
public:
    /// Half the place value of the text's last digit ("0.0125" 5e-5, "1.5e-3" 5e-5, "2" 0.5).
    static double halfUnitOf(std::string_view text);
    void add(std::string_view text, double value);
    bool fixedPoint() const { return decimals_ >= 0 && sameDecimals_ && fixedEvidence_; }
    /// The rounding bound of a number of the column, given its own halfUnitOf.
    double bound(double value, double ownHalfUnit) const;

private:
    int digits_ = 0;    ///< most significant digits of a non-zero number
    int decimals_ = -1; ///< decimals of the numbers without an exponent (−1: none seen)
    int decade_ = 1000; ///< the decade of the first non-zero number without an exponent
    bool sameDecimals_ = true, fixedEvidence_ = false;
};

/// Whitespace-separated fields of `line` before any '#' comment.
std::vector<std::string_view> splitFields(std::string_view line);

/// At most 60 characters of `text`, control characters shown as '?', for messages that quote
/// input (a 5 MB line or binary garbage is not echoed whole).
std::string excerpt(std::string_view text);
/// The excerpt in single quotes.
std::string quoted(std::string_view text);

/// A text file read line by line in pieces of 1 MiB, so a million-disk data file never sits
/// in memory whole; its SHA-256 is taken over the bytes as they pass.
class TextFile {
public:
    /// Refuses, naming the path, what is not a regular file (a directory, a device, a FIFO:
    /// checked before it is opened for reading) and files larger than maxBytes.
    TextFile(std::string path, std::size_t maxBytes);
    /// Bytes already in memory (a fuzzer's input, say), named `name` in messages.
    static TextFile fromBytes(std::string name, std::string bytes);
    /// The next line without its LF or CRLF; false at the end of the file. The view lives
    /// until the next call.
    bool next(std::string_view& line);
    long line() const { return line_; }         ///< 1-based number of the line next() returned
    std::size_t bytes() const { return size_; } ///< the file's size when it was opened
    /// Lower-case hex SHA-256 of all the file's bytes (what next() has not reached is read).
    std::string sha256();
    const std::string& path() const { return path_; }

private:
    friend std::string readTextFile(const std::string& path, std::size_t maxBytes);
    TextFile() = default;
    bool fill(); ///< appends the next piece to buf_; false at the end of the file
    std::string path_, buf_;
    std::size_t pos_ = 0, size_ = 0, read_ = 0, maxBytes_ = 0;
    std::unique_ptr<std::ifstream> in_; ///< absent for fromBytes
    Sha256 hash_;
    long line_ = 0;
};

/// The whole of a small text file (a scene, a summary, a checkpoint), refused as TextFile
/// refuses it.
std::string readTextFile(const std::string& path, std::size_t maxBytes);

/// Refuses (std::invalid_argument naming the path) a path that is not a regular file or is
/// larger than maxBytes, without opening it.
void requireRegularFile(const std::string& path, std::size_t maxBytes);

} // namespace granshear
