#pragma once
/// \file Check.hpp
/// `granshear check`: another code's forces, energies, virials and wall forces, state by state,
/// against granshear's engines, with scaled tolerances and a verdict a CI job can gate on.
///
/// Tolerances are absolute: factor × scale, per quantity class. F is the largest pair force
/// granshear finds in the frame, clamped to [1e-3 ε/σ_max, ε/σ_min]: below, because near contact
/// the rounding of (ε/σ)(1 − r/σ) against another code's k(σ − r) is absolute in ε/σ; above,
/// because ε/σ_min bounds every elastic force, so one fast disk's damping cannot loosen every
/// other disk's tolerance. d is the largest diameter, P the number of touching pairs (≥ 1):
///
/// | class       | quantities                                   | scale          | factor |
/// |-------------|----------------------------------------------|----------------|--------|
/// | force       | fx, fy of each disk (bulk disks when walled) | F              | 1e-10  |
/// | energy      | energy (Σ_pairs (ε/2)(1 − r/σ)²)             | F d √P         | 1e-10  |
/// | virial      | virial_ab = Σ_pairs r_a F_b (all pairs)      | F d √P         | 1e-10  |
/// | bulk_virial | bulk_virial_ab (SPEC §4: bulk–boundary half) | F d √P         | 1e-10  |
/// | wall_force  | top_force_x/y, bottom_force_x/y (from bulk)  | F √P           | 1e-10  |
///
/// The √P grows the scale with the round-off of a sum over P pairs; 1e-10 leaves five digits of
/// room above double round-off and is far below any physical difference (the oracle's choice).
/// The relative difference reported is max |difference| / scale.

#include "core/State.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace granshear {

/// One state another code evaluated, and what it answered for it.
struct CheckFrame {
    std::int64_t step = 0;
    State state;                          ///< as evaluated (velocities the forces saw)
    std::vector<double> fx, fy;           ///< per disk, in the state's order; empty: not given
    std::map<std::string, double> values; ///< quantity name -> value (see Check.hpp's table)
};

struct CheckSettings {
    Interaction interaction;
    double skin = 0.3;
    /// Per class (force, energy, virial, bulk_virial, wall_force): tolerance factor.
    std::map<std::string, double> factor;
    /// The reference engine (O(N²)) also runs on frames of at most this many disks.
    std::size_t referenceMaxDisks = 5000;
};

/// The default factor of every class (1e-10), and the classes' names.
std::map<std::string, double> defaultCheckFactors();
/// The class a scalar quantity belongs to; empty for a name that is not a quantity.
std::string quantityClass(const std::string& quantity);
/// Every scalar quantity name a values file may give.
std::vector<std::string> scalarQuantities();

struct QuantityVerdict {
    std::string quantity, engine;
    double maxAbs = 0.0; ///< largest |granshear − other|
    double maxRel = 0.0; ///< the same over its scale
    double tolerance = 0.0;
    double factor = 0.0;
    std::int64_t worstId = -1; ///< atom id of the largest difference (per-disk quantities)
    std::int64_t worstStep = 0;
    double granshearValue = 0.0, otherValue = 0.0; ///< at the largest difference
    long compared = 0;                             ///< values compared
    /// Nothing compared is never a pass.
    bool ok() const { return compared > 0 && maxAbs <= tolerance; }
};

struct CheckVerdict {
    std::vector<QuantityVerdict> quantities;
    std::vector<std::string> engines; ///< the engines that ran
    std::size_t frames = 0;
    std::size_t referenceMaxDisks = 0;
    bool agree() const;
    nlohmann::json json() const;
    std::string junit() const;
    std::string table() const; ///< human-readable, one line per quantity and engine
};

/// JUnit XML for a check that could not judge: one test case in error, with the reason.
std::string junitForError(const std::string& why);

/// Evaluates every frame with the cell engine (and the reference engine on frames of at most
/// referenceMaxDisks disks) and compares. Throws std::invalid_argument when a frame cannot be
/// evaluated or nothing is given to compare.
CheckVerdict runCheck(const std::vector<CheckFrame>& frames, const CheckSettings& settings);

} // namespace granshear
