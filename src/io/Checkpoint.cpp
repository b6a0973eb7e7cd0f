#include "io/Checkpoint.hpp"

#include "io/AtomicFile.hpp"
#include "io/TextFields.hpp"

#include <xxhash.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <new>
#include <set>
#include <type_traits>

namespace granshear {

namespace {
constexpr std::string_view kMagic = "granshear-checkpoint 3";
constexpr std::string_view kMagicPrefix = "granshear-checkpoint ";
constexpr std::string_view kChecksumPrefix = "checksum xxh3-64 ";
/// The checksum line: its prefix, 16 hex digits and a newline.
constexpr std::size_t kChecksumLine = kChecksumPrefix.size() + 16 + 1;
/// Checkpoints up to this size are read (a million disks take about 400 MB).
constexpr std::size_t kMaxCheckpointBytes = std::size_t{4} << 30;

std::string hexOf(XXH64_hash_t hash) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
    return hex;
}

std::string checksumHex(std::string_view body) {
    return hexOf(XXH3_64bits(body.data(), body.size()));
}

/// The first line names another version of the format: refused naming it.
void refuseOtherVersion(std::string_view bytes, const std::string& source) {
    const std::string_view first = bytes.substr(0, bytes.find('\n'));
    if (first.substr(0, kMagicPrefix.size()) != kMagicPrefix || first == kMagic) return;
    throw std::invalid_argument(source + ": checkpoint version " +
                                quoted(first.substr(kMagicPrefix.size())) +
                                "; this granshear reads version 3 only (checkpoints before 3 "
                                "carry no checksum): rerun it, or resume it with the granshear "
                                "that wrote it");
}

/// The bytes before the checksum line, once the line is present and matches them.
std::string_view verifiedBody(std::string_view bytes, const std::string& source) {
    const bool present =
        bytes.size() >= kChecksumLine && bytes.back() == '\n' &&
        bytes.substr(bytes.size() - kChecksumLine, kChecksumPrefix.size()) == kChecksumPrefix &&
        (bytes.size() == kChecksumLine || bytes[bytes.size() - kChecksumLine - 1] == '\n');
    // A file of an older version has no checksum line at all; a damaged one of this version
    // still has one, or its magic line.
    if (!present) refuseOtherVersion(bytes, source);
    const std::string_view body = bytes.substr(0, present ? bytes.size() - kChecksumLine : 0);
    if (!present || bytes.substr(body.size() + kChecksumPrefix.size(), 16) != checksumHex(body))
        throw std::invalid_argument(source + ": checksum mismatch (file altered or truncated)");
    return body;
}

bool validName(std::string_view n) {
    if (n.empty()) return false;
    for (char ch : n)
        if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
              ch == '_' || ch == '.'))
            return false;
    return true;
}

/// The body's lines, numbered from 1 for messages.
struct Lines {
    std::string_view text;
    std::size_t pos = 0;
    long line = 0;

    std::size_t left() const { return text.size() - pos; }
    bool next(std::string_view& out) {
        if (pos >= text.size()) return false;
        const std::size_t end = std::min(text.find('\n', pos), text.size());
        out = text.substr(pos, end - pos);
        pos = end + 1;
        ++line;
        return true;
    }
};

std::string shortest(double v) {
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, end);
}
} // namespace

void Checkpoint::refuse(const std::string& name, const std::string& what) const {
    const auto it = lines.find(name);
    const std::string where =
        it == lines.end() ? source : source + ":" + std::to_string(it->second);
    throw std::invalid_argument(where + ": " + name + ": " + what);
}

double Checkpoint::get(const std::string& name) const {
    const auto& a = array(name);
    if (a.size() != 1) refuse(name, "not a scalar (" + std::to_string(a.size()) + " values)");
    return a[0];
}

const std::vector<double>& Checkpoint::array(const std::string& name) const {
    const auto it = numbers.find(name);
    if (it == numbers.end()) refuse(name, "missing (as numbers)");
    return it->second;
}

