#pragma once
/// \file ShearRun.hpp
/// One run of a scene: shear a prepared packing (MODEL.md §3), sample the stresses (MODEL.md §4)
/// and write the run directory: scene.toml (as run, defaults filled in), packing.data, final.data,
/// timeseries.csv, profiles.csv, summary.json, and dump.lammpstrj when asked. timeseries.csv and
/// dump.lammpstrj are streamed (appended as the run goes, synced at each checkpoint, cut back to
/// the checkpoint's length on resume); every other file appears whole or not at all. Checkpoints
/// (checkpoint.txt) are written every run.checkpoint_every steps, every run.checkpoint_minutes of
/// wall clock and on SIGINT/SIGTERM/SIGHUP (core/Interrupt.hpp); resuming from one continues the
/// time series bit for bit as if the run had never stopped.

#include "protocols/Preparation.hpp"
#include "protocols/RunPlan.hpp"
#include "scene/Scene.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace granshear {

/// The files a run writes into its directory (what --overwrite may clear).
const std::vector<std::string>& runOutputs();

/// A run stopped by the run-time check (non-finite values, or total energy grown beyond the
/// work supplied): its message names the step, the disk and the likely cause. The checkpoint
/// and outputs (status "failed") were written before it was thrown.
struct RunFailure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct RunReport {
    long steps = 0;       ///< steps done in total (including before a resume)
    double seconds = 0.0; ///< wall clock of the stepping, in total
    bool interrupted = false;
    double meanSigma = 0.0;       ///< over the averaging window (meaningless when !sampled)
    bool sampled = false;         ///< the averaging window holds samples
    std::string verdict;          ///< mode force's outcome, or the momentum balance's verdict
    bool alreadyComplete = false; ///< resumeRun found the run finished and wrote nothing
    int signal = 0;               ///< the signal that interrupted the run, if one did
};

struct RunControl {
    /// Stop (as on SIGINT: checkpoint, outputs marked interrupted) after this step; 0: never.
    long stopAfterStep = 0;
};

/// Runs `scene` from `packing` and writes everything into directory `dir` (created if needed).
/// Throws SceneError for bad input before anything is written. The packing is taken by value:
/// move it in, and its disks are not held twice.
RunReport runScene(const Scene& scene, PreparedPacking packing, const std::string& dir,
                   const RunControl& control = {});

/// Continues the run in `dir` from its checkpoint (its scene.toml gives the scene, and every
/// result-changing key of it must equal the checkpoint's). A finished run (summary.json status
/// "complete") is left as it is: the report says alreadyComplete.
RunReport resumeRun(const std::string& dir, const RunControl& control = {});

} // namespace granshear
