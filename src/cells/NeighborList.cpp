#include "cells/NeighborList.hpp"

#include "cells/CellGrid.hpp"

#include "core/InstructionSet.hpp"
#include "core/MinimumImage.hpp"
#include "core/Threads.hpp"

#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <tuple>

namespace granshear::cells {

namespace {

/// Candidates four at a time (GCC's portable vectors: AVX2 registers, or two SSE2 halves on the
/// baseline; each lane rounds as the scalar code does, so the same candidates are kept).
using FourDoubles = double __attribute__((vector_size(4 * sizeof(double))));
using FourIndices = std::uint32_t __attribute__((vector_size(4 * sizeof(std::uint32_t))));
using FourMasks = std::int64_t __attribute__((vector_size(4 * sizeof(std::int64_t))));
/// Slots after the last disk in the arrays the candidates are read from.
constexpr std::size_t kPad = 4;
/// Indices in a page of memory (4 KiB).
constexpr std::size_t kPage = 1024;
/// The most blocks whose rows are rebuilt apart (stale() compares every pair of blocks).
constexpr std::size_t kMaxPartialBlocks = 64;
/// The lanes of four candidates that lie before the stretch's end, by how many do (up to 4).
constexpr FourMasks kBefore[5] = {
    {0, 0, 0, 0}, {-1, 0, 0, 0}, {-1, -1, 0, 0}, {-1, -1, -1, 0}, {-1, -1, -1, -1}};

/// Bit l set where lane l of a mask is (all 1s or 0 per lane): one instruction on AVX2 with GCC
/// (Clang wants the builtin's own function compiled for AVX, which the lambda calling it is not).
template <class On>
GRANSHEAR_INLINE inline unsigned lanesSet(FourMasks m, On) {
#if GRANSHEAR_HAS_AVX2 && !defined(__clang__)
    if constexpr (On::set == InstructionSet::Avx2)
        return static_cast<unsigned>(__builtin_ia32_movmskpd256(reinterpret_cast<FourDoubles>(m)));
#endif
    return static_cast<unsigned>((m[0] & 1) | (m[1] & 2) | (m[2] & 4) | (m[3] & 8));
}
/// j's lanes in the given order: one instruction on AVX2 with GCC's shuffle (Clang has no
/// shuffle by a vector of lanes: lane by lane there).
GRANSHEAR_INLINE inline FourIndices permuted(FourIndices j, FourIndices order) {
#if defined(__clang__)
    return FourIndices{j[order[0]], j[order[1]], j[order[2]], j[order[3]]};
#else
    return __builtin_shuffle(j, order);
#endif
}
/// kPack[bits]: the lanes whose bit is set, to the front in their order (the rest: lane 0).
constexpr std::array<std::array<std::uint32_t, 4>, 16> kPack = [] {
    std::array<std::array<std::uint32_t, 4>, 16> pack{};
    for (std::uint32_t bits = 0; bits < 16; ++bits)
        for (std::uint32_t l = 0, k = 0; l < 4; ++l)
            if ((bits >> l) & 1u) pack[bits][k++] = l;
    return pack;
}();

/// The cells of a cell's 3×3 stencil as stretches of the cell-sorted disks [begin, end),
/// ascending: adjacent cells merge into one stretch; `lowest` and `highest`, the smallest and
/// largest disk index in each (an empty one: the largest uint32 and 0). `inBlock`: every disk of
/// them lies in the block being built. `plain`: the stencil wraps around no periodic edge and
/// spans under half a period (at least 5 cells along each periodic axis), so a plain difference
/// of positions in it is the nearest image's, to the bit, when every disk lies in the box.
/// `own`: the stretch that starts with the cell left of the centre (an inner cell's own row; else
/// count), for rows that may start after their disk (Stretches::from): `leftHigh`, the largest
/// index in that left cell, and `ownLow`, the smallest in it and the centre cell.
struct Stretches {
    std::array<std::uint32_t, 6> begin{}, end{}, lowest{}, highest{};
    std::size_t count = 0, candidates = 0, own = 0;
    std::uint32_t leftHigh = 0, ownLow = 0;
    bool inBlock = true, plain = false;

    /// Where disk i's row scans stretch t from, i at position `at` of the cell-sorted disks, in
    /// a block [lo, ...): past i in its own row when every disk before it there (the left cell's
    /// and those below i in its own cell, which ascend) lies in the block at or below i, so is
    /// no partner of i's row (a pair in a block is listed under its smaller index).
    std::uint32_t from(std::size_t t, std::uint32_t i, std::uint32_t at, std::uint32_t lo) const {
        return t == own && leftHigh <= i && ownLow >= lo ? at + 1 : begin[t];
    }
};

/// The cell-sorted disks: cellStart[c] .. cellStart[c + 1] are cell c's positions in byCell. A
/// cell's disks ascend (the counting sort is stable), so its first and last bound its indices;
/// low3[c] and high3[c] bound those of the three cells centred on c, for c in columns 1 .. nx − 2
/// (the stencil's rows away from the edges, computed once per build rather than per stencil).
struct CellSorted {
    const CellGrid& grid;
    const std::vector<std::uint32_t>& cellStart;
    const std::vector<std::uint32_t>& byCell;
    std::vector<std::uint32_t> low3, high3;

