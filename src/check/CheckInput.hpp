#pragma once
/// \file CheckInput.hpp
/// What `granshear check` reads: another code's states and answers, as frames.
///
/// - A LAMMPS custom dump, one frame or many: columns `id type`, `x y` (or `xu yu`, `xs ys`),
///   `radius` (or `diameter`), the velocities `vx vy` the forces were computed with (required in
///   damped scenes), and optionally `fx fy` and `mass`. The box and its boundary flags come from
///   each frame (`pp ff pp`: walled, read by MODEL.md §2b's rule).
/// - Or a LAMMPS data file (one frame), with the forces in a CSV file `id,fx,fy`.
/// - A forces CSV with a `step` column (`step,id,fx,fy`) holds several frames: a dump's frames
///   (without their own fx fy) take their rows by step; a data file takes the file's one step.
/// - Optionally a values table (CSV or whitespace, a header naming the columns; LAMMPS's
///   `fix ave/time` files work as written: their last `#` line is the header) with one row per
///   frame (matched by a `step`/`TimeStep` column when there is one) giving scalar quantities:
///   columns named as Check.hpp's quantities are taken as they are, others are mapped with
///   QUANTITY=[-]COLUMN (a leading '-' negates: LAMMPS's stress/atom is minus the virial).
///
/// Roles are checked against geometry (issue 22 §2): a walled frame needs both walls, the top
/// disks' mean height above the bulk's and the bottom's below (rough walls interleave with the
/// bulk, so means are compared); a boundary type with disks in both halves of the box is one type
/// for both walls, refused unless roles are taken by height. Masses the input states are kept
/// beside the scene's (CheckFrame::givenMass) to be judged, and each number's printed precision
/// is kept as the rounding it allows (CheckFrame::round*).
///
/// Velocity-Verlet dumps write v(t + dt) after the final half kick, but the damping saw the
/// half-step v(t + dt/2) = v − (dt/2m) f: with halfStepDt > 0 those velocities are rebuilt from
/// each frame's own forces (for every disk, boundary disks included — their dumped forces are
/// what the wall fixes made them, so what moved them). Frames at step 0 are left as they are:
/// LAMMPS's set-up forces see the velocities as given.

#include "check/Check.hpp"
#include "io/TypeRoles.hpp"
#include "scene/Scene.hpp"

#include <string>
#include <vector>

namespace granshear {

struct CheckInputSpec {
    std::string state;  ///< a LAMMPS dump or data file
    std::string forces; ///< CSV id,fx,fy (a data file), or step,id,fx,fy (frames by step)
    std::string values; ///< values table (optional)
    std::vector<std::string> valueMap; ///< QUANTITY=[-]COLUMN
    TypeRoles roles = TypeRoles::standard();
    /// Boundary types' disks take their wall from their height (the upper half of the box: top),
    /// for inputs that give both walls one type (`--roles-by-y`).
    bool rolesByY = false;
    double mass = 1.0;          ///< the scene's mass: every disk's (a stated one is judged)
    double halfStepDt = 0.0;    ///< > 0: rebuild half-step velocities with this dt
    bool needVelocities = true; ///< the scene is damped: velocities must be given
};

struct CheckInputs {
    std::vector<CheckFrame> frames;
    std::string kind; ///< "dump" or "data file"
};

/// The half-step rebuild v − (dt/2m) f of a frame after a step (CheckInput.hpp's note), made for
/// frames given as arrays too; refuses a frame without every disk's force.
void rebuildHalfStep(CheckFrame& f, double dt, const std::string& where);

/// The check settings a scene gives (model, diameters, mass, dt) with `--tol CLASS=FACTOR` items
/// and the reference engine's limit; throws std::invalid_argument naming a bad `--tol`.
CheckSettings checkSettings(const Scene& scene, const std::vector<std::string>& tolerances,
                            long referenceMaxDisks);

/// Throws std::invalid_argument naming the file, line and field for anything malformed.
CheckInputs loadCheckInputs(const CheckInputSpec& spec);

} // namespace granshear
