#include "io/Checkpoint.hpp"

#include "io/AtomicFile.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace granshear {

namespace {
constexpr const char* kMagic = "granshear-checkpoint 1";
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