    CellSorted(const CellGrid& g, const std::vector<std::uint32_t>& start,
               const std::vector<std::uint32_t>& sorted)
        : grid(g), cellStart(start), byCell(sorted), low3(g.cells()), high3(g.cells()) {
        const auto nx = static_cast<std::size_t>(g.nx);
        for (std::size_t row = 0; row < low3.size(); row += nx)
            for (std::size_t c = row + 1; c + 1 < row + nx; ++c) {
                low3[c] = std::min({lowOf(c - 1), lowOf(c), lowOf(c + 1)});
                high3[c] = std::max({highOf(c - 1), highOf(c), highOf(c + 1)});
            }
    }
    /// The smallest and largest index in cell c (an empty one: the largest uint32 and 0).
    std::uint32_t lowOf(std::size_t c) const {
        return cellStart[c] < cellStart[c + 1] ? byCell[cellStart[c]]
                                               : std::numeric_limits<std::uint32_t>::max();
    }
    std::uint32_t highOf(std::size_t c) const {
        return cellStart[c] < cellStart[c + 1] ? byCell[cellStart[c + 1] - 1] : 0;
    }

    /// Appends cells [first, last) of one grid row, with these bounds, to st, merged into the
    /// stretch before when they follow it in the cell-sorted disks.
    static void add(Stretches& st, std::uint32_t from, std::uint32_t to, std::uint32_t lowest,
                    std::uint32_t highest) {
        if (st.count > 0 && st.end[st.count - 1] == from) {
            st.end[st.count - 1] = to;
            st.lowest[st.count - 1] = std::min(st.lowest[st.count - 1], lowest);
            st.highest[st.count - 1] = std::max(st.highest[st.count - 1], highest);
        } else {
            st.begin[st.count] = from, st.end[st.count] = to;
            st.lowest[st.count] = lowest, st.highest[st.count++] = highest;
        }
    }
    void addCells(Stretches& st, std::size_t first, std::size_t last) const {
        std::uint32_t lowest = std::numeric_limits<std::uint32_t>::max(), highest = 0;
        for (std::size_t c = first; c < last; ++c)
            lowest = std::min(lowest, lowOf(c)), highest = std::max(highest, highOf(c));
        add(st, cellStart[first], cellStart[last], lowest, highest);
    }

