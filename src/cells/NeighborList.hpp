#pragma once
/// \file NeighborList.hpp
/// Cell list + Verlet neighbour list with a skin, O(N) in time and memory, in blocks.
///
/// At each build the disks are binned into cells at least (σ_ij,max + skin) wide. Each listed
/// pair is closer than σ_ij + skin at the build; the list stays valid while no pair has closed by
/// more than the skin. stale() judges that from the displacements since the build (unwrapped):
/// valid while all lie within skin/2 of one common displacement (zero, or the centre of their
/// bounding box: a shear's walls drift far, but together) and no disk has travelled farther than
/// the skin. Told how far at most any disk moved since its last call (an integrator's drift
/// knows), it bounds the displacements from those it last measured, and measures them again (a
/// pass over the disks) only once that bound could cross the limit. Pairs of two boundary disks are
/// never listed. The periodic image is not stored: the force loop takes the nearest image of every
/// listed pair, so disks may cross the box edge between builds. A row is `plain` when neither its
/// disk nor any partner can cross a periodic edge before the list goes stale (each lay farther than
/// the skin from the edges at the build) and no pair of it crossed one then: its separations are
/// the plain differences, to the bit what the nearest image gives.
///
/// Partial rebuilds (refresh()): in an open y the blocks are slabs of the box, and the start of a
/// shear moves the disks near the moving wall long before the rest. Each block's rows are then
/// judged apart: they hold every contact of its disks while those disks, and the disks of every
/// block whose y reaches within σ_max + skin of where they were when the rows were built, lie
/// within skin/2 of one common displacement since then (and none has travelled farther than
/// the skin). Only the stale blocks' rows are rebuilt, with those of the last partial rebuild,
/// all from one set of positions (x1_, y1_; the others are judged from the whole build's): at
/// most half of the blocks, else the whole list. Rows built at different times list different
/// pairs outside contact and the same contacts in the same order, so the forces' bits are the
/// same (200 steps of 65,536 sheared disks: 19 of its 20 list builds rebuild 2 blocks of 8).
///
/// Blocks (for threads, and the same bits on any number of them): the disks, in the caller's
/// order, are cut into blockCount(N) contiguous ranges by a rule fixed by N alone (and the
/// engine's disks per block). A pair inside a block is listed once, under its smaller index,
/// and its force is added to both disks; a pair across two blocks is listed in both disks' rows
/// and each row adds the force to its own disk only. A block's loop therefore writes its own disks
/// alone, in an order that does not depend on which thread runs it.

#include "core/InstructionSet.hpp"
#include "core/State.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace granshear::cells {

class NeighborList {
public:
    /// A block per `disksPerBlock` disks (rounded down), at most 1024: fixed by N, never by the
    /// thread count. disksPerBlock 0 takes defaultBlockSize(n).
    static std::size_t blockCount(std::size_t n, std::size_t disksPerBlock) {
        const std::size_t size = disksPerBlock > 0 ? disksPerBlock : defaultBlockSize(n);
        return std::clamp<std::size_t>(n / size, 1, 1024);
    }
    /// 4096 disks, or 32 √N where that is more. A pair across blocks is computed from both sides,
    /// so blocks should span many rows of cells: in a square box a row holds about 1.4 √N disks,
    /// and 32 √N is some 22 rows. At 4096 disks a block of a million disks spanned under 3 rows
    /// (measured: 15% of the one-thread time, cold shuffled). Up to N = 16,384 it is 4096.
    static std::size_t defaultBlockSize(std::size_t n) {
        return std::max<std::size_t>(4096, 32 * static_cast<std::size_t>(std::sqrt(double(n))));
    }

    /// `set`: the instruction set the rows are built with (the same rows on any).
    void build(const State& state, double skin, std::size_t disksPerBlock,
               InstructionSet set = InstructionSet::Baseline);
    /// Where stale() says so, rebuilds the rows of the blocks it finds stale, with those of the
    /// last partial rebuild (see above), or every row (build()) where that would be more than
    /// half of them, in a periodic y, or when N changed; returns whether it rebuilt any.
    /// `movedAtMost` as for stale().
    bool refresh(const State& state, double skin, std::size_t disksPerBlock,
                 InstructionSet set = InstructionSet::Baseline,
                 double movedAtMost = std::numeric_limits<double>::infinity());
    /// True when some pair may have closed by more than the skin since the last build, or some
    /// disk travelled farther than the skin (see above). `movedAtMost`: how far, at most, any disk
    /// has moved since the previous call (Request::movedAtMost; infinity: not known). From it and
    /// the travel last measured the list bounds the travel now, and measures it again (a pass
    /// over the disks) only when that bound could be stale: the same answer either way.
    bool stale(const State& state, double movedAtMost = std::numeric_limits<double>::infinity());

