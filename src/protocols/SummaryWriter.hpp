#pragma once
/// \file SummaryWriter.hpp
/// A run's summary.json, written whole (atomically) from the run's parts at its end, failure or
/// interruption. Every key path is held to io/OutputSchema.cpp's declaration (summaryText).

#include "integrate/VelocityVerlet.hpp"
#include "observe/RunSampler.hpp"
#include "protocols/RunCheckpoint.hpp"
#include "protocols/StopCriterion.hpp"
#include "scene/Scene.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace granshear {

/// What the summary is made of. References are to the run's own parts.
struct SummaryInputs {
    const Scene& scene; ///< as run
    const RunRecord& record;
    const RunSampler& sampler;
    const StopCriterion& stop;
    std::string status;  ///< "complete", "interrupted" or "failed"
    std::string failure; ///< a failed run's diagnostic, else empty
    std::string outcome; ///< mode force's verdict once decided, else empty
    bool walled = true;  ///< walls to balance (not a periodic box)
    EnergyBudget budget;
    double deltaKinetic = 0.0, deltaPotential = 0.0; ///< since step 0 (ε; NaN: unknown)
    long steps = 0;
    std::size_t disks = 0;
    long listBuilds = 0;
    std::optional<double> listedPairs; ///< Engine::listedPairs (absent: no list)
    /// The engine's instruction set and memory order (Engine::instructionSet, ::memoryOrder).
    std::string instructions = "baseline", memoryOrder = "as given";
    /// The streamed files' lengths, synced before the summary that vouches for them.
    std::uint64_t seriesBytes = 0;
    std::optional<std::uint64_t> dumpBytes; ///< absent without a dump
};

/// Writes `path` (summary.json) and returns the run's verdict: the outcome, else the momentum
/// balance's verdict, else "no samples in the averaging window" (or empty).
std::string writeSummary(const std::string& path, const SummaryInputs& in);

} // namespace granshear