    /// The stretches of the stencil around `cell`, for a block [lo, hi).
    void around(std::uint32_t cell, std::uint32_t lo, std::uint32_t hi, Stretches& st) const {
        const int nx = grid.nx, ny = grid.ny;
        const int cx = static_cast<int>(cell % static_cast<std::uint32_t>(nx));
        const int cy = static_cast<int>(cell / static_cast<std::uint32_t>(nx));
        st.count = 0;
        const bool innerX = cx >= 1 && cx <= nx - 2, innerY = cy >= 1 && cy <= ny - 2;
        st.plain = nx >= 5 && innerX && (!grid.periodicY || (ny >= 5 && innerY));
        st.own = 6;
        if (innerX && innerY) { // most cells: three rows of three, no edge
            for (std::size_t c = cell - static_cast<std::size_t>(nx), k = 0; k < 3;
                 ++k, c += static_cast<std::size_t>(nx)) {
                add(st, cellStart[c - 1], cellStart[c + 2], low3[c], high3[c]);
                if (k == 1 && st.begin[st.count - 1] == cellStart[c - 1]) {
                    st.own = st.count - 1;
                    st.leftHigh = highOf(c - 1);
                    st.ownLow = std::min(lowOf(c - 1), lowOf(c));
                }
            }
        } else {
            // The rows around, ascending and distinct (a periodic grid 1 or 2 rows high meets a
            // row twice), and the columns around as ascending ranges [from, to): every column
            // when the grid is under 3 wide, two ranges where the stencil wraps.
            std::array<int, 3> rows{};
            std::size_t nRows = 0;
            if (grid.periodicY && ny >= 3) {
                rows = cy == 0        ? std::array<int, 3>{0, 1, ny - 1}
                       : cy == ny - 1 ? std::array<int, 3>{0, ny - 2, ny - 1}
                                      : std::array<int, 3>{cy - 1, cy, cy + 1};
                nRows = 3;
            } else {
                const bool all = grid.periodicY; // under 3 rows: every row
                for (int r = all ? 0 : std::max(cy - 1, 0);
                     r <= (all ? ny - 1 : std::min(cy + 1, ny - 1)); ++r)
                    rows[nRows++] = r;
            }
            std::array<int, 4> columns{}; // from, to, from, to
            std::size_t nRanges = 1;
            if (nx < 3)
                columns = {0, nx, 0, 0};
            else if (cx == 0)
                columns = {0, 2, nx - 1, nx}, nRanges = 2;
            else if (cx == nx - 1)
                columns = {0, 1, nx - 2, nx}, nRanges = 2;
            else
                columns = {cx - 1, cx + 2, 0, 0};
            for (std::size_t k = 0; k < nRows; ++k)
                for (std::size_t q = 0; q < nRanges; ++q) {
                    const auto row = static_cast<std::size_t>(rows[k] * nx);
                    addCells(st, row + static_cast<std::size_t>(columns[2 * q]),
                             row + static_cast<std::size_t>(columns[2 * q + 1]));
                }
        }
        st.candidates = 0;
        st.inBlock = true;
        for (std::size_t t = 0; t < st.count; ++t) {
            st.candidates += st.end[t] - st.begin[t];
            st.inBlock &= (st.lowest[t] >= lo) & (st.highest[t] < hi);
        }
    }
};

using Travel = NeighborList::Travel;

/// The Travel of the disks [lo, hi). Without branches, so that the loop vectorises.
GRANSHEAR_CLONES_AVX2 Travel travelOf(const double* __restrict x, const double* __restrict y,
                                      const int* __restrict imageX, const int* __restrict imageY,
                                      const double* __restrict x0, const double* __restrict y0,
                                      double Lx, double Ly, std::size_t lo, std::size_t hi) {
    // Four lanes of each bound (GCC's vectors: without -ffast-math it would not vectorise a
    // reduction of min or max), combined at the end. The last few disks fill the lanes of a last
    // four, the last disk repeated (a bound taken twice is the same bound). No vector crosses a
    // call: in the baseline clone that would change the ABI.
    constexpr double inf = std::numeric_limits<double>::infinity();
    FourDoubles far2{}, loX = FourDoubles{} + inf, hiX = FourDoubles{} - inf, loY = loX, hiY = hiX;
    using FourInts = std::int32_t __attribute__((vector_size(4 * sizeof(std::int32_t))));
    for (std::size_t i = lo; i < hi; i += 4) {
        FourDoubles dx, dy;
        if (i + 4 <= hi) {
            FourDoubles xs, ys, xs0, ys0;
            FourInts ix, iy;
            std::memcpy(&xs, x + i, sizeof xs);
            std::memcpy(&ys, y + i, sizeof ys);
            std::memcpy(&xs0, x0 + i, sizeof xs0);
            std::memcpy(&ys0, y0 + i, sizeof ys0);
            std::memcpy(&ix, imageX + i, sizeof ix);
            std::memcpy(&iy, imageY + i, sizeof iy);
            dx = (xs + __builtin_convertvector(ix, FourDoubles) * Lx) - xs0;
            dy = (ys + __builtin_convertvector(iy, FourDoubles) * Ly) - ys0;
        } else {
            for (std::size_t k = 0; k < 4; ++k) {
                const std::size_t m = std::min(i + k, hi - 1);
                dx[k] = (x[m] + imageX[m] * Lx) - x0[m];
                dy[k] = (y[m] + imageY[m] * Ly) - y0[m];
            }
        }
        const FourDoubles d2 = dx * dx + dy * dy;
        far2 = (d2 > far2) | (d2 != d2) ? d2 : far2; // a NaN kept: stale
        loX = dx < loX ? dx : loX;
        hiX = dx > hiX ? dx : hiX;
        loY = dy < loY ? dy : loY;
        hiY = dy > hiY ? dy : hiY;
    }
    Travel t;
    for (int k = 0; k < 4; ++k) t.merge({far2[k], loX[k], hiX[k], loY[k], hiY[k]});
    return t;
}

/// inside[i] for disks [lo, hi): 0 within `margin` of an edge it may cross, 1 farther, 2 farther
/// than `deep` too (yOpen: no y edge). Returns whether every disk lies in the box. Four at a
/// time in GCC's vectors (GCC leaves the plain loop of byte stores scalar); the last few fill a
/// last four, the last disk repeated, as travelOf's.
GRANSHEAR_INLINE inline bool insideOf(const double* __restrict x, const double* __restrict y,
                                      bool yOpen, double Lx, double Ly, double margin, double deep,
                                      std::uint8_t* __restrict inside, std::size_t lo,
                                      std::size_t hi) {
    // Farther than d from both ends of [0, L), and in [0, L): lanes of all 1s or 0.
    const auto away = [](FourDoubles pos, double L, double d) { return (pos > d) & (pos < L - d); };
    const auto in = [](FourDoubles pos, double L) { return (pos >= 0.0) & (pos < L); };
    const FourMasks open = FourMasks{} - (yOpen ? 1 : 0);
    FourMasks all = FourMasks{} - 1;
    for (std::size_t i = lo; i < hi; i += 4) {
        FourDoubles xs, ys;
        if (i + 4 <= hi) {
            std::memcpy(&xs, x + i, sizeof xs);
            std::memcpy(&ys, y + i, sizeof ys);
        } else {
            for (std::size_t k = 0; k < 4; ++k) {
                xs[k] = x[std::min(i + k, hi - 1)];
                ys[k] = y[std::min(i + k, hi - 1)];
            }
        }
        all &= in(xs, Lx) & (open | in(ys, Ly));
        const FourMasks level = (away(xs, Lx, margin) & (open | away(ys, Ly, margin))) +
                                (away(xs, Lx, deep) & (open | away(ys, Ly, deep)));
        for (std::size_t k = 0; k < std::min<std::size_t>(4, hi - i); ++k)
            inside[i + k] = static_cast<std::uint8_t>(-level[k]);
    }
    return all[0] & all[1] & all[2] & all[3];
}

} // namespace

void NeighborList::build(const State& s, double skin, std::size_t disksPerBlock,
                         InstructionSet set) {
    make(s, skin, disksPerBlock, set, nullptr);
}

bool NeighborList::refresh(const State& s, double skin, std::size_t disksPerBlock,
                           InstructionSet set, double movedAtMost) {
    // stale() measures the travel at these positions before it says true (or N changed).
    if (!stale(s, movedAtMost)) return false;
    const std::size_t nBlocks = blocks_.size();
    // Partial rebuilds only where blocks are slabs of an open y, and few enough for stale()'s
    // pairs of blocks.
    if (s.size() != n_ || skin != skin_ || !blocksApart() || s.box.periodicY ||
        blockCount(s.size(), disksPerBlock) != nBlocks) {
        make(s, skin, disksPerBlock, set, nullptr);
        return true;
    }
    // The partial build's blocks are rebuilt with the stale ones: they share its positions.
    std::vector<std::uint8_t> rebuild(nBlocks);
    std::size_t count = 0;
    for (std::size_t b = 0; b < nBlocks; ++b)
        count += rebuild[b] = static_cast<std::uint8_t>(partial_[b] | stale_[b]);
    make(s, skin, disksPerBlock, set, 2 * count > nBlocks ? nullptr : &rebuild);
    return true;
}

void NeighborList::make(const State& s, double skin, std::size_t disksPerBlock, InstructionSet set,
                        const std::vector<std::uint8_t>* rebuild) {
    const std::size_t n = s.size();
    if (n >= std::numeric_limits<std::uint32_t>::max())
        throw std::invalid_argument("cells engine: N = " + std::to_string(n) +
                                    " exceeds the neighbour list limit of 2^32 - 1 disks");
    const bool whole = rebuild == nullptr;
    n_ = n;
    skin_ = skin;
    ++builds_;
    partialBuilds_ += !whole;
    since_ = 0.0;
    const Separation sep(s.box);
    const bool pY = s.box.periodicY;
    periodicY_ = pY;
    reach_ = largestContactDistance(s) + skin;
    // The positions in cell order go where the positions the build is judged from go at its end.
    std::vector<double>& xRef = whole ? x0_ : x1_;
    std::vector<double>& yRef = whole ? y0_ : y1_;
    const CellGrid grid = CellGrid::over(s, reach_);
    const std::size_t nCells = grid.cells();

    // Counting sort of disks by cell (each disk's cell found on the threads: the divisions).
    cellOf_.resize(n);
    forRanges(n, kDisksPerRange, [&](std::size_t lo, std::size_t hi) {
        callOn(set, [&](auto) GRANSHEAR_INLINE {
            grid.cellsOf(s.x.data(), s.y.data(), cellOf_.data(), lo, hi);
        });
    });
    cellStart_.assign(nCells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++cellStart_[cellOf_[i] + 1];
    for (std::size_t c = 0; c < nCells; ++c) cellStart_[c + 1] += cellStart_[c];
    // Slots past the last disk (0): the distance loop reads candidates four at a time.
    byCell_.assign(n + kPad, 0);
    {
        std::vector<std::uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
        for (std::size_t i = 0; i < n; ++i)
            byCell_[fill[cellOf_[i]]++] = static_cast<std::uint32_t>(i);
    }

    // The disks in cell order as structure-of-arrays, so that a row of three cells is one
    // stretch of memory. x0_ and y0_ hold them until the reference positions are taken below;
    // h0_ the radii (loaded four at a time rather than gathered by index, for 8 B per disk: one
    // build of 66,412 sheared disks took 3.24 ms with the gathers, 2.76 without). Slots past the
    // last disk in each, as in byCell_.
    xRef.resize(n + kPad);
    yRef.resize(n + kPad);
    h0_.resize(n + kPad);
    std::fill(xRef.begin() + static_cast<std::ptrdiff_t>(n), xRef.end(), 0.0);
    std::fill(yRef.begin() + static_cast<std::ptrdiff_t>(n), yRef.end(), 0.0);
    std::fill(h0_.begin() + static_cast<std::ptrdiff_t>(n), h0_.end(), 0.0);
    forRanges(n, kDisksPerRange, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t m = lo; m < hi; ++m) {
            const std::uint32_t k = byCell_[m];
            xRef[m] = s.x[k];
            yRef[m] = s.y[k];
            h0_[m] = 0.5 * s.diameter[k];
        }
    });

