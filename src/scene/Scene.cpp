#include "scene/Scene.hpp"

#include "io/TextFields.hpp"
#include "scene/SceneSchema.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string_view>

namespace granshear {

EngineOptions RunSpec::engineOptions() const {
    EngineOptions o;
    o.skin = skin;
    o.pairTest = pairLoop == "branch"  ? EngineOptions::PairTest::Branch
                 : pairLoop == "weigh" ? EngineOptions::PairTest::Weigh
                                       : EngineOptions::PairTest::Auto;
    o.instructions = instructions == "baseline" ? EngineOptions::Instructions::Baseline
                     : instructions == "avx2"   ? EngineOptions::Instructions::Avx2
                                                : EngineOptions::Instructions::Auto;
    return o;
}

const char* defaultSceneText() {
    static const std::string text = "# granshear default scene: the paper's N0 ~ 1024 at phi = "
                                    "0.85, sheared at u/L_y = 1e-3\n" +
                                    sceneToToml(Scene{});
    return text.c_str();
}

const char* modeName(ShearSpec::Mode m) {
    switch (m) {
    case ShearSpec::Mode::None:
        return "none";
    case ShearSpec::Mode::Velocity:
        return "velocity";
    case ShearSpec::Mode::Force:
        return "force";
    }
    return "?";
}

namespace {

[[noreturn]] void fail(const std::string& source, const SceneKey& k, const std::string& what) {
    throw SceneError(source + ": [" + k.table + "] " + k.name + " " + what);
}

/// One key's TOML value, checked against its type and allowed values.
SceneKey::Value readValue(const toml::node& n, const SceneKey& k, const std::string& source) {
    using Type = SceneKey::Type;
    switch (k.type) {
    case Type::Real: {
        double v;
        if (auto d = n.value_exact<double>())
            v = *d;
        else if (auto i = n.value_exact<std::int64_t>())
            v = static_cast<double>(*i);
        else
            fail(source, k, "must be a number");
        const bool below = k.loOpen ? v <= k.lo : v < k.lo;
        const bool above = k.hiOpen ? v >= k.hi : v > k.hi;
        if (!std::isfinite(v) || below || above)
            fail(source, k,
                 "= " + shortestReal(v) + " is out of range: allowed " + k.allowedText());
        return v;
    }
    case Type::Integer: {
        auto i = n.value_exact<std::int64_t>();
        if (!i) fail(source, k, "must be an integer");
        if (*i < k.intLo || *i > k.intHi)
            fail(source, k,
                 "= " + std::to_string(*i) + " is out of range: allowed " + k.allowedText());
        return *i;
    }
    case Type::Boolean: {
        auto b = n.value_exact<bool>();
        if (!b) fail(source, k, "must be true or false");
        return *b;
    }
    case Type::String: {
        auto s = n.value_exact<std::string>();
        if (!s) fail(source, k, "must be a string");
        if (!k.choices.empty() &&
            std::find(k.choices.begin(), k.choices.end(), *s) == k.choices.end())
            fail(source, k, "= \"" + *s + "\" is not allowed: " + k.allowedText());
        return *s;
    }
    }
    fail(source, k, "has an unknown type");
}

const SceneKey& keyNamed(const char* table, const char* name) {
    for (const auto& k : sceneSchema())
        if (std::string_view(k.table) == table && std::string_view(k.name) == name) return k;
    throw std::logic_error(std::string("scene schema has no [") + table + "] " + name);
}

/// A TOML string: literal ('...') when it can be, else basic with escapes.
std::string tomlString(const std::string& s) {
    bool literal = true;
    for (unsigned char c : s)
        if (c == '\'' || (c < 0x20 && c != '\t') || c == 0x7f) literal = false;
    if (literal) return "'" + s + "'";
    std::string out = "\"";
    for (unsigned char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += static_cast<char>(c);
        } else if (c < 0x20 || c == 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else
            out += static_cast<char>(c);
    }
    return out + "\"";
}

std::string tomlValue(const SceneKey::Value& v) {
    if (const auto* d = std::get_if<double>(&v)) {
        std::string t = shortestReal(*d);
        // A float stays a float in TOML ("1" would read back as an integer).
        if (t.find_first_of(".en") == std::string::npos) t += ".0";
        return t;
    }
    if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
    if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
    return tomlString(std::get<std::string>(v));
}

} // namespace

Scene parseScene(const std::string& text, const std::string& source) {
    toml::table root;
    try {
        root = toml::parse(text, source);
    } catch (const toml::parse_error& e) {
        std::ostringstream msg;
        msg << source << ":" << e.source().begin.line << ":" << e.source().begin.column
            << ": malformed TOML: " << e.description();
        throw SceneError(msg.str());
    }
    const auto& tables = sceneTables();
    for (const auto& [k, v] : root) {
        const std::string key(k.str());
        if (std::find(tables.begin(), tables.end(), key) == tables.end()) {
            std::string list;
            for (const auto& t : tables) list += (list.empty() ? "[" : ", [") + t + "]";
            throw SceneError(source + ": [" + key + "] is not a known table: allowed " + list);
        }
        if (!v.is_table()) throw SceneError(source + ": " + key + " must be a table");
        for (const auto& [name, value] : *v.as_table()) {
            bool known = false;
            for (const auto& sk : sceneSchema())
                known = known || (sk.table == key && sk.name == name.str());
            if (!known)
                throw SceneError(source + ": [" + key + "] " + std::string(name.str()) +
                                 " is not a known key");
        }
    }

    Scene s;
    s.source = source;
    for (const auto& k : sceneSchema())
        if (const toml::node* n = root.at_path(std::string(k.table) + "." + k.name).node())
            k.set(s, readValue(*n, k, source));

    // Rules across keys.
    auto given = [&](const char* table, const char* name) {
        return root.at_path(std::string(table) + "." + name).node() != nullptr;
    };
    // A periodic scene has no walls to move: without a mode it shears nothing (so preparing its
    // packing needs neither a mode nor a run length; running it needs a time, below and at run).
    if (!s.packing.walls && !given("shear", "mode")) s.shear.mode = ShearSpec::Mode::None;
    const std::string mode = modeName(s.shear.mode);
    if (s.shear.mode != ShearSpec::Mode::None && !s.packing.walls)
        fail(source, keyNamed("shear", "mode"),
             "= \"" + mode + "\" needs walls: set [packing] walls = true or mode = \"none\"");
    if (s.shear.linearProfile && s.shear.mode == ShearSpec::Mode::None)
        fail(source, keyNamed("shear", "linear_profile"), "needs mode = \"velocity\" or \"force\"");
    const SceneKey& time = keyNamed("run", "time");
    const bool hasTime = given("run", "time");
    if (hasTime && given("run", "strain")) fail(source, time, "and strain are exclusive: give one");
    if (hasTime) s.run.strain = 0.0;
    if (!hasTime && s.shear.mode == ShearSpec::Mode::Force)
        fail(source, time,
             "is required for shear mode \"" + mode +
                 "\" (strain-based ends need a constant velocity): allowed " + time.allowedText());
    return s;
}

Scene loadScene(const std::string& path) {
    // A directory, device or FIFO is refused before it is opened; scenes are small.
    std::string text;
    try {
        text = readTextFile(path, std::size_t{16} << 20);
    } catch (const std::exception& e) {
        throw SceneError(std::string(e.what()) + " (the scene file)");
    }
    Scene s = parseScene(text, path);
    // A relative `from` names a file beside the scene, wherever the scene is run from; made
    // absolute, it names the same file in whatever directory the scene is printed or copied to.
    const std::filesystem::path from(s.packing.from);
    if (!from.empty() && from.is_relative())
        s.packing.from = std::filesystem::absolute(std::filesystem::path(path).parent_path() / from)
                             .lexically_normal();
    return s;
}

std::string sceneToToml(const Scene& s) {
    std::string out, table;
    for (const auto& k : sceneSchema()) {
        if (table != k.table) {
            out += (table.empty() ? "[" : "\n[") + std::string(k.table) + "]\n";
            table = k.table;
        }
        if (k.isSet(s))
            out += std::string(k.name) + " = " + tomlValue(k.get(s)) + "  # " +
                   (*k.unit ? k.unit : "—") + "\n";
        else
            out += "# " + std::string(k.name) + ": " + k.unsetText + "\n";
    }
    return out;
}

} // namespace granshear
