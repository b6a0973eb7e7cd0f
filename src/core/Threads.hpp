#pragma once
/// \file Threads.hpp
/// The threads of the loops over disks and over the cell engine's blocks (OpenMP), in one
/// place. Work is cut by rules that the thread count cannot change the bits of: element-wise
/// updates (each disk alone) split any way, and sums over pairs are taken per block (a rule
/// fixed by N, cells/NeighborList.hpp) and combined in block order by the caller.

#include <algorithm>
#include <cstddef>

namespace granshear {

/// Sets the thread count: `requested` > 0 uses that many; 0 keeps OpenMP's default
/// (OMP_NUM_THREADS, else the cores in this process's affinity mask). Returns the count in use.
int useThreads(long requested);

/// The thread count the next parallel loop will use.
int threadCount();

/// Most threads a run may ask for ([run] threads, OMP_NUM_THREADS).
inline constexpr long kMaxThreads = 1024;

/// Refuses (std::invalid_argument) an OMP_NUM_THREADS that is set but is no whole number in
/// [1, kMaxThreads] (a list "4,2" is judged by its first entry, the count of the loops here):
/// OpenMP reads 99999999999 as 1215752191 threads, or ignores text, without a word.
void checkThreadEnvironment();

/// The largest OpenMP team a loop of forRanges or forBlocks ran with since the last
/// resetLargestTeam() (0: none entered OpenMP) — what the loops got, not what was asked for
/// (tests/test_engine_determinism.cpp). Noted once per parallel loop, by the thread given item 0.
int largestTeam();
void resetLargestTeam();
namespace detail {
void noteTeam(); ///< inside a parallel region: records omp_get_num_threads()
}

/// Calls body(lo, hi) on consecutive ranges covering [0, n). With one thread, or fewer than
/// 2·grain items, that is one call on this thread and OpenMP is not entered at all (waking a
/// team costs more than a small loop). For element-wise work only: the split follows the
/// thread count.
template <class Body>
void forRanges(std::size_t n, std::size_t grain, const Body& body) {
    const auto threads = static_cast<std::size_t>(threadCount());
    if (threads <= 1 || n < 2 * grain) {
        body(std::size_t{0}, n);
        return;
    }
    const std::size_t parts = std::min(threads, n / grain);
#pragma omp parallel for schedule(static) num_threads(static_cast <int>(parts))
    for (std::size_t p = 0; p < parts; ++p) {
        if (p == 0) detail::noteTeam();
        body(p * n / parts, (p + 1) * n / parts);
    }
}

/// Calls body(b) for every b in [0, count), each thread a contiguous run of blocks; serially,
/// without entering OpenMP, when there is one block or one thread. Contiguous, not handed out one
/// at a time: the disks of a thread's blocks are then those its forRanges share of the
/// integrator's passes just touched, still in its core's cache (measured, 2 threads, 65,536 disks:
/// 15.9 ns per atom-step handed out, 13.4 contiguous, though blocks differ in cost).
template <class Body>
void forBlocks(std::size_t count, const Body& body) {
    if (count <= 1 || threadCount() <= 1) {
        for (std::size_t b = 0; b < count; ++b) body(b);
        return;
    }
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < count; ++b) {
        if (b == 0) detail::noteTeam();
        body(b);
    }
}

/// Disks per range of the element-wise loops: below twice this a loop stays on one thread.
constexpr std::size_t kDisksPerRange = 8192;

} // namespace granshear