    // Disks that cannot cross a periodic edge before the list is stale: farther than a disk may
    // travel (skin, stale()) from the edges (and a margin far above the round-off of the stale
    // test's unwrapped positions);
    // deep ones are farther by a partner's reach too, so that their partners are inside as well
    // when every disk lies in the box (a caller may keep positions unfolded: then no disk is).
    const double margin = skin * (1.0 + 1e-9) + 1e-9 * std::max(s.box.Lx, s.box.Ly);
    const double deep = margin + reach_;
    const bool yOpen = !pY;              // no y edge to cross
    std::vector<std::uint8_t> inside(n); // 0 near an edge, 1 inside, 2 deep (freed with the build)
    std::atomic<bool> folded{true};
    forRanges(n, kDisksPerRange, [&](std::size_t lo, std::size_t hi) {
        callOn(set, [&](auto) GRANSHEAR_INLINE {
            if (!insideOf(s.x.data(), s.y.data(), yOpen, s.box.Lx, s.box.Ly, margin, deep,
                          inside.data(), lo, hi))
                folded.store(false, std::memory_order_relaxed);
        });
    });
    // A row is plain when its disk and partners stay inside and each pair's plain difference
    // stays under half a period while the two move (by up to skin each): a deep disk's partners
    // lie within `reach`, so its row is plain when the box is that wide (and folded).
    const double halfLx = 0.5 * s.box.Lx - 2.0 * margin, halfLy = 0.5 * s.box.Ly - 2.0 * margin;
    const bool allFolded = folded.load(); // cells hold their disks' folded positions
    const bool wide = reach_ < halfLx && (yOpen || reach_ < halfLy) && allFolded;
    const auto plainRow = [&](std::uint32_t i, const std::uint32_t* partners, std::size_t count) {
        if (inside[i] != 1) return inside[i] == 2 && wide;
        bool plain = true;
        for (std::size_t k = 0; k < count; ++k) {
            const std::uint32_t j = partners[k];
            plain &= (inside[j] != 0) & (std::abs(s.x[i] - s.x[j]) < halfLx) &
                     (yOpen | (std::abs(s.y[i] - s.y[j]) < halfLy));
        }
        return plain;
    };

