#include "scene/Scene.hpp"

#include "io/TextFields.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace granshear {

const char* defaultSceneText() {
    return R"(# granshear default scene: the paper's N0 ~ 1024 at phi = 0.85, sheared at u/L_y = 1e-3
[packing]
N0 = 1024
phi = 0.85
seed = 1
boundary_thickness = 2.0

[interaction]
epsilon = 1.0
damping = 0.0375
size_ratio = 1.4

[shear]
mode = "velocity"
rate = 1e-3

[run]
strain = 1.0
dt = 0.05
sample_every = 10
engine = "cells"
)";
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

/// Reads one table, refusing keys it does not know and values of the wrong type or range.
class TableReader {
public:
    TableReader(const toml::table* t, std::string source, std::string name)
        : t_(t), source_(std::move(source)), name_(std::move(name)) {}

    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw SceneError(source_ + ": [" + name_ + "] " + key + " " + what);
    }

    void real(const char* key, double& out, double lo, double hi, bool loOpen = false) {
        const toml::node* n = get(key);
        if (!n) return;
        double v;
        if (auto d = n->value_exact<double>())
            v = *d;
        else if (auto i = n->value_exact<std::int64_t>())
            v = static_cast<double>(*i);
        else
            fail(key, "must be a number");
        std::ostringstream range;
        range << (loOpen ? "(" : "[") << lo << ", " << hi << "]";
        if (!std::isfinite(v) || (loOpen ? v <= lo : v < lo) || v > hi) {
            std::ostringstream msg;
            msg << "= " << v << " is out of range: allowed " << range.str();
            fail(key, msg.str());
        }
        out = v;
    }
    void integer(const char* key, long& out, long lo, long hi) {
        const toml::node* n = get(key);
        if (!n) return;
        auto i = n->value_exact<std::int64_t>();
        if (!i) fail(key, "must be an integer");
        if (*i < lo || *i > hi)
            fail(key, "= " + std::to_string(*i) + " is out of range: allowed integers in [" +
                          std::to_string(lo) + ", " + std::to_string(hi) + "]");
        out = static_cast<long>(*i);
    }
    void seed(const char* key, std::uint64_t& out) {
        long v = static_cast<long>(out);
        integer(key, v, 0, std::numeric_limits<long>::max());
        out = static_cast<std::uint64_t>(v);
    }
    void boolean(const char* key, bool& out) {
        const toml::node* n = get(key);
        if (!n) return;
        auto b = n->value_exact<bool>();
        if (!b) fail(key, "must be true or false");
        out = *b;
    }
    void text(const char* key, std::string& out, const std::set<std::string>& allowed = {}) {
        const toml::node* n = get(key);
        if (!n) return;
        auto s = n->value_exact<std::string>();
        if (!s) fail(key, "must be a string");
        if (!allowed.empty() && !allowed.count(*s)) {
            std::string list;
            for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
            fail(key, "= \"" + *s + "\" is not allowed: one of " + list);
        }
        out = *s;
    }
    bool has(const char* key) const { return t_ && t_->contains(key); }
    /// After reading: any key not asked for is an error.
    void finish() const {
        if (!t_) return;
        for (const auto& [k, v] : *t_)
            if (!seen_.count(std::string(k.str())))
                fail(std::string(k.str()), "is not a known key");
    }