const std::vector<std::int64_t>& Checkpoint::integerArray(const std::string& name) const {
    const auto it = integers.find(name);
    if (it == integers.end()) refuse(name, "missing (as integers)");
    return it->second;
}

const std::string& Checkpoint::text(const std::string& name) const {
    const auto it = texts.find(name);
    if (it == texts.end()) refuse(name, "missing (as text)");
    return it->second;
}

void CheckpointLoader::field(const std::string& n, std::vector<int>& v, FieldRule r) {
    v.clear();
    for (std::int64_t x : c.integerArray(n)) {
        if (x < INT32_MIN || x > INT32_MAX)
            c.refuse(n, "holds " + std::to_string(x) + ", out of the range of an int");
        v.push_back(static_cast<int>(x));
    }
    check(n, v, r);
}

void CheckpointLoader::field(const std::string& n, std::int64_t& v, FieldRule r) {
    const auto& a = c.integerArray(n);
    if (a.size() != 1) c.refuse(n, "not a scalar (" + std::to_string(a.size()) + " values)");
    v = a[0];
    check(n, a, r);
}

template <class T>
void CheckpointLoader::check(const std::string& n, const std::vector<T>& v, FieldRule r) {
    if (r.perDisk) {
        if (disks == 0) {
            if (v.empty()) c.refuse(n, "no disks");
            disks = v.size();
            countedBy = n;
        }
        if (v.size() != disks)
            c.refuse(n, std::to_string(v.size()) + " values where " + std::to_string(disks) +
                            " are needed (one per disk, as many as " + countedBy + " holds)");
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
        const double x = static_cast<double>(v[i]);
        if (x < r.min || x > r.max || (r.above && x == r.min))
            c.refuse(n, (r.perDisk ? "disk " : "value ") + std::to_string(i + 1) + " is " +
                            (std::is_integral_v<T> ? std::to_string(v[i]) : shortestReal(x)) +
                            ", allowed " + rangeText(r.min, r.max, r.above, false));
    }
}

template void CheckpointLoader::check(const std::string&, const std::vector<double>&, FieldRule);
template void CheckpointLoader::check(const std::string&, const std::vector<std::int64_t>&,
                                      FieldRule);
template void CheckpointLoader::check(const std::string&, const std::vector<int>&, FieldRule);

std::string Checkpoint::sealed(std::string body) {
    body += std::string(kChecksumPrefix) + checksumHex(body) + "\n";
    return body;
}

void Checkpoint::emit(const TextSink& sink) const {
    // In pieces of about 1 MiB, hashed as they pass: a million-disk checkpoint (~400 MB of text)
    // never stands whole in memory.
    const std::unique_ptr<XXH3_state_t, XXH_errorcode (*)(XXH3_state_t*)> hash(XXH3_createState(),
                                                                               XXH3_freeState);
    if (!hash || XXH3_64bits_reset(hash.get()) != XXH_OK) throw std::bad_alloc();
    std::string piece = std::string(kMagic) + "\n";
    const auto pass = [&](bool whenFull) {
        if (whenFull && piece.size() < (std::size_t{1} << 20)) return;
        XXH3_64bits_update(hash.get(), piece.data(), piece.size());
        sink(piece);
        piece.clear();
    };
    for (const auto& [name, values] : numbers) {
        piece += "numbers " + name + " " + std::to_string(values.size()) + "\n";
        for (double v : values) {
            piece += shortest(v) + "\n";
            pass(true);
        }
    }
    for (const auto& [name, values] : integers) {
        piece += "integers " + name + " " + std::to_string(values.size()) + "\n";
        for (std::int64_t v : values) {
            piece += std::to_string(v) + "\n";
            pass(true);
        }
    }
    for (const auto& [name, t] : texts) {
        piece += "text " + name + " " + std::to_string(t.size()) + "\n";
        pass(false);
        XXH3_64bits_update(hash.get(), t.data(), t.size());
        sink(t);
        piece += "\n";
    }
    piece += "end\n";
    pass(false);
    sink(std::string(kChecksumPrefix) + hexOf(XXH3_64bits_digest(hash.get())) + "\n");
}