    // Rows, block by block (each block its own buffer, so blocks build in parallel).
    const CellSorted sorted(grid, cellStart_, byCell_); // its bounds freed with the build
    if (whole) blocks_.resize(blockCount(n, disksPerBlock));
    begin_.resize(n);
    cross_.resize(n);
    end_.resize(n);
    plain_.resize(n);
    const auto rowsOfBlock = [&](auto walled, std::size_t b, auto on) GRANSHEAR_INLINE {
        const std::uint32_t lo = blockBegin(b), hi = blockBegin(b + 1);
        // Built in a vector of this thread's own and moved back: the vectors in blocks_ lie side
        // by side, and two threads growing neighbours would share their cache lines (measured:
        // two threads took longer than one).
        // Its rows [0, used) are followed by room for a row's candidates, into which the scan
        // writes the row's partners in the block directly; cut to `used` at the end.
        std::vector<std::uint32_t> rows = std::move(blocks_[b]);
        std::size_t used = 0;
        std::vector<std::uint32_t> other; // a row's partners in other blocks
        Stretches around;
        std::uint32_t aroundCell = std::numeric_limits<std::uint32_t>::max();
        std::uint32_t at = 0; // i's position in the cell-sorted disks
        for (std::uint32_t i = lo; i < hi; ++i) {
            // Disks in the memory order come cell by cell and share their cell's stretches; the
            // next disk of the same cell is the next in its cell's (ascending) part of byCell_.
            if (cellOf_[i] != aroundCell) {
                aroundCell = cellOf_[i];
                sorted.around(aroundCell, lo, hi, around);
                if (other.size() < around.candidates + kPad) other.resize(around.candidates + kPad);
                at = cellStart_[aroundCell];
                while (byCell_[at] != i) ++at;
            } else {
                ++at;
            }
            // Room grown as insert would (capacity doubled when full), and filled a page at a
            // time: capacity never filled is never touched, so it takes no memory (peak RSS).
            if (const std::size_t room = used + around.candidates + kPad; rows.size() < room) {
                if (rows.capacity() < room) rows.reserve(std::max(room, 2 * rows.capacity()));
                rows.resize(std::min(rows.capacity(), room + kPage));
            }
            const double xi = s.x[i], yi = s.y[i], ri = 0.5 * s.diameter[i] + skin;
            std::size_t nOwn = 0, nOther = 0;
            // No branch on whether a candidate is a partner (one the predictor would miss): a
            // bulk disk's kept candidates go to the front of each four and are stored at once; a
            // boundary disk's (few) are each written to both buffers and kept by advancing one
            // count or neither. Partners in the block are listed above i only (each pair once),
            // the others all; a boundary disk takes bulk partners only, and a disk whose
            // candidates all lie in the block skips the test of which do; a bulk one among them
            // in a plain stencil skips the nearest image too.
            // A stretch of disks in this block at or below i holds no partner of i's row (in
            // cell order, the row of cells below i's): skipped.
            const auto scan = [&](auto bulkI, auto allInBlock, auto images) GRANSHEAR_INLINE {
                // Raw pointers, so that the stores to the rows need not reload the arrays' bases.
                const double* __restrict xs = xRef.data();
                const double* __restrict ys = yRef.data();
                const std::uint32_t* __restrict js = byCell_.data();
                const double* __restrict hs = h0_.data();
                std::uint32_t* __restrict ownOut = rows.data() + used;
                std::uint32_t* __restrict otherOut = other.data();
                for (std::size_t t = 0; t < around.count; ++t) {
                    if ((around.highest[t] <= i) & (around.lowest[t] >= lo)) continue;
                    const std::uint32_t to = around.end[t];
                    for (std::uint32_t m = around.from(t, i, at, lo); m < to; m += 4) {
                        // Four candidates at a time, those past the stretch's end dropped.
                        FourDoubles xj, yj;
                        FourIndices j;
                        std::memcpy(&xj, xs + m, sizeof xj);
                        std::memcpy(&yj, ys + m, sizeof yj);
                        std::memcpy(&j, js + m, sizeof j);
                        FourDoubles hj;
                        std::memcpy(&hj, hs + m, sizeof hj);
                        constexpr bool Images = decltype(images)::value;
                        const FourDoubles dx = Images ? sep.dx(xi - xj) : xi - xj;
                        const FourDoubles dy =
                            Images ? sep.dyFor<decltype(walled)::value>(yi - yj) : yi - yj;
                        const FourDoubles cut = ri + hj;
                        // Lanes all 1s or 0, as wide as the doubles'; the indices widened to
                        // match (exactly: they are below 2^32).
                        const FourMasks keep =
                            (dx * dx + dy * dy < cut * cut) & kBefore[std::min(to - m, 4u)];
                        const FourMasks jj = __builtin_convertvector(j, FourMasks);
                        // A bulk row keeps the lanes a mask selects: those partners to the front
                        // of the four (kPack), stored at once.
                        const auto append = [&](std::uint32_t* out, std::size_t& count,
                                                FourMasks take) GRANSHEAR_INLINE {
                            const unsigned bits = lanesSet(take, on);
                            FourIndices lanes;
                            std::memcpy(&lanes, kPack[bits].data(), sizeof lanes);
                            const FourIndices packed = permuted(j, lanes);
                            std::memcpy(out + count, &packed, sizeof packed);
                            count += static_cast<std::size_t>(std::popcount(bits));
                        };
                        if constexpr (decltype(allInBlock)::value && decltype(bulkI)::value) {
                            append(ownOut, nOwn, keep & (jj > i));
                        } else if constexpr (decltype(bulkI)::value) {
                            append(ownOut, nOwn, keep & (jj > i) & (jj < hi));
                            append(otherOut, nOther, keep & ((jj < lo) | (jj >= hi)));
                        } else if constexpr (decltype(allInBlock)::value) {
                            const FourMasks take = keep & (jj > i);
                            for (std::uint32_t l = 0; l < 4; ++l) {
                                ownOut[nOwn] = j[l];
                                nOwn += static_cast<std::size_t>(take[l] & 1) &
                                        (s.role[j[l]] == Role::Bulk);
                            }
                        } else {
                            const FourMasks above = keep & (jj > i) & (jj < hi),
                                            elsewhere = keep & ((jj < lo) | (jj >= hi));
                            for (std::uint32_t l = 0; l < 4; ++l) {
                                const bool bulkJ = s.role[j[l]] == Role::Bulk;
                                ownOut[nOwn] = j[l];
                                otherOut[nOther] = j[l];
                                nOwn += static_cast<std::size_t>(above[l] & 1) & bulkJ;
                                nOther += static_cast<std::size_t>(elsewhere[l] & 1) & bulkJ;
                            }
                        }
                    }
                }
            };
            const bool bulk = s.role[i] == Role::Bulk;
            const std::true_type yes;
            const std::false_type no;
            if (around.inBlock && bulk)
                around.plain&& allFolded ? scan(yes, yes, no) : scan(yes, yes, yes);
            else if (around.inBlock)
                scan(no, yes, yes);
            else
                bulk ? scan(yes, no, yes) : scan(no, no, yes);
            // The stretches ascend by cell, and cells in ascending order hold ascending indices
            // once the disks are in cell order (the engine's memory order): then nothing needs
            // sorting.
            std::uint32_t* const row = rows.data() + used;
            if (!std::is_sorted(row, row + nOwn)) std::sort(row, row + nOwn);
            if (!std::is_sorted(other.data(), other.data() + nOther))
                std::sort(other.data(), other.data() + nOther);
            // The partners in other blocks follow (a candidate is in at most one of the two).
            std::copy(other.data(), other.data() + nOther, row + nOwn);
            begin_[i] = static_cast<std::uint32_t>(used);
            cross_[i] = static_cast<std::uint32_t>(used + nOwn);
            used += nOwn + nOther;
            end_[i] = static_cast<std::uint32_t>(used);
            plain_[i] = plainRow(i, row, nOwn + nOther);
        }
        rows.resize(used);
        blocks_[b] = std::move(rows);
    };
    // The blocks to build, listed so that the threads share them (a static split of all blocks
    // would give a partial build's few, side by side in the box, to one thread).
    const std::size_t nBlocks = blocks_.size();
    std::vector<std::size_t> toBuild;
    for (std::size_t b = 0; b < nBlocks; ++b)
        if (whole || (*rebuild)[b]) toBuild.push_back(b);
    forBlocks(toBuild.size(), [&](std::size_t k) {
        const std::size_t b = toBuild[k];
        callOn(set, [&](auto on) GRANSHEAR_INLINE {
            pY ? rowsOfBlock(std::false_type{}, b, on) : rowsOfBlock(std::true_type{}, b, on);
        });
    });
    double farthest = 0.0; // the largest unwrapped coordinate
    std::mutex merging;
    forRanges(n, kDisksPerRange, [&](std::size_t lo, std::size_t hi) {
        double part = 0.0;
        for (std::size_t i = lo; i < hi; ++i) {
            xRef[i] = s.unwrappedX(i);
            yRef[i] = s.unwrappedY(i);
            part = std::max({part, std::abs(xRef[i]), std::abs(yRef[i])});
        }
        const std::lock_guard lock(merging);
        farthest = std::max(farthest, part);
    });
    // The round-off of a displacement stale() measures, far above its few units in the last
    // place of the unwrapped coordinates (at most farthest + skin while the list is fresh); a
    // partial build's blocks and the others' are judged by the larger.
    roundOff_ = std::max(whole ? 0.0 : roundOff_, 1e-12 * (farthest + skin));
    // Every disk is where the rebuilt rows were listed: no travel since their positions. The
    // others' travel since the whole build, and every block's y extent, are as stale() just
    // measured them (at these positions): a partial build takes the extents of its blocks only.
    travel_.resize(nBlocks);
    partial_.resize(nBlocks);
    stale_.assign(nBlocks, 0);
    built_.resize(nBlocks);
    forBlocks(nBlocks, [&](std::size_t b) {
        BlockTravel& t = travel_[b];
        t.part = Travel{0.0, 0.0, 0.0, 0.0, 0.0};
        partial_[b] = static_cast<std::uint8_t>(!whole && (*rebuild)[b]);
        if (!whole && !(*rebuild)[b]) return;
        const std::uint32_t lo = blockBegin(b), hi = blockBegin(b + 1);
        std::tie(t.yLo, t.yHi) =
            lo < hi ? valueExtent(s.y.data() + lo, hi - lo) : std::pair{0.0, 0.0};
        if (whole) t.whole = t.part;
        built_[b] = {t.yLo, t.yHi};
    });
    if (blocksApart()) {
        nearAtBuild_.resize(nBlocks * nBlocks);
        for (std::size_t b = 0; b < nBlocks; ++b)
            if (whole || (*rebuild)[b])
                for (std::size_t c = 0; c < nBlocks; ++c)
                    nearAtBuild_[b * nBlocks + c] =
                        static_cast<std::uint8_t>(near(b, travel_[c].yLo, travel_[c].yHi));
    }
    gatherNear();
    std::uint64_t own = 0, across = 0;
    for (std::size_t i = 0; i < n; ++i) own += cross_[i] - begin_[i], across += end_[i] - cross_[i];
    pairs_ = static_cast<double>(own) + 0.5 * static_cast<double>(across);
}

