#pragma once
/// \file SceneSchema.hpp
/// Every scene key, declared once: its table and name, the Scene member it sets, type, unit,
/// allowed range or choices, meaning, and whether it changes the numbers a run produces. The
/// default of a key is read from Scene's default member initialisers, never written here.
/// parseScene, sceneToToml (and so `scene --default`), `scene --schema`, the
/// "Scene keys" table of src/scene/README.md (validation/schema/readme_tables.py) and the paper
/// study's scene writer are all produced from this one table: a new key is one entry in
/// sceneSchema().

#include "io/TextFields.hpp"
#include "scene/Scene.hpp"

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace granshear {

/// One key of the scene schema.
struct SceneKey {
    enum class Type { Real, Integer, Boolean, String };
    using Value = std::variant<double, std::int64_t, bool, std::string>;

    const char* table = "";   ///< "packing", "interaction", "shear" or "run"
    const char* name = "";    ///< the TOML key
    Type type = Type::Real;   ///< TOML type (a Real also accepts an integer literal)
    const char* unit = "";    ///< in the paper's reduced units; "" when dimensionless
    const char* meaning = ""; ///< one line, for src/scene/README.md and `scene --schema`
    /// False for keys that only change what is shown or saved, never the numbers a run
    /// produces: progress, checkpoint_every, checkpoint_minutes, dump_every (a resumed run is
    /// bit-identical), allow_unstable_dt (it lets a refused run happen; it changes no step of it)
    /// and from_sha256 (a check on the file `from` names).
    bool changesResults = true;
    // Allowed values: numbers lie in the range (±inf for an open end without bound), strings
    // are one of `choices` (empty: any string, described by `anyText`).
    double lo = 0.0, hi = 0.0; ///< a Real's range
    bool loOpen = false, hiOpen = false;
    std::int64_t intLo = 0, intHi = 0; ///< an Integer's range (closed)
    std::vector<std::string> choices;
    const char* anyText = "";
    /// Reads and sets the Scene member.
    std::function<Value(const Scene&)> get;
    std::function<void(Scene&, const Value&)> set;
    /// Whether the key has a value in this scene; an unset key is printed as a comment (empty
    /// `from`, `time` when the run ends at a strain, `seed` of a file that records none).
    std::function<bool(const Scene&)> isSet;
    const char* unsetText = ""; ///< what an unset key means, e.g. "none: prepare a packing"

    /// The allowed values as the refusals, `scene --schema` and src/scene/README.md state them:
    /// "(0, 2]", ">= 0", "integers in [2, 100000000]", "\"cg\", \"fire\"", "true or false".
    std::string allowedText() const;
};

/// The schema, in declaration order (the order `scene` prints and src/scene/README.md lists).
const std::vector<SceneKey>& sceneSchema();

/// The tables in order: packing, interaction, shear, run.
const std::vector<std::string>& sceneTables();

/// The first key that changes results (or dump_every, which a resumed dump must keep) whose
/// value differs between `run` and `now`, as "[run] dt was 0.05 when the run began, is 0.04
/// now"; empty when none.
std::string firstResultDifference(const Scene& run, const Scene& now);

} // namespace granshear