std::string Checkpoint::format() const {
    std::string out;
    emit([&out](std::string_view piece) { out += piece; });
    return out;
}

void Checkpoint::write(const std::string& path) const {
    writeFileAtomically(path, [this](const TextSink& sink) { emit(sink); });
}

Checkpoint Checkpoint::read(const std::string& path) {
    return parse(readTextFile(path, kMaxCheckpointBytes), path);
}

Checkpoint Checkpoint::parse(std::string_view bytes, const std::string& source) {
    Lines in{verifiedBody(bytes, source)};
    FieldSource at{source, 1};
    std::string_view line;
    if (!in.next(line) || line != kMagic) {
        refuseOtherVersion(bytes, source);
        at.fail("not a granshear checkpoint (first line " + quoted(line) + ")");
    }
    Checkpoint c;
    c.source = source;
    while (in.next(line)) {
        at.line = in.line;
        if (line == "end") {
            if (in.left() != 0) at.fail("bytes after 'end' (before the checksum line)");
            return c;
        }
        // "<kind> <name> <count>", single spaces, nothing else.
        const std::size_t s1 = line.find(' '), s2 = line.find(' ', s1 + 1);
        if (s1 == std::string_view::npos || s2 == std::string_view::npos ||
            line.find(' ', s2 + 1) != std::string_view::npos)
            at.fail(quoted(line) + " is not an entry ('<kind> <name> <count>') or 'end'");
        const std::string_view kind = line.substr(0, s1);
        const std::string name(line.substr(s1 + 1, s2 - s1 - 1));
        if (!validName(name)) at.fail("entry name " + quoted(name) + " is not [A-Za-z0-9_.]+");
        if (c.lines.count(name)) {
            at.fail(name + ": a second entry of that name (the first on line " +
                    std::to_string(c.lines[name]) + ")");
        }
        const std::int64_t count = parseInteger(line.substr(s2 + 1), at, name + " count");
        // Each value takes a line of at least 2 bytes, a text its bytes and a newline.
        const std::size_t fits =
            kind == "text" ? (in.left() > 0 ? in.left() - 1 : 0) : in.left() / 2;
        if (count < 0 || static_cast<std::uint64_t>(count) > fits)
            at.fail(name + " count = " + std::to_string(count) + " is out of range 0.." +
                    std::to_string(fits) + " (the bytes left in the file)");
        const auto n = static_cast<std::size_t>(count);
        c.lines[name] = at.line;
        const auto value = [&](std::size_t k) {
            if (!in.next(line)) at.fail(name + " ends after " + std::to_string(k) + " values");
            at.line = in.line;
            return line;
        };
        const auto label = [&](std::size_t k) { return name + "[" + std::to_string(k) + "]"; };
        if (kind == "numbers") {
            std::vector<double>& v = c.numbers[name];
            v.reserve(n);
            for (std::size_t k = 0; k < n; ++k) v.push_back(parseReal(value(k), at, label(k)));
        } else if (kind == "integers") {
            std::vector<std::int64_t>& v = c.integers[name];
            v.reserve(n);
            for (std::size_t k = 0; k < n; ++k) v.push_back(parseInteger(value(k), at, label(k)));
        } else if (kind == "text") {
            c.texts[name] = std::string(in.text.substr(in.pos, n));
            in.pos += n;
            if (in.pos == in.text.size() || in.text[in.pos] != '\n')
                at.fail(name + ": no newline after its " + std::to_string(n) + " bytes of text");
            ++in.pos;
            for (std::size_t k = in.pos - n - 1; k < in.pos; ++k) in.line += in.text[k] == '\n';
        } else {
            at.fail("unknown entry kind " + quoted(kind) + " (numbers, integers, text)");
        }
    }
    at.line = in.line;
    at.fail("no 'end' line (truncated)");
}

} // namespace granshear
