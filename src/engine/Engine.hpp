#pragma once
/// \file Engine.hpp
/// The one interface both force engines implement (reference/ plainly, src/cells fast).
///
/// Sign conventions used everywhere:
///  - r_ij = r_i − r_j (minimum image), F_ij is the force on i from j (on j: −F_ij).
///  - Virial tensor W_ab = Σ_pairs (r_ij)_a (F_ij)_b, so that the static pressure tensor is
///    W/V and the paper's shear stress is −(W_xy)/V (MODEL.md §4; in LAMMPS's terms
///    S_ab = −m v_a v_b − W_ab).

#include "core/State.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace granshear {

/// What an evaluation must compute besides forces. Steps that sample nothing ask for
/// nothing, and the fast engine then runs a kernel that skips every tally. A request never
/// changes the forces, to the last bit.
/// A shear run's sample asks for the energy, the bulk virial, the contact count and the disk
/// virials: none of it costs what virialAll, maxPairForce and the per-disk counts would.
struct Request {
    bool energy = false;       ///< potentialEnergy
    bool virial = false;       ///< virialAll and maxPairForce
    bool bulkVirial = false;   ///< virialBulk and the wall forces
    bool dissipation = false;  ///< dampingPower
    bool contacts = false;     ///< contacts (per disk)
    bool contactCount = false; ///< contactPairs
    bool diskVirial = false;   ///< diskVirialXY (stress profiles)
    bool contactList = false;  ///< contactList (the contact network: rattlers)
    /// Not a tally: how far, at most, any disk has moved since this engine's previous evaluate()
    /// (an integrator's drift knows it; infinity: not known, as after any other change of the
    /// positions). An engine may spare work that only motion makes necessary (the cell engine's
    /// test of its list); every result is the same whatever it says, if it is a bound.
    double movedAtMost = std::numeric_limits<double>::infinity();

    bool any() const { return energy || dissipation || beyondEnergy(); }
    /// Anything but the energy and the damping power.
    bool beyondEnergy() const {
        return virial || bulkVirial || contacts || contactCount || diskVirial || contactList;
    }
    /// Only the damping power: the energy budget asks for it every step.
    bool onlyDissipation() const { return dissipation && !energy && !beyondEnergy(); }
    /// The energy, and perhaps the damping power: what a minimiser's line search asks for.
    bool onlyEnergy() const { return energy && !beyondEnergy(); }
    static Request all() { return {true, true, true, true, true, true, true, true}; }
};

/// 2×2 tensor, components W_ab.
struct Tensor2 {
    double xx = 0.0, xy = 0.0, yx = 0.0, yy = 0.0;
};

/// Output of one evaluation. Every call sets every field: fx, fy always; each other field to its
/// value when its Request flag is set, else to zero (vectors: empty), whatever it held before.
struct Result {
    std::vector<double> fx, fy;   ///< total pair force on each disk (conservative + damping)
    double potentialEnergy = 0.0; ///< Σ_pairs (ε/2)(1 − r/σ_ij)²
    Tensor2 virialAll;            ///< every interacting pair counted once
    /// MODEL.md §4's bulk virial: bulk–bulk pairs once, bulk–boundary pairs half; equal to
    /// virialAll in a scene without boundary disks.
    Tensor2 virialBulk;
    double topForceX = 0.0, topForceY = 0.0;       ///< force on the top boundary from the bulk
    double bottomForceX = 0.0, bottomForceY = 0.0; ///< force on the bottom boundary from the bulk
    /// Damping power Σ_pairs F^damp_ij·(v_i − v_j) = −b Σ_pairs (v_ij·r̂_ij)² ≤ 0.
    double dampingPower = 0.0;
    double maxPairForce = 0.0; ///< largest |F_ij| over interacting pairs (a force scale)
    std::vector<int> contacts; ///< number of overlapping partners of each disk
    /// Every overlapping pair (i, j), i < j, ordered by i then j (disk indices of the state;
    /// 32 bits, as Permutation: half the memory of a million-disk contact network).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> contactList;
    /// Per-disk share of the virial, W_i,xy = ½ Σ_j x_ij F_y,ij over every partner j: summed over
    /// bulk disks it gives virialBulk.xy (LAMMPS compute stress/atom, up to sign and volume).
    std::vector<double> diskVirialXY;
    long contactPairs = 0; ///< number of overlapping pairs
};

