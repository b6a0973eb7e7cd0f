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
/// | bulk_virial | bulk_virial_ab (MODEL.md §4: bulk–boundary half) | F d √P         | 1e-10  |
/// | wall_force  | top_force_x/y, bottom_force_x/y (from bulk)  | F √P           | 1e-10  |
///
/// The √P grows the scale with the round-off of a sum over P pairs; 1e-10 leaves five digits of
/// room above double round-off and is far below any physical difference (the oracle's choice).
/// The relative difference reported is max |difference| / scale.
///
/// A verdict knows what it could have missed (issue 22): every frame is also evaluated under the
/// wrong models of WrongModels.hpp, and a model is *caught* by a quantity when it moves one of
/// its compared values by at least kCaughtFactor × that value's tolerance. A comparison that
/// passes is `agree` only when the zero, sign and ε models are all caught; else it is *not
/// judged*. What printing could have moved (half a unit in each number's last printed digit,
/// propagated through the law) must stay within the tolerance, else the quantity is not judged.

#include "check/WrongModels.hpp"
#include "core/State.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace granshear {

/// A wrong model moving a compared value by at least this many tolerances is caught.
constexpr double kCaughtFactor = 10.0;

/// One state another code evaluated, and what it answered for it.
struct CheckFrame {
    std::int64_t step = 0;
    State state;                          ///< as evaluated (velocities the forces saw)
    std::vector<double> fx, fy;           ///< per disk, in the state's order; empty: not given
    std::map<std::string, double> values; ///< quantity name -> value (see Check.hpp's table)
    /// Per disk, the mass the input states (dump `mass` column, data file): judged against the
    /// scene's, never adopted. Empty: the input states none.
    std::vector<double> givenMass;
    std::vector<std::int64_t> type; ///< per disk, the input's atom type (for messages)
    /// What printing may have moved (issue 22 §3): per disk, half a unit in the last printed
    /// digit of the position (|δr|), the velocity (|δv|) and the force (|δf|) as vectors; per
    /// value, the same. Empty: exact (a data file's state is what both codes read).
    std::vector<double> roundPosition, roundVelocity, roundForce;
    std::vector<double> roundDiameter, roundMass; ///< per disk, where the input prints them
    std::map<std::string, double> roundValue;
    double rebuiltDt = 0.0; ///< the half-step rebuild made with this dt (0: none)
    bool afterStep = false; ///< velocities after a step: a dump frame past step 0, a data file
};

/// How a too coarsely printed input is fixed, per input: "dump_modify ID format float %.17g".
struct PrintedInputs {
    std::string state, forces, values; ///< each input's file name ("" none)
    bool dump = true;                  ///< the state is a dump (else a data file)
};

struct CheckSettings {
    Interaction interaction;
    double skin = 0.3;
    /// Per class (force, energy, virial, bulk_virial, wall_force): tolerance factor.
    std::map<std::string, double> factor;
    /// The reference engine (O(N²)) also runs on frames of at most this many disks.
    std::size_t referenceMaxDisks = 5000;
    /// The scene's diameters and mass: each input disk's must be one of them.
    std::vector<double> diameters = {1.0, 1.4};
    double mass = 1.0;
    /// The dt the half-step model makes its rebuild with where none was asked (the scene's).
    double sceneDt = 0.05;
    PrintedInputs printed;
    std::string roles; ///< how types were mapped, for the verdict's record
};

/// The default factor of every class (1e-10), and the classes' names.
std::map<std::string, double> defaultCheckFactors();
/// The class a scalar quantity belongs to; empty for a name that is not a quantity.
std::string quantityClass(const std::string& quantity);
/// Every scalar quantity name a values file may give.
std::vector<std::string> scalarQuantities();

/// Where in the residual a disagreement lies (issue 22 §4), accumulated over the compared
/// values, each measured in its own tolerance.
struct Diagnosis {
    double residual2 = 0.0; ///< Σ (residual / tolerance)²
    /// Least squares of the residual on each spring class's forces and the damping forces.
    std::array<std::array<double, kSpringClasses + 1>, kSpringClasses + 1> gram{};
    std::array<double, kSpringClasses + 1> dot{};
    /// Per wrong model: Σ residual·change and Σ change² (over tolerance²).
    std::array<double, kWrongModels> modelDot{}, model2{};
    /// Per spring class: the pair whose two disks carry the largest residual along it.
    std::array<double, kSpringClasses> worstPairScore{};
    std::array<std::int64_t, kSpringClasses> worstI{}, worstJ{}, worstPairStep{};
};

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
    /// Per wrong model: the largest change it makes to a compared value, over its tolerance.
    std::array<double, kWrongModels> power{};
    /// The largest bound on what printing moved a compared value, over its tolerance, and the
    /// input column that dominates it (for the input checks mass and diameter: the worst disk's
    /// type, or role where the input names no types).
    double rounding = 0.0;
    std::string roundingSource;
    Diagnosis diagnosis;
    /// Nothing compared is never a pass.
    bool ok() const { return compared > 0 && maxAbs <= tolerance; }
    /// Printing moved no compared value beyond its tolerance.
    bool judgeable() const { return rounding <= 1.0; }
    bool caught(WrongModel m) const { return power[static_cast<std::size_t>(m)] >= kCaughtFactor; }
};

/// A wrong model over the whole verdict.
struct ModelPower {
    WrongModel model;
    bool caught = false;
    double best = 0.0;  ///< largest change over tolerance, over every compared quantity
    std::string bestBy; ///< the quantity it was largest for
    std::string reason; ///< why it is not covered ("" when caught)
};

struct CheckVerdict {
    std::vector<QuantityVerdict> quantities;
    /// Quantities given but not compared, with the reason ("no top disks in any frame").
    std::vector<std::pair<std::string, std::string>> notCompared;
    std::vector<ModelPower> power; ///< in wrongModels() order
    /// Per spring class, the smallest |k factor − 1| the comparison would detect (0: no pairs).
    std::array<double, kSpringClasses> smallestK{};
    std::vector<std::string> engines; ///< the engines that ran
    std::size_t frames = 0;
    std::size_t referenceMaxDisks = 0;
    nlohmann::json model; ///< the model it judged with (ε, b, masses, diameters, roles, ...)
    PrintedInputs printed;
    double sceneDt = 0.05;

    /// "agree", "disagree" or "not_judged".
    std::string verdict() const;
    bool agree() const { return verdict() == "agree"; }
    std::string notJudgedReason() const; ///< "" unless not judged
    int exitCode() const;                ///< 0 agree, 1 disagree, 2 not judged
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
