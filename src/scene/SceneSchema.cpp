#include "scene/SceneSchema.hpp"
#include "core/Threads.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string_view>
#include <type_traits>

namespace granshear {

std::string SceneKey::allowedText() const {
    switch (type) {
    case Type::Real:
        return rangeText(lo, hi, loOpen, hiOpen);
    case Type::Integer:
        return "integers in [" + integerText(intLo) + ", " + integerText(intHi) + "]";
    case Type::Boolean:
        return "true or false";
    case Type::String: {
        if (choices.empty()) return anyText;
        std::string list;
        for (const auto& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
        return "one of " + list;
    }
    }
    return "";
}

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
using Value = SceneKey::Value;
using Type = SceneKey::Type;

/// Accessors of a member of a part of the Scene (`s.packing.N0`) or of the Scene itself.
template <class Part, class T>
auto at(Part Scene::*part, T Part::*member) {
    return [=](auto& s) -> auto& {
        return (s.*part).*member;
    };
}
template <class T>
auto at(T Scene::*member) {
    return [=](auto& s) -> auto& {
        return s.*member;
    };
}

struct Range {
    double lo, hi;
    bool loOpen, hiOpen;
};
constexpr Range positive{0.0, inf, true, true};
constexpr Range nonNegative{0.0, inf, false, true};

SceneKey base(const char* table, const char* name, Type type, const char* unit,
              const char* meaning) {
    SceneKey k;
    k.table = table, k.name = name, k.type = type, k.unit = unit, k.meaning = meaning;
    k.isSet = [](const Scene&) { return true; };
    return k;
}

template <class Acc>
SceneKey real(const char* table, const char* name, Acc acc, const char* unit, Range r,
              const char* meaning) {
    SceneKey k = base(table, name, Type::Real, unit, meaning);
    k.lo = r.lo, k.hi = r.hi, k.loOpen = r.loOpen, k.hiOpen = r.hiOpen;
    k.get = [acc](const Scene& s) -> Value { return acc(s); };
    k.set = [acc](Scene& s, const Value& v) { acc(s) = std::get<double>(v); };
    return k;
}

template <class Acc>
SceneKey integer(const char* table, const char* name, Acc acc, const char* unit, std::int64_t lo,
                 std::int64_t hi, const char* meaning) {
    SceneKey k = base(table, name, Type::Integer, unit, meaning);
    k.intLo = lo, k.intHi = hi;
    k.get = [acc](const Scene& s) -> Value { return static_cast<std::int64_t>(acc(s)); };
    k.set = [acc](Scene& s, const Value& v) {
        auto& m = acc(s);
        m = static_cast<std::remove_reference_t<decltype(m)>>(std::get<std::int64_t>(v));
    };
    return k;
}

template <class Acc>
SceneKey boolean(const char* table, const char* name, Acc acc, const char* meaning) {
    SceneKey k = base(table, name, Type::Boolean, "", meaning);
    k.get = [acc](const Scene& s) -> Value { return acc(s); };
    k.set = [acc](Scene& s, const Value& v) { acc(s) = std::get<bool>(v); };
    return k;
}

template <class Acc>
SceneKey text(const char* table, const char* name, Acc acc, std::vector<std::string> choices,
              const char* meaning) {
    SceneKey k = base(table, name, Type::String, "", meaning);
    k.choices = std::move(choices);
    k.get = [acc](const Scene& s) -> Value { return acc(s); };
    k.set = [acc](Scene& s, const Value& v) { acc(s) = std::get<std::string>(v); };
    return k;
}

SceneKey unsetWhenEmpty(SceneKey k, const char* anyText, const char* unsetText) {
    k.anyText = anyText;
    k.unsetText = unsetText;
    auto get = k.get;
    k.isSet = [get](const Scene& s) { return !std::get<std::string>(get(s)).empty(); };
    return k;
}

SceneKey resultNeutral(SceneKey k) {
    k.changesResults = false;
    return k;
}

std::vector<SceneKey> makeSchema() {
    const auto P = &Scene::packing;
    const auto S = &Scene::shear;
    const auto R = &Scene::run;
    constexpr std::int64_t longMax = std::numeric_limits<long>::max();
    std::vector<SceneKey> k;
    // [packing]
    k.push_back(unsetWhenEmpty(text("packing", "from", at(P, &PackingSpec::from), {},
                                    "start from this LAMMPS data file instead of preparing one"),
                               "path", "none: prepare the packing"));
    k.push_back(resultNeutral(
        unsetWhenEmpty(text("packing", "from_sha256", at(P, &PackingSpec::fromSha256), {},
                            "the SHA-256 the `from` file must have (runs from a file record it)"),
                       "hex", "none: not checked")));
    k.push_back(integer("packing", "N0", at(P, &PackingSpec::N0), "disks", 2, 100000000,
                        "target number of bulk disks"));
    k.push_back(real("packing", "phi", at(P, &PackingSpec::phi), "",
                     {0.0, kLargestPhi, true, false}, "packing fraction of the quench box"));
    {
        SceneKey seed = integer("packing", "seed", at(P, &PackingSpec::seed), "", 0, longMax,
                                "placement seed (fixes every bit)");
        seed.isSet = [](const Scene& s) { return s.packing.seedKnown; };
        seed.unsetText = "unknown: the `from` file records none";
        // A seed given is a seed known.
        seed.set = [](Scene& s, const Value& v) {
            s.packing.seed = static_cast<std::uint64_t>(std::get<std::int64_t>(v));
            s.packing.seedKnown = true;
        };
        k.push_back(std::move(seed));
    }
    k.push_back(real("packing", "boundary_thickness", at(P, &PackingSpec::boundaryThickness), "σ",
                     {0.0, 1e6, false, false}, "h, height of each boundary layer"));
    k.push_back(boolean("packing", "walls", at(P, &PackingSpec::walls),
                        "false: periodic L × L box of N0 disks, no walls (`mode = \"none\"`)"));
    k.push_back(text("packing", "minimizer", at(P, &PackingSpec::minimizer),
                     {"cg", "lbfgs", "fire", "none"},
                     "quench method; \"none\" keeps the random placement (overlaps and all)"));
    k.push_back(real("packing", "force_tolerance", at(P, &PackingSpec::forceTolerance), "ε/σ",
                     {0.0, 1.0, true, false}, "quench stops when max |F_i| is below"));
    // [interaction]
    const auto I = &Scene::interaction;
    k.push_back(real("interaction", "epsilon", at(I, &Interaction::epsilon), "ε", positive,
                     "spring energy scale"));
    k.push_back(real("interaction", "damping", at(I, &Interaction::damping), "√(mε)/σ", nonNegative,
                     "normal damping b"));
    k.push_back(real("interaction", "size_ratio", at(&Scene::sizeRatio), "",
                     {1.0, 100.0, false, false}, "σ_large/σ_small"));
    k.push_back(real("interaction", "mass", at(&Scene::mass), "m", positive, "mass of every disk"));
    // [shear]
    {
        SceneKey mode = base("shear", "mode", Type::String, "", "how the top boundary moves");
        mode.choices = {"none", "velocity", "force"};
        mode.get = [](const Scene& s) -> Value { return std::string(modeName(s.shear.mode)); };
        mode.set = [](Scene& s, const Value& v) {
            const auto& m = std::get<std::string>(v);
            s.shear.mode = m == "none"       ? ShearSpec::Mode::None
                           : m == "velocity" ? ShearSpec::Mode::Velocity
                                             : ShearSpec::Mode::Force;
        };
        k.push_back(std::move(mode));
    }
    k.push_back(real("shear", "rate", at(S, &ShearSpec::rate), "1/τ", {0.0, 10.0, true, false},
                     "u/L_y (velocity mode)"));
    k.push_back(real("shear", "stress", at(S, &ShearSpec::stress), "ε/σ²", {-inf, inf, true, true},
                     "applied Σ = F0/L_x (force mode; starts at rest)"));
    k.push_back(boolean("shear", "linear_profile", at(S, &ShearSpec::linearProfile),
                        "enforce ⟨v_x⟩(y) = u y/L_y each step (MODEL.md §3)"));
    k.push_back(real("shear", "stop_window", at(S, &ShearSpec::stopWindow), "τ", positive,
                     "mode force: *stopped* when the strain advanced less than `stop_strain` "
                     "over the last `stop_window` (MODEL.md §5)"));
    k.push_back(real("shear", "stop_strain", at(S, &ShearSpec::stopStrain), "", positive,
                     "mode force: see `stop_window`"));
    k.push_back(real("shear", "flow_strain", at(S, &ShearSpec::flowStrain), "", positive,
                     "mode force: *flowing* once |strain| reaches this; a run neither stopped "
                     "nor flowing when `[run] time` (t_max) ends is *undecided*"));
    // [run]
    {
        SceneKey strain = real("run", "strain", at(R, &RunSpec::strain), "", positive,
                               "run length as top displacement / L_y (velocity mode)");
        strain.isSet = [](const Scene& s) { return !(s.run.time > 0.0); };
        strain.unsetText = "none: the run ends at `time`";
        k.push_back(std::move(strain));
        SceneKey time = real("run", "time", at(R, &RunSpec::time), "τ", positive,
                             "run length in time (required for force and none modes; "
                             "excludes strain)");
        time.isSet = [](const Scene& s) { return s.run.time > 0.0; };
        time.unsetText = "none: the run ends at `strain`";
        k.push_back(std::move(time));
    }
    k.push_back(real("run", "dt", at(R, &RunSpec::dt), "τ", {0.0, 10.0, true, false},
                     "time step; above the stability bound of MODEL.md §3 it is refused"));
    k.push_back(integer("run", "sample_every", at(R, &RunSpec::sampleEvery), "steps", 1, 1000000000,
                        "steps between samples (and the last step)"));
    k.push_back(
        real("run", "average_from", at(R, &RunSpec::averageFrom), "strain", nonNegative,
             "samples from this strain on (along the drive: −strain under a negative stress) "
             "enter the means and profiles"));
    k.push_back(real("run", "bin_width", at(R, &RunSpec::binWidth), "σ", {0.0, 1e6, true, false},
                     "stress-bin width w (MODEL.md §4)"));
    k.push_back(
        text("run", "engine", at(R, &RunSpec::engine), {"cells", "reference"}, "force engine"));
    k.push_back(real("run", "skin", at(R, &RunSpec::skin), "σ", {0.0, 100.0, true, false},
                     "Verlet skin of the cell engine"));
    k.push_back(resultNeutral(text("run", "pair_loop", at(R, &RunSpec::pairLoop),
                                   {"auto", "branch", "weigh"},
                                   "the cell engine's pair loop: past non-touching pairs on a "
                                   "branch, or weighing them by 0, or the faster as timed (the "
                                   "same bits)")));
    k.push_back(resultNeutral(text("run", "instructions", at(R, &RunSpec::instructions),
                                   {"auto", "baseline", "avx2"},
                                   "instruction set of the cell engine's hot loops: the widest "
                                   "this CPU runs, or one named (the same bits; a set this CPU "
                                   "lacks is refused)")));
    k.push_back(resultNeutral(integer("run", "checkpoint_every", at(R, &RunSpec::checkpointEvery),
                                      "steps", 0, 1000000000000L,
                                      "steps between checkpoints (0: none by step count)")));
    k.push_back(resultNeutral(
        real("run", "checkpoint_minutes", at(R, &RunSpec::checkpointMinutes), "min",
             {0.0, 1e6, false, false},
             "wall clock between checkpoints (0: none by the clock); a kill loses at most this")));
    k.push_back(
        resultNeutral(integer("run", "dump_every", at(R, &RunSpec::dumpEvery), "steps", 0,
                              1000000000000L, "steps between frames of dump.lammpstrj (0: none)")));
    k.push_back(resultNeutral(boolean("run", "allow_unstable_dt", at(R, &RunSpec::allowUnstableDt),
                                      "run above the stability bound anyway, with a warning")));
    k.push_back(resultNeutral(boolean("run", "progress", at(R, &RunSpec::progress),
                                      "progress line on stderr when it is a terminal")));
    k.push_back(resultNeutral(integer(
        "run", "threads", at(R, &RunSpec::threads), "", 0, kMaxThreads,
        "threads (0: OMP_NUM_THREADS, else the cores allowed); the same bits for any count")));
    return k;
}

void jsonString(std::ostream& out, const std::string& s) {
    out << '"';
    for (unsigned char c : s) {
        if (c == '"' || c == '\\')
            out << '\\' << c;
        else if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out << buf;
        } else
            out << c;
    }
    out << '"';
}

void jsonNumber(std::ostream& out, double v) {
    if (std::isinf(v))
        out << "null"; // JSON has no infinity: an open end without bound
    else
        out << shortestReal(v);
}

void jsonValue(std::ostream& out, const Value& v) {
    if (const auto* d = std::get_if<double>(&v))
        jsonNumber(out, *d);
    else if (const auto* i = std::get_if<std::int64_t>(&v))
        out << *i;
    else if (const auto* b = std::get_if<bool>(&v))
        out << (*b ? "true" : "false");
    else
        jsonString(out, std::get<std::string>(v));
}

const char* typeName(Type t) {
    switch (t) {
    case Type::Real:
        return "real";
    case Type::Integer:
        return "integer";
    case Type::Boolean:
        return "boolean";
    case Type::String:
        return "string";
    }
    return "?";
}

} // namespace

