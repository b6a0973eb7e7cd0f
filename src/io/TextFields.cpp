#include "io/TextFields.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sys/stat.h>

namespace granshear {

void FieldSource::fail(const std::string& what) const {
    throw std::invalid_argument(path + ":" + std::to_string(line) + ": " + what);
}

namespace {
std::string quoted(std::string_view t) {
    std::string q(1, '\'');
    q.append(t); // appended, not "'" + s: GCC 12 warns falsely (-Wrestrict) on that form
    q.push_back('\'');
    return q;
}
} // namespace

double parseReal(std::string_view t, const FieldSource& at, const std::string& field) {
    double v = 0.0;
    const char* end = t.data() + t.size();
    const char* begin = t.data() + (!t.empty() && t.front() == '+' ? 1 : 0);
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (t.empty() || ec != std::errc{} || ptr != end)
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
    if (t.empty() || ec != std::errc{} || ptr != end)
        at.fail(field + " = " + quoted(t) + " is not an integer");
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

std::vector<std::string> readLines(const std::string& path, std::size_t maxBytes,
                                   std::size_t* bytes) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw std::invalid_argument(path + ": cannot read the file");
    if (!S_ISREG(st.st_mode))
        throw std::invalid_argument(path + ": not a regular file (a directory or a device?)");
    if (static_cast<std::size_t>(st.st_size) > maxBytes)
        throw std::invalid_argument(path + ": " + std::to_string(st.st_size) +
                                    " bytes is larger than the limit of " +
                                    std::to_string(maxBytes) + " bytes");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::invalid_argument(path + ": cannot read the file");
    std::vector<std::string> lines;
    std::string line;
    std::size_t total = 0;
    while (std::getline(in, line)) {
        total += line.size() + 1;
        if (total > maxBytes + 1)
            throw std::invalid_argument(path + ": grew beyond the limit of " +
                                        std::to_string(maxBytes) + " bytes while being read");
        if (!line.empty() && line.back() == '\r') line.pop_back();
        lines.push_back(std::move(line));
    }
    if (bytes) *bytes = total;
    return lines;
}

} // namespace granshear
