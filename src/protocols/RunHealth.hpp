#pragma once
/// \file RunHealth.hpp
/// The run-time health check of a shear run (MODEL.md §3): a run fails when a position or
/// velocity is not finite, a disk has left the scene (a bulk disk outside [−h, L_y + h] in a
/// walled box, or past the reach of core/Reach.hpp), or the total energy E = K + U has grown by
/// more than a tenth of its scale beyond the work the top boundary and the constraint supplied
/// (damping only removes energy). The message names the step, the disk and the likely cause.

#include "core/State.hpp"
#include "engine/Engine.hpp"
#include "scene/Scene.hpp"

#include <string>

namespace granshear {

/// The energy account a health check compares (ε): K + U now and at the run's start, and the
/// work supplied since.
struct EnergyAccount {
    double now = 0.0, start = 0.0, supplied = 0.0;
};

class RunHealth {
public:
    /// `dtBound`: the scene's stability bound (RunPlan.hpp); `h`: the boundary thickness.
    RunHealth(const Scene& scene, double dtBound, double h)
        : scene_(scene), dtBound_(dtBound), h_(h) {}

    /// Empty when the state at `step` is sound; else what went wrong, where, and the likely
    /// cause.
    std::string failure(const State& s, long step, const EnergyAccount& energy) const;

    /// failure() of a state no step has moved yet (a resumed checkpoint's), without its dt and
    /// cause, its energy evaluated on the run's prepared `engine` (an evaluation leaves nothing
    /// that changes a later result: it changes no Engine::internalState). `start`,
    /// `supplied` as EnergyAccount's.
    std::string failureBeforeAnyStep(Engine& engine, const State& s, long step, double start,
                                     double supplied) const;

    /// Why a run fails: dt above its bound, an unquenched packing (whose failure does not depend
    /// on dt), or else a dt too large for the scene's deepest overlaps or damping.
    std::string likelyCause() const;

private:
    const Scene& scene_;
    double dtBound_, h_;
};

/// The state can be written and read back (finite, within the reach): a failed run keeps its
/// final.data and checkpoint only then.
bool storable(const State& s);

} // namespace granshear
