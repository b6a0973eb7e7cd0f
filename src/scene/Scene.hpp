#pragma once
/// \file Scene.hpp
/// A run described by a TOML scene file. Every key, with its unit, range and meaning, is
/// declared once in scene/SceneSchema.cpp (defaults: the member initialisers below).
/// A scene names only what it needs; everything else takes the paper's defaults.

#include "core/State.hpp"
#include "engine/Engine.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

namespace granshear {

/// Bad scene input: the message names the file, the key and the allowed range.
struct SceneError : std::invalid_argument {
    using std::invalid_argument::invalid_argument;
};

/// [packing] phi's upper bound: the disks' area may be up to twice the box's (overlapping).
inline constexpr double kLargestPhi = 2.0;

struct PackingSpec {
    std::string from;               ///< LAMMPS data file to start from; empty: prepare one
    std::string fromSha256;         ///< when set, the SHA-256 the `from` file must have
    long N0 = 1024;                 ///< target number of bulk disks
    double phi = 0.85;              ///< packing fraction of the quench box
    std::uint64_t seed = 1;         ///< placement seed
    bool seedKnown = true;          ///< false for a `from` file that records no seed
    double boundaryThickness = 2.0; ///< h, height of each boundary layer (σ)
    bool walls = true;              ///< false: a periodic L × L box of N0 disks, no boundaries
    std::string minimizer = "cg";   ///< "cg" | "fire"
    double forceTolerance = 1e-12;  ///< quench stops when max |F_i| is below this (ε/σ)
};

struct ShearSpec {
    enum class Mode { None, Velocity, Force };
    Mode mode = Mode::Velocity;
    double rate = 1e-3;         ///< u/L_y (1/τ), mode velocity
    double stress = 4e-4;       ///< Σ = F0/L_x (ε/σ²), mode force
    bool linearProfile = false; ///< enforce ⟨v_x⟩(y) = u y/L_y each step (overshoot study)
    /// Stop criterion of mode force (MODEL.md §5), checked at every sample: the run has stopped
    /// when its strain advanced less than stopStrain over the last stopWindow (τ); it flows
    /// when |strain| reaches flowStrain; otherwise it is undecided when [run] time ends.
    double stopWindow = 1000.0;
    double stopStrain = 1e-4;
    double flowStrain = 10.0;
};

struct RunSpec {
    double strain = 1.0; ///< run until the top boundary has moved strain·L_y (0: use time)
    double time = 0.0;   ///< run for this long (τ) instead, when > 0
    double dt = 0.05;
    long sampleEvery = 10;    ///< steps between samples
    double averageFrom = 0.0; ///< strain from which samples enter the means and profiles
    double binWidth = 1.4;    ///< stress-bin width w (σ)
    std::string engine = "cells";
    double skin = 0.3;
    /// The cell engine's pair loop: "auto", "branch" or "weigh" (EngineOptions::PairTest; the
    /// same bits whichever runs).
    std::string pairLoop = "auto";
    /// The instruction set of the cell engine's hot loops: "auto" (the widest this CPU runs),
    /// "baseline" or "avx2" (EngineOptions::Instructions; the same bits on every set).
    std::string instructions = "auto";
    long checkpointEvery = 0; ///< steps between checkpoints (0: none by step count)
    /// Wall clock between checkpoints (min; 0: none by the clock), so that a SIGKILL or the
    /// OOM killer loses at most this much of a run.
    double checkpointMinutes = 10.0;
    long dumpEvery = 0;           ///< steps between trajectory dump frames (0: none)
    bool allowUnstableDt = false; ///< run even when dt exceeds the stability bound (warned)
    bool progress = true;         ///< progress line on a terminal
    /// Threads of the cell engine and the integrator (0: OpenMP's default, OMP_NUM_THREADS or
    /// else the cores this process may run on). The results are the same bits for any count.
    long threads = 0;

    /// The engine options these keys set (skin, pair loop, instruction set).
    EngineOptions engineOptions() const;
};

struct Scene {
    std::string source = "<default>"; ///< where the scene came from, for messages
    PackingSpec packing;
    Interaction interaction;
    double sizeRatio = 1.4;
    double mass = 1.0;
    ShearSpec shear;
    RunSpec run;
};

/// The embedded default scene (the paper's N0 ≈ 1024, φ = 0.85, u/L_y = 1e-3) as TOML text.
const char* defaultSceneText();

/// Parses and checks a scene. Unknown keys, wrong types and out-of-range values throw
/// SceneError naming `source`, the key and the allowed range.
Scene parseScene(const std::string& text, const std::string& source);
Scene loadScene(const std::string& path);

/// The scene with every default filled in, as TOML (for summary.json and `scene --default`):
/// every key of the schema in its order, each with a unit comment; a key without a value
/// (`from`, `time` or `strain`, an unknown `seed`) as a comment line. parseScene reads it
/// back to an identical Scene (floats are written as their shortest round-trip text).
std::string sceneToToml(const Scene& scene);

/// The scene schema as a JSON array of {table, key, type, unit, default, unset, allowed,
/// meaning, changes_results} (`granshear scene --schema`); default is null for a key unset by
/// default (then `unset` says what that means); an unbounded end of a range is null.
std::string sceneSchemaJson();

const char* modeName(ShearSpec::Mode mode);

} // namespace granshear