bool NeighborList::stale(const State& s, double movedAtMost) {
    const std::size_t n = s.size();
    if (n != n_) return true;
    // With the round-off of each step's positions (a few units in the last place of coordinates
    // within the box: far below this), and of the two measures of the travel (roundOff_).
    since_ += movedAtMost + 1e-12 * (std::abs(s.box.Lx) + std::abs(s.box.Ly));
    if (!anyStale(since_ + roundOff_, false)) return false;
    measure(s);
    return anyStale(roundOff_, true);
}

void NeighborList::measure(const State& s) {
    const double Lx = s.box.Lx, Ly = s.box.Ly;
    const bool part = std::find(partial_.begin(), partial_.end(), 1) != partial_.end();
    forBlocks(travel_.size(), [&](std::size_t b) {
        const std::uint32_t lo = blockBegin(b), hi = blockBegin(b + 1);
        BlockTravel& t = travel_[b];
        t.whole = travelOf(s.x.data(), s.y.data(), s.imageX.data(), s.imageY.data(), x0_.data(),
                           y0_.data(), Lx, Ly, lo, hi);
        if (part)
            t.part = travelOf(s.x.data(), s.y.data(), s.imageX.data(), s.imageY.data(), x1_.data(),
                              y1_.data(), Lx, Ly, lo, hi);
        std::tie(t.yLo, t.yHi) =
            lo < hi ? valueExtent(s.y.data() + lo, hi - lo) : std::pair{0.0, 0.0};
    });
    since_ = 0.0;
    gatherNear();
}

