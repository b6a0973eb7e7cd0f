#pragma once
/// \file RunCheckpoint.hpp
/// What a shear run's checkpoint.txt holds (the format: io/Checkpoint.hpp), declared once with
/// each field's count and range, and the checks a loaded checkpoint must pass before a resumed
/// run believes it: its state passes what a data file must (ids unique and >= 1, lengths > 0,
/// positions and image counts within the reach of core/Reach.hpp), it agrees with the packing
/// record beside it, and — for a finished run — every output is the file the run wrote. What a
/// run is (running or complete) comes from this file alone, never from summary.json.

#include "integrate/VelocityVerlet.hpp"
#include "io/Checkpoint.hpp"
#include "io/DataFile.hpp"
#include "io/StreamedFile.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace granshear {

/// What a run carries beside its state, fixed at the start or accumulated as it goes.
struct RunRecord {
    PackingInfo info;
    std::string packingJson; ///< provenance, geometry and quench (packingRecord, JSON text)
    std::string sceneText;   ///< the scene as run (sceneToToml)
    double x0 = 0.0;         ///< mean unwrapped x of the top boundary at step 0 (σ)
    double k0 = 0.0;         ///< bulk kinetic energy at step 0 (ε)
    double u0 = 0.0;         ///< potential energy at step 0 (ε)
    double seconds = 0.0;    ///< wall clock of the stepping so far (s)
    /// The streamed files as of the checkpoint: their lengths and XXH3-64s (bit for bit).
    std::int64_t seriesBytes = 0, seriesHash = 0, dumpBytes = 0, dumpHash = 0;
    std::string status = "running"; ///< "running", or "complete" for a finished run
    std::string outputs = "{}";     ///< complete: {file: {bytes, xxh3}} of every output (JSON)
    /// The instruction set the engine ran on (Engine::instructionSet); empty in a checkpoint
    /// written before it was recorded.
    std::string instructions;
};

/// A checkpoint's contents but the sampler's (RunSampler::visit adds its means and profiles).
struct RunCheckpoint {
    State state;                           ///< in id order
    std::vector<std::int64_t> memoryOrder; ///< per memory position, the rank by id kept there
    std::vector<double> engine;            ///< Engine::internalState()
    VelocityVerlet::Memory vv;
    std::vector<double> stop; ///< StopCriterion::save()
    RunRecord record;

    /// The checkpoint of these fields, moved into it (this is left empty).
    Checkpoint save() &&;
    /// save()'s inverse: the fields of a checkpoint just saved, moved back out of it (unchecked).
    static RunCheckpoint takeBack(Checkpoint& c);
    /// Every field of `c`, each checked against its count and range, then the state against
    /// what a data file must hold and the packing record. Throws std::invalid_argument naming
    /// the file, line and field.
    static RunCheckpoint load(const Checkpoint& c);
    /// The state in the order the run kept it (memoryOrder applied), leaving `state` empty.
    State takeStateInMemoryOrder(const Checkpoint& c);
};

/// What a run directory holds, from its checkpoint alone.
struct RunStanding {
    Checkpoint checkpoint;
    bool complete = false; ///< finished, every output verified
    long steps = 0;        ///< steps done
};

/// Reads `dir`'s checkpoint.txt and says what the run is. A finished run's outputs (each one of
/// `outputs`) must be the regular files it recorded: their length and XXH3-64 over that length.
/// summary.json is believed only when it refuses (a run that failed), and refused when it
/// contradicts the checkpoint. Throws std::invalid_argument naming a missing or changed file.
RunStanding readRunStanding(const std::string& dir, const std::vector<std::string>& outputs);

/// A finished run's run.outputs: {file: {bytes, xxh3}} of each of `outputs` present in `dir`
/// but checkpoint.txt, the digests in `known` taken as given (the streamed files', which ran as
/// they were written: a dump can be gigabytes), every other file read once.
std::string outputsRecord(const std::string& dir, const std::vector<std::string>& outputs,
                          const std::map<std::string, FileDigest>& known);

/// Refuses vv.steps unless the last row among the first `bytes` of timeseries.csv at `path` is
/// step `lastSample` (0: the header alone): the rows vouched for are those of the steps done.
void checkSeriesEnd(const Checkpoint& c, const std::string& path, std::uint64_t bytes,
                    long lastSample);

/// The length checkpoint field `field` recorded (`bytes`, >= 0 as load() checked) for the
/// streamed file `path`, refused when beyond the file's present length (cut since).
std::uint64_t streamedLength(const Checkpoint& c, const char* field, std::int64_t bytes,
                             const std::string& path);

} // namespace granshear
