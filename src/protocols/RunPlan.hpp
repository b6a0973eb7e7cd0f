#pragma once
/// \file RunPlan.hpp
/// Everything about a run that its inputs fix, worked out and checked before any work is done:
/// the box, the number of disks and of steps, the time-step bound, and a rough estimate of the
/// memory and time it will take. Every refusal (SceneError) names the key, its exact value and
/// the bound, before the quench starts and before the run directory is touched.

#include "core/State.hpp"
#include "scene/Scene.hpp"

#include <string>

namespace granshear {

/// Largest stable dt of velocity Verlet for the stiffest collective mode (MODEL.md §3):
/// dt < 2/(γ + √(γ² + ω²)), ω² = 2 z k_max/m_min, γ = z b/m_min, z = 6.
double stableTimeStep(const Interaction& interaction, double smallestDiameter, double smallestMass);

/// stableTimeStep for the scene's disks, with dt checked against it: above the bound a run is
/// refused, or (allow_unstable_dt) warned about on stderr when `warn`. Returns the bound.
double checkTimeStep(const Scene& scene, double smallestDiameter, double smallestMass,
                     bool warn = true);

/// Steps the run takes in a box of height Ly: [run] time / dt, or for a strain-ended run
/// strain · Ly / (u dt) with u = rate · Ly.
long stepCount(const Scene& scene, double Ly);

/// Total mass of the state's top boundary disks.
double topBoundaryMass(const State& state);

/// Refuses (SceneError) a force-mode stress that would move a top boundary of mass `topMass`
/// more than a tenth of the smallest diameter `dMin` per step before any contact acts, naming
/// the largest stress allowed; nothing to check in other modes.
void checkTopDrive(const Scene& scene, double topMass, double Lx, double dMin);

/// Refuses (SceneError) a state whose bulk disk would move more than half the smallest diameter
/// `dMin` in its first step at [run] dt from its velocity alone, naming the disk, its speed, the
/// largest allowed and `from` (where the state came from: its file and field), which the message
/// starts with (the state is to blame, not the scene).
void checkStartingSpeeds(const Scene& scene, const State& state, double dMin,
                         const std::string& from);

/// Refuses a shear mode other than "none" on a packing without walls or top boundary disks.
void checkShearable(const Scene& scene, const State& packing);

struct RunPlan {
    long disks = 0;          ///< every disk, boundaries included (expected, when prepared)
    double Lx = 0.0;         ///< box length (σ)
    double Ly = 0.0;         ///< sheared height, or the periodic box's height (σ)
    double dtBound = 0.0;    ///< the stability bound of the smallest, lightest disk (τ)
    bool unstableDt = false; ///< dt above dtBound, allowed by allow_unstable_dt
    long steps = 0;          ///< time steps of the run
    double memory = 0.0;     ///< rough peak resident memory (bytes)
    double quench = 0.0;     ///< rough quench time (s); 0 for a packing read from a file
    double stepping = 0.0;   ///< rough stepping time (s)
};

/// The plan of `scene`, started from `from` when given (a packing read from a file), else from
/// the packing the scene prepares. Throws SceneError naming the key, value and bound of the
/// first check that fails.
RunPlan planRun(const Scene& scene, const State* from);

/// The most memory this process can use: the smaller of /proc/meminfo's MemAvailable and the
/// cgroup's memory limit (v2 memory.max or v1 memory.limit_in_bytes), in bytes; 0 when neither
/// can be read.
double availableMemory();

/// Refuses (SceneError) a plan needing more than availableMemory().
void checkMemory(const Scene& scene, const RunPlan& plan);

/// "1134 disks, 20000 steps (dt 0.05, bound 0.54); estimated: memory 9 MB, quench 2 s, ..."
std::string describePlan(const RunPlan& plan);

} // namespace granshear