private:
    const toml::node* get(const char* key) {
        seen_.insert(key);
        return t_ ? t_->get(key) : nullptr;
    }
    const toml::table* t_;
    std::string source_, name_;
    std::set<std::string> seen_;
};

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
    for (const auto& [k, v] : root) {
        const std::string key(k.str());
        if (key != "packing" && key != "interaction" && key != "shear" && key != "run")
            throw SceneError(
                source + ": [" + key +
                "] is not a known table: allowed [packing], [interaction], [shear], [run]");
        if (!v.is_table()) throw SceneError(source + ": " + key + " must be a table");
    }
    auto table = [&](const char* name) { return root[name].as_table(); };

    Scene s;
    s.source = source;
    constexpr double big = 1e300;
    {
        TableReader r(table("packing"), source, "packing");
        r.text("from", s.packing.from);
        r.text("from_sha256", s.packing.fromSha256);
        r.integer("N0", s.packing.N0, 2, 100000000);
        r.real("phi", s.packing.phi, 0.0, 2.0, true);
        r.seed("seed", s.packing.seed);
        r.real("boundary_thickness", s.packing.boundaryThickness, 0.0, 1e6);
        r.boolean("walls", s.packing.walls);
        r.text("minimizer", s.packing.minimizer, {"cg", "fire", "none"});
        r.real("force_tolerance", s.packing.forceTolerance, 0.0, 1.0, true);
        r.finish();
    }
    {
        TableReader r(table("interaction"), source, "interaction");
        r.real("epsilon", s.interaction.epsilon, 0.0, big, true);
        r.real("damping", s.interaction.damping, 0.0, big);
        r.real("size_ratio", s.sizeRatio, 1.0, 100.0);
        r.real("mass", s.mass, 0.0, big, true);
        r.finish();
    }
    {
        TableReader r(table("shear"), source, "shear");
        std::string mode = modeName(s.shear.mode);
        r.text("mode", mode, {"none", "velocity", "force"});
        s.shear.mode = mode == "none"       ? ShearSpec::Mode::None
                       : mode == "velocity" ? ShearSpec::Mode::Velocity
                                            : ShearSpec::Mode::Force;
        r.real("rate", s.shear.rate, 0.0, 10.0, true);
        r.real("stress", s.shear.stress, -big, big);
        r.boolean("linear_profile", s.shear.linearProfile);
        r.real("stop_window", s.shear.stopWindow, 0.0, big, true);
        r.real("stop_strain", s.shear.stopStrain, 0.0, big, true);
        r.real("flow_strain", s.shear.flowStrain, 0.0, big, true);
        r.finish();
        if (s.shear.mode != ShearSpec::Mode::None && !s.packing.walls)
            r.fail("mode",
                   "= \"" + mode + "\" needs walls: set [packing] walls = true or mode = \"none\"");
        if (s.shear.linearProfile && s.shear.mode == ShearSpec::Mode::None)
            r.fail("linear_profile", "needs mode = \"velocity\" or \"force\"");
    }
    {
        TableReader r(table("run"), source, "run");
        const bool hasTime = r.has("time");
        r.real("strain", s.run.strain, 0.0, big, true);
        r.real("time", s.run.time, 0.0, big, true);
        if (hasTime && r.has("strain")) r.fail("time", "and strain are exclusive: give one");
        if (hasTime) s.run.strain = 0.0;
        if (!hasTime && s.shear.mode != ShearSpec::Mode::Velocity)
            r.fail("time", "is required for shear mode \"" + std::string(modeName(s.shear.mode)) +
                               "\" (strain-based ends need a constant velocity): allowed (0, inf)");
        r.real("dt", s.run.dt, 0.0, 10.0, true);
        r.integer("sample_every", s.run.sampleEvery, 1, 1000000000);
        r.real("average_from", s.run.averageFrom, 0.0, big);
        r.real("bin_width", s.run.binWidth, 0.0, 1e6, true);
        r.text("engine", s.run.engine, {"cells", "reference"});
        r.real("skin", s.run.skin, 0.0, 100.0, true);
        r.integer("checkpoint_every", s.run.checkpointEvery, 0, 1000000000000L);
        r.integer("dump_every", s.run.dumpEvery, 0, 1000000000000L);
        r.boolean("allow_unstable_dt", s.run.allowUnstableDt);
        r.boolean("progress", s.run.progress);
        r.finish();
    }
    return s;
}

Scene loadScene(const std::string& path) {
    try { // a directory, device or FIFO is refused before it is opened; scenes are small
        requireRegularFile(path, std::size_t{16} << 20);
    } catch (const std::invalid_argument& e) {
        throw SceneError(std::string(e.what()) + " (the scene file)");
    }
    std::ifstream in(path);
    if (!in) throw SceneError(path + ": cannot read the scene file");
    std::stringstream buf;
    buf << in.rdbuf();
    return parseScene(buf.str(), path);
}

std::string sceneToToml(const Scene& s) {
    toml::table packing{{"N0", s.packing.N0},
                        {"phi", s.packing.phi},
                        {"boundary_thickness", s.packing.boundaryThickness},
                        {"walls", s.packing.walls},
                        {"minimizer", s.packing.minimizer},
                        {"force_tolerance", s.packing.forceTolerance}};
    if (s.packing.seedKnown) packing.insert("seed", static_cast<std::int64_t>(s.packing.seed));
    if (!s.packing.from.empty()) packing.insert("from", s.packing.from);
    if (!s.packing.fromSha256.empty()) packing.insert("from_sha256", s.packing.fromSha256);
    toml::table run{{"dt", s.run.dt},
                    {"sample_every", s.run.sampleEvery},
                    {"average_from", s.run.averageFrom},
                    {"bin_width", s.run.binWidth},
                    {"engine", s.run.engine},
                    {"skin", s.run.skin},
                    {"checkpoint_every", s.run.checkpointEvery},
                    {"dump_every", s.run.dumpEvery},
                    {"allow_unstable_dt", s.run.allowUnstableDt},
                    {"progress", s.run.progress}};
    if (s.run.time > 0.0)
        run.insert("time", s.run.time);
    else
        run.insert("strain", s.run.strain);
    toml::table root{{"packing", packing},
                     {"interaction", toml::table{{"epsilon", s.interaction.epsilon},
                                                 {"damping", s.interaction.damping},
                                                 {"size_ratio", s.sizeRatio},
                                                 {"mass", s.mass}}},
                     {"shear", toml::table{{"mode", modeName(s.shear.mode)},
                                           {"rate", s.shear.rate},
                                           {"stress", s.shear.stress},
                                           {"linear_profile", s.shear.linearProfile},
                                           {"stop_window", s.shear.stopWindow},
                                           {"stop_strain", s.shear.stopStrain},
                                           {"flow_strain", s.shear.flowStrain}}},
                     {"run", run}};
    std::ostringstream out;
    out << root << "\n";
    return out.str();
}

} // namespace granshear