const std::vector<SceneKey>& sceneSchema() {
    static const std::vector<SceneKey> schema = makeSchema();
    return schema;
}

const std::vector<std::string>& sceneTables() {
    static const std::vector<std::string> tables = [] {
        std::vector<std::string> t;
        for (const auto& k : sceneSchema())
            if (t.empty() || t.back() != k.table) t.emplace_back(k.table);
        return t;
    }();
    return tables;
}

std::string sceneSchemaJson() {
    const Scene defaults;
    std::ostringstream out;
    out << "[\n";
    bool first = true;
    for (const auto& k : sceneSchema()) {
        out << (first ? "" : ",\n") << "  {\"table\": ";
        first = false;
        jsonString(out, k.table);
        out << ", \"key\": ";
        jsonString(out, k.name);
        out << ", \"type\": \"" << typeName(k.type) << "\", \"unit\": ";
        jsonString(out, k.unit);
        out << ", \"default\": ";
        if (k.isSet(defaults))
            jsonValue(out, k.get(defaults));
        else
            out << "null";
        out << ", \"unset\": ";
        jsonString(out, k.unsetText);
        out << ", \"allowed\": {\"text\": ";
        jsonString(out, k.allowedText());
        if (k.type == Type::Integer) {
            out << ", \"min\": " << k.intLo << ", \"max\": " << k.intHi
                << ", \"min_open\": false, \"max_open\": false";
        } else if (k.type == Type::Real) {
            out << ", \"min\": ";
            jsonNumber(out, k.lo);
            out << ", \"max\": ";
            jsonNumber(out, k.hi);
            out << ", \"min_open\": " << (k.loOpen ? "true" : "false")
                << ", \"max_open\": " << (k.hiOpen ? "true" : "false");
        } else if (!k.choices.empty()) {
            out << ", \"one_of\": [";
            for (std::size_t i = 0; i < k.choices.size(); ++i) {
                out << (i ? ", " : "");
                jsonString(out, k.choices[i]);
            }
            out << "]";
        }
        out << "}, \"meaning\": ";
        jsonString(out, k.meaning);
        out << ", \"changes_results\": " << (k.changesResults ? "true" : "false") << "}";
    }
    out << "\n]\n";
    return out.str();
}

std::string firstResultDifference(const Scene& run, const Scene& now) {
    auto text = [](const SceneKey& k, const Scene& s) -> std::string {
        if (!k.isSet(s)) return "unset";
        const SceneKey::Value v = k.get(s);
        if (const auto* d = std::get_if<double>(&v)) return shortestReal(*d);
        if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
        if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
        return "\"" + std::get<std::string>(v) + "\"";
    };
    for (const SceneKey& k : sceneSchema()) {
        if (!k.changesResults && std::string_view(k.name) != "dump_every") continue;
        const std::string a = text(k, run), b = text(k, now);
        if (a != b) { // a stream: "[" + std::string(...) trips GCC 12's false -Wrestrict
            std::ostringstream o;
            o << '[' << k.table << "] " << k.name << " was " << a << " when the run began, is " << b
              << " now";
            return o.str();
        }
    }
    return {};
}

} // namespace granshear
