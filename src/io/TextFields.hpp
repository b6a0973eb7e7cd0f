#pragma once
/// \file TextFields.hpp
/// Strict reading of text input files: a number parses whole or the file is refused, with the
/// file, the line and the field named. Used by the data-file, dump and CSV readers.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace granshear {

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

/// Significant decimal digits written in a number's text ("0.000123" has 3, "1.5e-3" 2,
/// "0.10000000000000001" 17): how much of a double the writer kept.
int significantDigits(std::string_view text);

/// Whitespace-separated fields of `line` before any '#' comment.
std::vector<std::string_view> splitFields(std::string_view line);

/// A text file as lines, each without its line ending (LF or CRLF). Refuses a path that is not
/// a regular file (a directory, a device) and files larger than maxBytes, naming the path.
std::vector<std::string> readLines(const std::string& path, std::size_t maxBytes,
                                   std::size_t* bytes = nullptr);

} // namespace granshear