void NeighborList::gatherNear() {
    // Block b's rows hold every contact of its disks while each of them has travelled no farther
    // than the skin since the rows were built, and every disk that may touch one of them lies
    // within skin/2 of one common displacement (staleFrom): in an open y, the disks of every
    // block whose y now reaches within σ_max + skin of where b's disks were when built (they
    // have since moved less than the skin, and a contact is closer than σ_max); in a periodic y,
    // every disk. Blocks are gathered a skin farther, so that the same blocks hold until the
    // disks have moved that far since (by when the list is stale by their travel alone).
    // Also every block that was near when b's rows were built (nearAtBuild_): its disks may be
    // partners of b's rows, which must not cross a periodic edge while the rows are plain. A
    // NaN extent is near every block.
    // Where blocks are not judged apart (no partial build then), one judgement of every disk.
    const std::size_t nBlocks = travel_.size();
    if (!blocksApart()) {
        Travel all;
        for (const BlockTravel& t : travel_) all.merge(t.whole);
        near_.assign(1, all);
        return;
    }
    near_.assign(nBlocks, Travel{});
    for (std::size_t b = 0; b < nBlocks; ++b)
        for (std::size_t c = 0; c < nBlocks; ++c) {
            const BlockTravel& t = travel_[c];
            if (c == b || nearAtBuild_[b * nBlocks + c] || near(b, t.yLo, t.yHi))
                near_[b].merge(partial_[b] ? t.part : t.whole);
        }
}