    /// How the disks moved since the build (unwrapped): the largest squared displacement and the
    /// bounding box of the displacements. Min and max are exact, so the bounds of the whole are
    /// the same however it is split.
    struct Travel {
        double far2 = 0.0;
        double loX = std::numeric_limits<double>::infinity(), hiX = -loX, loY = loX, hiY = -loX;
        void merge(const Travel& o) {
            far2 = o.far2 > far2 || o.far2 != o.far2 ? o.far2 : far2; // a NaN kept: stale
            loX = std::min(loX, o.loX), hiX = std::max(hiX, o.hiX);
            loY = std::min(loY, o.loY), hiY = std::max(hiY, o.hiY);
        }
    };

    std::size_t blocks() const { return blocks_.size(); }
    /// The disks of block b are [blockBegin(b), blockBegin(b + 1)).
    std::uint32_t blockBegin(std::size_t b) const {
        return static_cast<std::uint32_t>(b * n_ / blocks_.size());
    }
    /// Row i (in block b): partners(b)[own(i) .. cross(i)) are its partners j > i in its own
    /// block; partners(b)[cross(i) .. end(i)) its partners in other blocks. Each part ascending.
    const std::uint32_t* partners(std::size_t b) const { return blocks_[b].data(); }
    std::uint32_t own(std::size_t i) const { return begin_[i]; }
    std::uint32_t cross(std::size_t i) const { return cross_[i]; }
    std::uint32_t end(std::size_t i) const { return end_[i]; }
    /// Row i needs no periodic image until the list is stale (see above).
    bool plain(std::size_t i) const { return plain_[i] != 0; }

    /// Builds and updates, and of those the partial ones.
    long builds() const { return builds_; }
    long partialBuilds() const { return partialBuilds_; }
    /// The pairs listed, each once: a pair across blocks is listed in both rows, counted half.
    double pairs() const { return pairs_; }
    void resetBuildCount() { builds_ = partialBuilds_ = 0; }

private:
    /// Whether a travel of these bounds (the largest squared displacement, the squared half
    /// diagonal of the bounding box) may have made the list stale.
    bool staleFrom(double far2, double halfBox2) const;
    /// Builds the rows of the blocks `rebuild` marks (every block: a whole build, the positions
    /// it is judged from taken anew; else a partial one, judged from its own positions).
    void make(const State& state, double skin, std::size_t disksPerBlock, InstructionSet set,
              const std::vector<std::uint8_t>* rebuild);
    /// Measures travel_ (a pass over the disks) and gathers near_.
    void measure(const State& state);
    /// near_[b]: the travel of the disks block b's rows must hold, as last measured.
    void gatherNear();
    /// Whether blocks are judged (and may be rebuilt) apart: an open y, 2 to 64 blocks.
    bool blocksApart() const;
    /// Whether disks with y in [yLo, yHi] lie within σ_max + 2 skin of where block b's disks
    /// were when its rows were built (or either is NaN).
    bool near(std::size_t b, double yLo, double yHi) const;
    /// Whether some block's rows may be stale, each block's travel known within `slack`;
    /// `record`: which ones, into stale_.
    bool anyStale(double slack, bool record);

    /// Per block, as stale() last measured: the travel of its disks since the whole build and
    /// since the partial one, and the extent of their y now.
    struct BlockTravel {
        Travel whole, part;
        double yLo = 0.0, yHi = 0.0;
    };

    std::size_t n_ = 0;
    std::vector<std::vector<std::uint32_t>> blocks_; ///< each block's rows, concatenated
    std::vector<std::uint32_t> begin_, cross_, end_; ///< per disk, offsets into its block's rows
    std::vector<std::uint8_t> plain_;                ///< per disk, plain(i)
    std::vector<std::uint32_t> byCell_, cellStart_, cellOf_; // byCell_: disks sorted by cell
    std::vector<double> x0_, y0_;       ///< unwrapped positions at the last build (for stale())
    std::vector<double> h0_;            ///< the radii in cell order (during a build)
    std::vector<double> x1_, y1_;       ///< unwrapped positions at the last partial build
    std::vector<std::uint8_t> partial_; ///< per block: its rows are the partial build's (1)
    std::vector<std::uint8_t> stale_;   ///< per block: stale, as stale() last found
    std::vector<BlockTravel> travel_;   ///< as stale() last measured
    std::vector<Travel> near_;          ///< per block, gatherNear()
    std::vector<std::pair<double, double>> built_; ///< per block, its disks' y when built
    std::vector<std::uint8_t> nearAtBuild_; ///< [b · blocks + c]: c was near b when b was built
    double since_ = 0.0;                    ///< how far, at most, any disk has moved since travel_
    double roundOff_ = 0.0;                 ///< of a measured displacement (build())
    double skin_ = 0.0;
    double reach_ = 0.0; ///< σ_max + skin: how far a partner may lie
    bool periodicY_ = false;
    long builds_ = 0, partialBuilds_ = 0;
    double pairs_ = 0.0;
};

} // namespace granshear::cells
