#include "io/Checkpoint.hpp"

#include "io/AtomicFile.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace granshear {

namespace {
constexpr const char* kMagic = "granshear-checkpoint 2";
}

double Checkpoint::get(const std::string& name) const {
    const auto& a = array(name);
    if (a.size() != 1) throw std::invalid_argument("checkpoint: '" + name + "' is not a scalar");
    return a[0];
}

const std::vector<double>& Checkpoint::array(const std::string& name) const {
    const auto it = numbers.find(name);
    if (it == numbers.end()) throw std::invalid_argument("checkpoint: '" + name + "' is missing");
    return it->second;
}

const std::vector<std::int64_t>& Checkpoint::integerArray(const std::string& name) const {
    const auto it = integers.find(name);
    if (it == integers.end()) throw std::invalid_argument("checkpoint: '" + name + "' is missing");
    return it->second;
}

void CheckpointLoader::field(const std::string& n, std::vector<int>& v) {
    v.clear();
    for (std::int64_t x : c.integerArray(n)) {
        if (x < INT32_MIN || x > INT32_MAX)
            throw std::invalid_argument("checkpoint: '" + n + "' holds " + std::to_string(x) +
                                        ", out of the range of an int");
        v.push_back(static_cast<int>(x));
    }
}

void CheckpointLoader::field(const std::string& n, std::int64_t& v) {
    const auto& a = c.integerArray(n);
    if (a.size() != 1) throw std::invalid_argument("checkpoint: '" + n + "' is not a scalar");
    v = a[0];
}

const std::string& Checkpoint::text(const std::string& name) const {
    const auto it = texts.find(name);
    if (it == texts.end()) throw std::invalid_argument("checkpoint: '" + name + "' is missing");
    return it->second;
}

void Checkpoint::write(const std::string& path) const {
    std::string out = std::string(kMagic) + "\n";
    char buf[64];
    for (const auto& [name, values] : numbers) {
        out += "numbers " + name + " " + std::to_string(values.size()) + "\n";
        for (double v : values) {
            std::snprintf(buf, sizeof buf, "%a\n", v);
            out += buf;
        }
    }
    for (const auto& [name, values] : integers) {
        out += "integers " + name + " " + std::to_string(values.size()) + "\n";
        for (std::int64_t v : values) out += std::to_string(v) + "\n";
    }
    for (const auto& [name, t] : texts) {
        out += "text " + name + " " + std::to_string(t.size()) + "\n";
        out += t;
        out += "\n";
    }
    out += "end\n";
    writeFileAtomically(path, out);
}

Checkpoint Checkpoint::read(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::invalid_argument(path + ": cannot read the checkpoint");
    auto fail = [&](const std::string& what) {
        throw std::invalid_argument(path + ": malformed checkpoint: " + what);
    };
    std::string line;
    if (!std::getline(in, line) || line != kMagic) fail("wrong header");
    Checkpoint c;
    while (std::getline(in, line)) {
        if (line == "end") return c;
        std::istringstream ls(line);
        std::string kind, name;
        std::size_t count = 0;
        if (!(ls >> kind >> name >> count)) fail("bad entry '" + line.substr(0, 60) + "'");
        if (kind == "numbers") {
            std::vector<double> v(count);
            for (double& x : v) {
                if (!std::getline(in, line)) fail("truncated in " + name);
                char* end = nullptr;
                x = std::strtod(line.c_str(), &end);
                if (end == line.c_str()) fail("bad number in " + name);
            }
            c.numbers[name] = std::move(v);
        } else if (kind == "integers") {
            std::vector<std::int64_t> v(count);
            for (std::int64_t& x : v) {
                if (!std::getline(in, line)) fail("truncated in " + name);
                char* end = nullptr;
                errno = 0;
                x = std::strtoll(line.c_str(), &end, 10);
                if (end == line.c_str() || *end != '\0' || errno != 0)
                    fail("bad integer in " + name);
            }
            c.integers[name] = std::move(v);
        } else if (kind == "text") {
            std::string t(count, '\0');
            if (!in.read(t.data(), static_cast<std::streamsize>(count)))
                fail("truncated in " + name);
            std::getline(in, line); // the newline after the text
            c.texts[name] = std::move(t);
        } else {
            fail("unknown entry kind '" + kind + "'");
        }
    }
    fail("no end marker (truncated)");
    return c;
}

} // namespace granshear
