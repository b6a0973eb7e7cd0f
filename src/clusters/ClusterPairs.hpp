#pragma once
/// \file ClusterPairs.hpp
/// A cluster-pair force kernel in SIMD registers (issue 26 §1), after the scheme of GROMACS's
/// nbnxm: no gathers and no branch per pair.
///
/// The disks, in the order given (the engine's spatial order), are cut into clusters of
/// kClusterSize consecutive disks, the last one padded. The list holds pairs of clusters
/// (ci ≤ cj) with a disk pair closer than σ_ij + skin (sought among clusters whose bounding boxes
/// are that close), each with a mask of the disk pairs it stands for: not padding, not a disk
/// with itself, not counted twice (ci = cj: j after i), not two boundary disks (MODEL.md §2).
/// Most masks are whole; those that are not come first in each i-cluster's list, and only they
/// pay for the mask. The kernel takes the disks of an i-cluster one at a time against the
/// j-cluster in a vector, masks the pairs with r ≥ σ_ij, accumulates the forces in registers and
/// writes each cluster's once.
///
/// Highway compiles the kernel for every x86 target and chooses the best the CPU has at run
/// time; its baseline scalar target (SCALAR in Debian's Highway 1.0.3: one lane, plain C++) is
/// the fallback. The law is SpringDashpot's (cells/PairLaw.hpp), arranged for one division per
/// pair (ClusterPairs.cpp, VectorLaw): the cell engine's forces to round-off, not to the bit.
///
/// Not yet an engine: forces only (no energy, virial, contacts, wall forces), one thread, and the
/// caller rebuilds the list (the forces are right while no disk has moved skin/2 since).
///
/// A library of its own (granshear_clusters), the only one linking libhwy: Debian's libhwy.so
/// 1.0.3 runs RDTSCP in a static initializer, which valgrind 3.19 refuses on this machine's CPU
/// (cpuinfo lists no rdtscp), so a binary linking it cannot run under callgrind.

#include "cells/PairLaw.hpp"
#include "core/State.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace granshear::clusters {

using cells::SpringDashpot;

/// Disks per cluster: the AVX2 width in doubles. One size on every target (a narrower target
/// takes a j-cluster in several vectors), so the list and its masks do not depend on the CPU.
inline constexpr std::size_t kClusterSize = 4;
/// The mask of a cluster pair all of whose kClusterSize² disk pairs are computed.
inline constexpr std::uint16_t kWhole = 0xFFFF;

namespace detail {
/// What one kernel call reads and writes; arrays in cluster slots (disk 4c + k at slot 4c + k).
struct ClusterKernelArgs {
    const double *x, *y, *vx, *vy, *radius; ///< padded to whole clusters
    const std::uint32_t* first;             ///< cluster ci's pairs are [first[ci], first[ci + 1]),
    const std::uint32_t* whole;   ///< those from whole[ci] on with every bit of their mask set
    const std::uint32_t* partner; ///< cj of each pair
    /// Bit kClusterSize·k + l: slot k of ci and slot l of cj are a pair to compute.
    const std::uint16_t* mask;
    std::size_t clusters;
    double Lx, Ly, invLx, invLy;
    bool walled, damped;
    SpringDashpot law;
    double *fx, *fy; ///< padded, cleared by the caller
};
} // namespace detail

class ClusterPairs {
public:
    /// Clusters the disks of `s` in their order and lists the cluster pairs with a disk pair
    /// within σ_ij + skin (nearest image in x, and in y when periodic).
    void build(const State& s, double skin);
    /// The pair forces on every disk at the positions (and, damped, the velocities) of `s`, the
    /// same disks in the same order as the build, none moved more than skin/2 since:
    /// fx, fy (resized to N) as Result's, conservative plus damping.
    void forces(const State& s, const SpringDashpot& law, std::vector<double>& fx,
                std::vector<double>& fy);
    std::size_t clusters() const { return first_.empty() ? 0 : first_.size() - 1; }
    std::size_t clusterPairs() const { return partner_.size(); }
    /// Disk pairs the listed cluster pairs stand for (the masks' bits): the kernel's work.
    std::size_t diskPairs() const;
    /// Name of the Highway target forces() runs on ("AVX3", "AVX2", "SSE4", "SCALAR", ...): the
    /// best one the CPU supports, chosen at run time.
    static const char* target();

private:
    Box box_;
    std::vector<double> x_, y_, vx_, vy_, radius_; ///< per slot, padded
    std::vector<std::uint32_t> first_, whole_, partner_;
    std::vector<std::uint16_t> mask_;
};

} // namespace granshear::clusters
