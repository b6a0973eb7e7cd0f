#pragma once
/// \file CellEngine.hpp
/// The fast engine: Verlet list over a cell grid, one templated pair loop specialised on what
/// the scene contains (damped or not, walled or periodic in y) and on whether this step tallies
/// anything (energy, virial, dissipation, contacts). Blocks of disks (NeighborList) run on
/// OpenMP threads; the sums are combined in block order, so every thread count gives the same bits.
/// A step that tallies less than everything has two pair loops of the same bits, one branching
/// past listed pairs that do not touch and one weighing them by 0 (EngineOptions::PairTest), which
/// takes a row's pairs two at a time in vector lanes (Lanes.hpp); the engine times both as it
/// runs and keeps the faster (FasterOfTwo.hpp). A row the list marks plain takes plain
/// differences of positions, which are the nearest image's to the bit, and skips the rounding.

#include "cells/FasterOfTwo.hpp"
#include "cells/NeighborList.hpp"
#include "cells/PairLaw.hpp"
#include "cells/SpatialOrder.hpp"
#include "core/InstructionSet.hpp"
#include "engine/Engine.hpp"

#include <array>

namespace granshear::cells {

class CellEngine final : public Engine {
public:
    explicit CellEngine(const EngineOptions& options) : options_(options) {}
    std::string name() const override { return "cells"; }
    /// 2 (σ_max + skin): the list's cutoff must see one image of each partner.
    double minimumPeriod(double largestSigma) const override {
        return 2.0 * (largestSigma + options_.skin);
    }
    void prepare(const State& state, const Interaction& interaction) override;
    void evaluate(const State& state, const Request& request, Result& result) override;
    long rebuildCount() const override { return list_.builds(); }
    std::optional<double> listedPairs() const override { return list_.pairs(); }
    std::string instructionSet() const override { return instructionSetName(set_); }
    bool velocityDependent() const override { return damped_; }
    /// How a cell's disks are ordered (cells/SpatialOrder.hpp), judged by prepare() from the
    /// state it is given and kept for the run: empty when by id, as engines before it saved
    /// nothing, else {1}.
    std::vector<double> internalState() const override;
    /// Accepts what internalState() saves, and the 4 N values of an older checkpoint (by id).
    void restoreInternalState(const State& state, const std::vector<double>& saved) override;
    /// Sorted by cells σ_max + kOrderMargin wide, within a cell as prepare() judged
    /// (cells/SpatialOrder.hpp).
    Permutation preferredOrder(const State& state) const override;
    std::string memoryOrder() const override;
    /// The memory order's cells are this much wider than σ_max whatever the skin (the default
    /// skin's 0.3, so that runs at the default keep their bits). The summation order follows the
    /// memory order alone: the list's rows are ascending, and a pair outside contact adds nothing,
    /// so the skin decides how many pairs are listed and when the list is rebuilt, never a bit
    /// of a result (tests/test_shear_run.cpp); nor does the list a resumed run builds afresh.
    static constexpr double kOrderMargin = 0.3;
    void reordered(const State& state) override;

private:
    /// What a kernel tallies besides forces: nothing, the damping power alone, the energy and
    /// the power (the minimisers' line searches), a shear run's sample (those, the bulk virial, the
    /// contact count and the disk virials), or everything.
    enum class Tally { None, Power, Energy, Sample, All };
    using ContactList = decltype(Result::contactList);
    /// One block's tallies, combined in block order after the loop (so the sums do not depend on
    /// the thread count).
    struct Tallies {
        double energy = 0.0, power = 0.0, maxF = 0.0;
        Tensor2 wAll, wBulk;
        long pairs = 0;
    };
    /// `list`: where the contact list goes (Tally::All only), or null. Weigh: the pair loop
    /// without a contact branch (EngineOptions::PairTest; not with Tally::All, which lists the
    /// contacts).
    template <bool Damped, bool Walled, Tally T, bool Weigh>
    void kernel(const State& state, Result& out, ContactList* list);
    /// The pair loop over the rows of block b (NeighborList): forces of its own disks, its tallies.
    /// Inlined into kernel's callOn, so compiled for each instruction set.
    template <bool Damped, bool Walled, Tally T, bool Weigh>
    Tallies block(std::size_t b, const State& state, Result& out, ContactList* pairsOut) const;
    /// Runs kernel<..., T, Weigh> with Weigh as options_.pairTest says, or as the timing of
    /// Tally T's evaluations chooses (Auto).
    template <bool Damped, bool Walled, Tally T>
    void tested(const State& state, Result& out);
    template <bool Damped, bool Walled>
    void dispatchTally(Tally tally, const State& state, Result& out, ContactList* list);
    /// The list anew, and perDisk().
    void rebuild(const State& state);
    /// radius_, top_ and bottom_ from the state (after each change of the list).
    void perDisk(const State& state);

    EngineOptions options_;
    InstructionSet set_ = InstructionSet::Baseline; ///< chosen in prepare() (options_.instructions)
    SpringDashpot law_{1.0, 0.0};
    bool damped_ = false; ///< chosen once in prepare(): b > 0
    bool walled_ = false; ///< chosen once in prepare(): y open (walls), so no y image
    WithinCell within_ = WithinCell::ById; ///< chosen once in prepare() (or restored)
    Box box_;
    NeighborList list_;
    std::vector<double> radius_; ///< per disk, the caller's order (as every array here)
    std::vector<std::uint32_t> top_, bottom_; ///< the boundary disks, for the wall forces
    std::vector<Tallies> tallies_;            ///< per block (kept to spare allocations)
    std::vector<ContactList> blockContacts_;  ///< per block, when the contact list is asked for
    /// Per tally (None, Power, Energy, Sample): which pair loop is faster (PairTest::Auto).
    std::array<FasterOfTwo, 4> fasterLoop_;
};

} // namespace granshear::cells
