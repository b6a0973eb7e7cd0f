#pragma once
/// \file Preparation.hpp
/// The paper's preparation (MODEL.md §2): random placement in the quench box L × (L + 2h),
/// periodic, a quench to the nearest energy minimum, then the split into bottom boundary (y < 0),
/// bulk and top boundary (y > L) with y no longer periodic. Periodic-only scenes quench an L × L
/// box of N0.

#include "observe/PackingDiagnostics.hpp"
#include "quench/Minimizer.hpp"
#include "scene/Scene.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace granshear {

struct PreparedPacking {
    State state; ///< walled: box L × L with y open, boundary disks in y ∈ [−h, L + h)
    long nBulk = 0, nTop = 0, nBottom = 0;
    double L = 0.0, h = 0.0;
    double phiQuench = 0.0; ///< packing fraction of the quench box
    double phiBulk = 0.0;   ///< area of bulk disks / L²
    MinimizeReport quench;
    PackingDiagnostics diagnostics; ///< of the quench box, after the quench
    /// Provenance: the placement seed (absent for a file that does not record one), and for a
    /// packing read from a file its path and SHA-256.
    std::optional<std::uint64_t> seed;
    std::string from, sha256;
};

/// The quench box a scene's preparation uses, before any disk is placed: side L of the bulk
/// (L² φ = N0 ā), boundary height h (0 without walls) and the number of disks placed in
/// L × (L + 2h), N_t = 2 round(φ L (L + 2h) / (2 ā)) (even: half small, half large).
struct PackingGeometry {
    double L = 0.0, h = 0.0;
    long disks = 0;
};
PackingGeometry packingGeometry(const Scene& scene);

PreparedPacking preparePacking(const Scene& scene);

/// Counts and packing fractions of a state read from a file (no quench). The state is taken
/// by value: move it in, and its disks are not copied.
PreparedPacking describePacking(State state, double h);

/// summary.json's provenance, geometry and quench sections of `packing` (JSON text, kept in the
/// run's checkpoint); `N0target` is the scene's N0.
std::string packingRecord(const PreparedPacking& packing, long N0target);

} // namespace granshear