bool NeighborList::blocksApart() const {
    return !periodicY_ && blocks_.size() >= 2 && blocks_.size() <= kMaxPartialBlocks;
}

bool NeighborList::near(std::size_t b, double yLo, double yHi) const {
    const double reach = (reach_ + skin_) * (1.0 + 1e-9) + roundOff_;
    return !(yHi + reach < built_[b].first) && !(yLo - reach > built_[b].second);
}

bool NeighborList::anyStale(double slack, bool record) {
    bool any = false;
    for (std::size_t b = 0; b < near_.size(); ++b) {
        // Each coordinate of each displacement has changed by at most `slack` since measured.
        const Travel& t = near_[b];
        const double far = std::sqrt(t.far2) + slack;
        const double wx = 0.5 * (t.hiX - t.loX) + slack, wy = 0.5 * (t.hiY - t.loY) + slack;
        const bool stale = staleFrom(far * far, wx * wx + wy * wy);
        if (record) stale_[b] = static_cast<std::uint8_t>(stale);
        any |= stale;
        if (any && !record) return true;
    }
    return any;
}

bool NeighborList::staleFrom(double far2, double halfBox2) const {
    // The list holds every pair closer than σ_ij (it listed those closer than σ_ij + skin) while
    // |d_i − d_j| <= skin for every pair: so it does when every displacement d lies within skin/2
    // of one common displacement c, zero or the bounding box's centre (a shear's walls drift far,
    // but together). No disk may travel farther than skin, the margin that keeps plain rows plain
    // (build()). A NaN is stale.
    const double half2 = 0.25 * skin_ * skin_;
    if (!(far2 <= skin_ * skin_)) return true;
    return !(far2 <= half2 || halfBox2 <= half2);
}

} // namespace granshear::cells
