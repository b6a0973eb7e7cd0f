#include "cells/NeighborList.hpp"

#include "cells/CellGrid.hpp"

#include "core/MinimumImage.hpp"
#include "core/Threads.hpp"

#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace granshear::cells {

void NeighborList::build(const State& s, double skin, std::size_t disksPerBlock) {
    const std::size_t n = s.size();
    if (n >= std::numeric_limits<std::uint32_t>::max())
        throw std::invalid_argument("cells engine: N = " + std::to_string(n) +
                                    " exceeds the neighbour list limit of 2^32 - 1 disks");
    n_ = n;
    skin_ = skin;
    ++builds_;
    const Separation sep(s.box);
    const bool pY = s.box.periodicY;
    const CellGrid grid = CellGrid::over(s, largestContactDistance(s) + skin);
    const int nx = grid.nx, ny = grid.ny;
    const std::size_t nCells = grid.cells();

    // Counting sort of disks by cell (each disk's cell found on the threads: the divisions).
    cellOf_.resize(n);
    forRanges(n, kDisksPerRange, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t i = lo; i < hi; ++i) cellOf_[i] = grid.cellOf(s.x[i], s.y[i]);
    });
    cellStart_.assign(nCells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++cellStart_[cellOf_[i] + 1];
    for (std::size_t c = 0; c < nCells; ++c) cellStart_[c + 1] += cellStart_[c];
    byCell_.resize(n);
    {
        std::vector<std::uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
        for (std::size_t i = 0; i < n; ++i)
            byCell_[fill[cellOf_[i]]++] = static_cast<std::uint32_t>(i);
    }

    // Rows, block by block (each block its own buffer, so blocks build in parallel). Row i takes
    // the disks of the 3×3 cells around its own, in ascending cell order; a grid 1 or 2 cells
    // wide along a periodic axis would visit a cell twice, so its stencil drops repeats.
    const bool repeats = nx < 3 || (pY && ny < 3);
    blocks_.resize(blockCount(n, disksPerBlock));
    begin_.resize(n);
    cross_.resize(n);
    end_.resize(n);
    forBlocks(blocks_.size(), [&](std::size_t b) {
        const std::uint32_t lo = blockBegin(b), hi = blockBegin(b + 1);
        std::vector<std::uint32_t>& rows = blocks_[b];
        rows.clear();
        std::vector<std::uint32_t> own, other; // a row's partners, in and out of the block
        for (std::uint32_t i = lo; i < hi; ++i) {
            const int cx = static_cast<int>(cellOf_[i] % static_cast<std::uint32_t>(nx));
            const int cy = static_cast<int>(cellOf_[i] / static_cast<std::uint32_t>(nx));
            std::array<std::uint32_t, 9> stencil{};
            std::ptrdiff_t ns = 0;
            for (int ddy = -1; ddy <= 1; ++ddy) {
                int ncy = cy + ddy;
                if (pY)
                    ncy = (ncy + ny) % ny;
                else if (ncy < 0 || ncy >= ny)
                    continue;
                for (int ddx = -1; ddx <= 1; ++ddx) {
                    const auto cell = static_cast<std::uint32_t>(ncy * nx + (cx + ddx + nx) % nx);
                    if (!repeats || std::find(stencil.begin(), stencil.begin() + ns, cell) ==
                                        stencil.begin() + ns)
                        stencil[static_cast<std::size_t>(ns++)] = cell;
                }
            }
            begin_[i] = static_cast<std::uint32_t>(rows.size());
            std::size_t candidates = 0;
            for (std::size_t t = 0; t < static_cast<std::size_t>(ns); ++t)
                candidates += cellStart_[stencil[t] + 1] - cellStart_[stencil[t]];
            if (own.size() < candidates) own.resize(candidates), other.resize(candidates);
            // Every candidate is written to both buffers and kept by advancing one count or
            // neither: no branch on whether it is a partner (one the predictor would miss).
            std::size_t nOwn = 0, nOther = 0;
            const bool bulkI = s.role[i] == Role::Bulk;
            const double xi = s.x[i], yi = s.y[i], ri = 0.5 * s.diameter[i] + skin;
            for (std::size_t t = 0; t < static_cast<std::size_t>(ns); ++t)
                for (std::uint32_t m = cellStart_[stencil[t]]; m < cellStart_[stencil[t] + 1];
                     ++m) {
                    const std::uint32_t j = byCell_[m];
                    const bool mine = j >= lo && j < hi;
                    const double dx = sep.dx(xi - s.x[j]);
                    const double dy = sep.dy(yi - s.y[j]);
                    const double cut = ri + 0.5 * s.diameter[j];
                    const bool keep = (dx * dx + dy * dy < cut * cut) & !(mine & (j <= i)) &
                                      (bulkI | (s.role[j] == Role::Bulk));
                    own[nOwn] = j;
                    other[nOther] = j;
                    nOwn += keep & mine;
                    nOther += keep & !mine;
                }
            rows.insert(rows.end(), own.begin(), own.begin() + static_cast<std::ptrdiff_t>(nOwn));
            const auto cross = other.begin(),
                       crossEnd = cross + static_cast<std::ptrdiff_t>(nOther);
            // Cells in ascending order hold ascending indices once the disks are in cell order
            // (the engine's memory order): then nothing needs sorting.
            if (!std::is_sorted(rows.begin() + begin_[i], rows.end()))
                std::sort(rows.begin() + begin_[i], rows.end());
            if (!std::is_sorted(cross, crossEnd)) std::sort(cross, crossEnd);
            cross_[i] = static_cast<std::uint32_t>(rows.size());
            rows.insert(rows.end(), cross, crossEnd);
            end_[i] = static_cast<std::uint32_t>(rows.size());
        }
    });
    x0_.resize(n);
    y0_.resize(n);
    forRanges(n, kDisksPerRange, [&](std::size_t lo, std::size_t hi) {
        for (std::size_t i = lo; i < hi; ++i) {
            x0_[i] = s.unwrappedX(i);
            y0_[i] = s.unwrappedY(i);
        }
    });
}

bool NeighborList::stale(const State& s) const {
    const std::size_t n = s.size();
    if (n != n_) return true;
    const double limit2 = 0.25 * skin_ * skin_;
    const double Lx = s.box.Lx, Ly = s.box.Ly;
    std::atomic<bool> moved{false};
    forRanges(n, kDisksPerRange, [&](std::size_t lo, std::size_t hi) {
        int any = 0; // or-ed without branches, so the loop vectorises
        for (std::size_t i = lo; i < hi; ++i) {
            const double dx = (s.x[i] + s.imageX[i] * Lx) - x0_[i];
            const double dy = (s.y[i] + s.imageY[i] * Ly) - y0_[i];
            any |= dx * dx + dy * dy > limit2;
        }
        if (any) moved.store(true, std::memory_order_relaxed);
    });
    return moved.load();
}

} // namespace granshear::cells