/// Settings shared by the engines.
struct EngineOptions {
    /// Verlet skin (length): the cell-list engine lists pairs closer than σ_ij,max + skin and
    /// rebuilds when two disks may have closed by more than the skin (cells/NeighborList.hpp:
    /// rebuilding later or sooner changes no bit). Boxes must be at least
    /// 2 × (σ_ij,max + skin) long in each periodic direction for its minimum image to be unique.
    double skin = 0.3;
    /// Disks per block of the cell engine's pair loop (cells/NeighborList.hpp): the unit of its
    /// threads. It decides the summation order, so it is fixed (never taken from the thread
    /// count); 0 takes a size by N (NeighborList::defaultBlockSize: 4096, or 32 √N from
    /// N = 16,384). Tests set it small to give small systems many blocks.
    std::size_t disksPerBlock = 0;
    /// How the cell engine's pair loop meets a listed pair that does not touch: skip it on a
    /// branch, or compute it and weigh its terms by 0 (no branch). Both give the same bits. The
    /// branch costs nothing where the predictor has learned which pairs touch (a small, cold
    /// packing) and some 15 cycles each time it misses (large or hot ones); Auto times both as
    /// the run goes and keeps the faster (cells/FasterOfTwo.hpp).
    enum class PairTest { Auto, Branch, Weigh };
    PairTest pairTest = PairTest::Auto;
    /// The instruction set of the cell engine's pair loop and list build
    /// (core/InstructionSet.hpp): Auto takes the widest this CPU runs. Every set gives the same
    /// bits; asking for one the CPU lacks is refused when the engine is prepared.
    enum class Instructions { Auto, Baseline, Avx2 };
    Instructions instructions = Instructions::Auto;
};

/// A force engine. prepare() takes everything that stays fixed between steps (box, diameters,
/// roles, interaction) and must be called again whenever any of those change; evaluate() may
/// then be called with any positions and velocities of the same disks.
///
/// Pair rules (MODEL.md §1–2): a pair interacts only when r_ij < σ_ij; pairs of two boundary disks
/// never interact. At r_ij = 0 the direction r̂_ij is undefined: both engines then give the
/// pair zero force (the only choice invariant under rotation, reflection and exchange of the
/// two disks; so it adds nothing to maxPairForce) while still counting its energy ε/2 and its
/// contact.
class Engine {
public:
    virtual ~Engine() = default;
    virtual std::string name() const = 0;
    /// The shortest periodic box length prepare() accepts for disks whose largest σ_ij is
    /// `largestSigma` (a run's plan checks it before any work).
    virtual double minimumPeriod(double largestSigma) const = 0;
    /// Throws std::invalid_argument naming the offending field and the allowed range.
    virtual void prepare(const State& state, const Interaction& interaction) = 0;
    virtual void evaluate(const State& state, const Request& request, Result& result) = 0;
    /// True when forces depend on velocities (damping b > 0), known after prepare().
    virtual bool velocityDependent() const = 0;
    /// Number of neighbour-list builds since prepare() (0 for engines without a list).
    virtual long rebuildCount() const { return 0; }
    /// Pairs in the neighbour list at its last build, each counted once (absent for engines
    /// without a list): what a pair loop walks per evaluation.
    virtual std::optional<double> listedPairs() const { return std::nullopt; }
    /// The instruction set its hot loops run on, known after prepare() (core/InstructionSet.hpp;
    /// the same bits on every set).
    virtual std::string instructionSet() const { return "baseline"; }
    /// Whatever, besides the state, decides the engine's next results to the last bit: saved in
    /// checkpoints so that a resumed run continues bit for bit. Empty for engines without such
    /// memory (the reference; the cell engine's sums do not follow its neighbour list, but its
    /// memory order's rule within a cell is kept here, CellEngine.hpp).
    virtual std::vector<double> internalState() const { return {}; }
    /// After prepare(): restore what internalState() returned for the same disks.
    virtual void restoreInternalState(const State&, const std::vector<double>&) {}
    /// Memory order: the order in which this engine would have the disks kept, order[k] being
    /// the index of the disk to keep at k (apply it with permute()); a function of positions and
    /// ids alone, so the same disks in any input order end in the same order. Empty: the engine
    /// has no preference (the reference engine).
    virtual Permutation preferredOrder(const State&) const { return {}; }
    /// What preferredOrder() sorts by, for the run's summary: "as given" when it is empty.
    virtual std::string memoryOrder() const { return "as given"; }
    /// After the caller permuted the disks of a prepared state: re-index whatever follows them.
    virtual void reordered(const State&) {}
};

/// Shared validation of what prepare() receives: array sizes, positive diameters and masses,
/// finite positive box lengths, ε > 0, b ≥ 0, and periodic lengths ≥ minPeriod.
void validateForEngine(const State& state, const Interaction& interaction, double minPeriod,
                       const std::string& engineName);

} // namespace granshear
