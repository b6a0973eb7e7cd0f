/// granshear command line. Bad input prints one line naming the file, key and allowed range,
/// exits with status 2 and writes nothing; output that could not be written (standard output
/// included) is an error, never a success.

#include "app/Commands.hpp"
#include "app/Demo.hpp"
#include "core/Interrupt.hpp"
#include "core/Threads.hpp"
#include "core/Version.hpp"
#include "io/AtomicFile.hpp"
#include "io/DataFile.hpp"
#include "io/OutputSchema.hpp"
#include "io/RunDirectory.hpp"
#include "io/TextFields.hpp"
#include "protocols/Preparation.hpp"
#include "protocols/ShearRun.hpp"
#include "registry/EngineRegistry.hpp"
#include "scene/Scene.hpp"
#include "scene/SceneSchema.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>

namespace {

using namespace granshear;

void printPreparation(const PreparedPacking& p, std::FILE* out = stdout) {
    const PackingDiagnostics& d = p.diagnostics;
    std::fprintf(out,
                 "packing: N0 = %ld bulk, N_top = %ld, N_bottom = %ld, L_x = %.6f, L_y = %.6f, "
                 "h = %.3f\n",
                 p.nBulk, p.nTop, p.nBottom, p.state.box.Lx, p.state.box.Ly, p.h);
    std::fprintf(out, "  phi (quench box) = %.6f, phi (bulk) = %.6f\n", p.phiQuench, p.phiBulk);
    if (!p.quench.method.empty())
        std::fprintf(out, "  quench (%s): %s, %ld iterations\n", p.quench.method.c_str(),
                     p.quench.method == "none" ? "skipped (random placement)"
                     : p.quench.converged      ? "converged"
                                               : "NOT converged",
                     p.quench.iterations);
    if (p.quench.iterations > 0)
        std::fprintf(out,
                     "  quench cost: %ld force evaluations (%.2f per iteration), %.2f s (%.3g ms "
                     "per iteration, %.3g ms per evaluation)\n",
                     p.quench.forceEvaluations,
                     static_cast<double>(p.quench.forceEvaluations) /
                         static_cast<double>(p.quench.iterations),
                     p.quench.seconds,
                     1e3 * p.quench.seconds / static_cast<double>(p.quench.iterations),
                     1e3 * p.quench.seconds / static_cast<double>(p.quench.forceEvaluations));
    std::fprintf(out,
                 "  energy %.10e, max force %.3e, pressure %.6e, z (no rattlers) %.4f, rattlers "
                 "%ld%s\n",
                 d.energy, d.maxForce, d.pressure, d.contactNumber, d.rattlers,
                 d.unjammed ? ", UNJAMMED (no load-bearing network)" : "");
}

/// The packing file a run starts from (--from over the scene's `from`), read and checked
/// before any work; none when the scene prepares its packing.
std::optional<PackingFile> packingFile(Scene& sc, const std::string& fromFlag,
                                       const TypeRoles& roles) {
    // Absolute, as a scene's own `from` is made: the path is recorded one way everywhere.
    if (!fromFlag.empty())
        sc.packing.from = std::filesystem::absolute(fromFlag).lexically_normal().string();
    requireUtf8Path("--from", sc.packing.from); // scene.toml and summary.json record it
    if (sc.packing.from.empty()) return std::nullopt;
    PackingFile file = loadDataFile(sc.packing.from, roles);
    if (!sc.packing.fromSha256.empty() && sc.packing.fromSha256 != file.sha256)
        throw SceneError(sc.source + ": [packing] from_sha256 = \"" + sc.packing.fromSha256 +
                         "\" but " + sc.packing.from + " has SHA-256 " + file.sha256);
    return file;
}

/// Every check the inputs allow, before the quench and before any file is written: the plan
/// (geometry, dt bound, steps) and the memory it needs.
RunPlan checkedPlan(const Scene& sc, const std::optional<PackingFile>& file,
                    bool ignoreMemoryLimit) {
    const RunPlan plan = planRun(sc, file ? &file->state : nullptr);
    if (!ignoreMemoryLimit) checkMemory(sc, plan);
    std::printf("%s\n", describePlan(plan).c_str());
    std::fflush(stdout);
    return plan;
}

/// The packing a run starts from; a file's disks are moved into it (never held twice).
PreparedPacking packingFor(const Scene& sc, std::optional<PackingFile>&& file) {
    if (!file) return preparePacking(sc);
    const PackingInfo& info = file->info;
    PreparedPacking p = describePacking(std::move(file->state), info.h);
    State& s = p.state;
    p.phiQuench = info.phi;
    p.seed = info.seed;
    p.from = sc.packing.from;
    p.sha256 = file->sha256;
    auto engine = makeEngine(sc.run.engine, sc.run.engineOptions());
    engine->prepare(s, sc.interaction);
    p.diagnostics = diagnosePacking(*engine, s, sc.interaction.epsilon); // as read: no quench
    return p;
}

/// An integer option read exactly from its text: CLI11 reads a number beyond its type as the
/// type's limit (a seed of 2^64 ran seed 2^64 − 1), so the text itself is held to [lo, hi].
template <class T>
CLI::Validator integerIn(T lo, T hi) {
    const std::string range = "[" + integerText(lo) + ", " + integerText(hi) + "]";
    return CLI::Validator(
        [lo, hi, range](std::string& text) -> std::string {
            T v{};
            const char* end = text.data() + text.size();
            const auto [at, ec] = std::from_chars(text.data(), end, v);
            if (ec == std::errc() && at == end && v >= lo && v <= hi) return {};
            return "must be an integer in " + range + ", got " + text;
        },
        "INT in " + range);
}

constexpr double kNoBound = std::numeric_limits<double>::infinity();

/// A real option held to a range stated the short way: CLI11's own validators print their
/// bounds with std::to_string, DBL_MAX as 309 digits.
CLI::Validator realIn(double lo, double hi, bool loOpen, bool hiOpen) {
    const std::string range = rangeText(lo, hi, loOpen, hiOpen);
    return CLI::Validator(
        [=](std::string& text) -> std::string {
            double v = 0.0;
            const char* begin = text.data() + (text.rfind('+', 0) == 0 ? 1 : 0);
            const char* end = text.data() + text.size();
            const auto [at, ec] = std::from_chars(begin, end, v);
            if (ec != std::errc() || at != end || (begin != text.data() && *begin == '-'))
                return text + " is not a number: allowed " + range; // "+-0.5" too
            const bool inside = (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
            if (std::isfinite(v) && inside) return {};
            return text + " is out of range: allowed " + range;
        },
        "NUMBER " + range);
}

/// The command the arguments name, run; its exit status. `judging` tells whether it was check.
int runCommand(int argc, char** argv, bool& judging) {
    ignoreFileSizeSignal(); // a file-size limit fails the write, reported, in every command
    CLI::App app{"granshear: boundary-driven shear of 2D frictionless granular packings"};
    app.set_version_flag("--version", std::string("granshear ") + GRANSHEAR_VERSION + " (commit " +
                                          gitCommit() + ", results version " +
                                          std::to_string(kResultsVersion) + ")");
    app.require_subcommand(1);
    // A bad argument is one line, as every other bad input (CLI11 adds a second line).
    app.failure_message([](const CLI::App*, const CLI::Error& e) {
        return std::string("granshear: ") + e.what() + " (--help for usage)\n";
    });

    DemoOptions demo;
    auto* demoCmd = app.add_subcommand(
        "demo", "Quench a periodic packing, run it on both engines, compare and time them");
    demoCmd->add_option("--n", demo.n, "number of disks")->check(integerIn(2L, 100000000L));
    demoCmd->add_option("--phi", demo.phi, "packing fraction")
        ->check(realIn(0.01, 2.0, false, false));
    const auto seeds = integerIn<std::uint64_t>(0, std::numeric_limits<std::uint64_t>::max());
    demoCmd->add_option("--seed", demo.seed, "random seed")->check(seeds);
    demoCmd->add_option("--steps", demo.steps, "steps per engine")
        ->check(integerIn(1L, 1000000000L));
    demoCmd->add_option("--dt", demo.dt, "time step")->check(realIn(0.0, kNoBound, true, true));

    bool printDefault = false;
    std::string scenePath;
    auto* sceneCmd = app.add_subcommand("scene", "Print a scene with every default filled in");
    sceneCmd->add_flag("--default", printDefault, "print the embedded default scene");
    bool printSchema = false;
    sceneCmd->add_flag("--schema", printSchema, "print every scene key (unit, range) as JSON");
    sceneCmd->add_option("file", scenePath, "scene file to check and print in full");

    std::string prepareOut = "packing.data";
    auto* prepareCmd =
        app.add_subcommand("prepare", "Prepare the scene's packing into a data file");
    prepareCmd->add_option("scene", scenePath, "scene file (default: the embedded scene)");
    prepareCmd->add_option("-o,--output", prepareOut, "LAMMPS data file to write");

    std::string runDir = "run", fromFile;
    auto* runCmd = app.add_subcommand("run", "Run a scene into a run directory");
    runCmd->add_option("scene", scenePath, "scene file (default: the embedded scene)");
    runCmd->add_option("-o,--output", runDir, "run directory");
    runCmd->add_option("--from", fromFile, "start from this packing (overrides [packing] from)");
    bool allowUnstable = false;
    runCmd->add_flag("--allow-unstable-dt", allowUnstable,
                     "run even when dt exceeds the stability bound (warned)");
    std::string resumeDir;
    runCmd->add_option("--resume", resumeDir,
                       "continue the interrupted run in this directory from its checkpoint "
                       "(alone: the directory's scene.toml gives the scene)");
    bool overwrite = false;
    runCmd->add_flag("--overwrite", overwrite,
                     "replace the granshear run in the output directory (only a directory "
                     "marked as granshear's, and only granshear's files in it)");
    bool ignoreMemoryLimit = false;
    for (CLI::App* c : {runCmd, prepareCmd})
        c->add_flag("--ignore-memory-limit", ignoreMemoryLimit,
                    "go on when the estimated memory exceeds what the machine can give");

    std::vector<std::string> roles;
    const char* roleHelp = "map a role to atom types, e.g. bulk=1,2 (repeat for bottom, top; "
                           "default MODEL.md §2b: bulk=1,2 bottom=3,4 top=5,6)";
    runCmd->add_option("--role", roles, roleHelp);

    ForcesCommand forces;
    auto* forcesCmd = app.add_subcommand(
        "forces", "Evaluate a packing file once: per-disk forces, virials, bulk stress (JSON)");
    forcesCmd->add_option("data", forces.data, "LAMMPS data file")->required();
    forcesCmd->add_option("scene", forces.scene,
                          "scene for the interaction (default: the embedded one)");
    forcesCmd->add_option("-o,--output", forces.output, "JSON file to write ('-': stdout)");
    forcesCmd->add_option("--engine", forces.engine, "engine")
        ->check(CLI::IsMember({"cells", "reference"}));
    forcesCmd->add_option("--role", forces.roles, roleHelp);

    TestStateCommand testState;
    auto* testStateCmd = app.add_subcommand(
        "test-state", "Make a state whose per-disk forces tell granshear's law from every "
                      "force-law wrong model (for gating other codes); write it as a data file");
    testStateCmd->add_option("scene", testState.scene, "scene (default: the embedded one)");
    testStateCmd->add_option("-o,--output", testState.output, "LAMMPS data file to write");
    testStateCmd->add_option("--jitter", testState.jitter,
                             "positions move within this many small diameters (default 0.05)");
    testStateCmd->add_option("--speed", testState.speed,
                             "r.m.s. of each bulk velocity component (default 0.01)");
    testStateCmd->add_option("--seed", testState.seed, "random seed (default 1)")->check(seeds);
    testStateCmd
        ->add_option("--near-contact", testState.nearContact,
                     "touching pairs set within 1e-12 of contact (default 4)")
        ->check(integerIn(0, 1000));

    auto* outputsCmd = app.add_subcommand(
        "outputs", "Print the schema of a run's outputs (every column and summary key, with its "
                   "unit and meaning) as JSON");

    CheckCommand check;
    auto* checkCmd = app.add_subcommand(
        "check", "Check another code's forces, energies, virials and wall forces against "
                 "granshear: exit 0 agree, 1 disagree, 2 not judged (bad input)");
    checkCmd->add_option("state", check.state, "LAMMPS dump (frames) or data file")->required();
    checkCmd->add_option("scene", check.scene, "scene for the model (default: the embedded one)");
    checkCmd->add_option("--forces", check.forces, "CSV id,fx,fy of the other code (data files)");
    checkCmd->add_option("--values", check.values,
                         "table of scalar quantities per frame (CSV, or fix ave/time output)");
    checkCmd->add_option("--value", check.valueMap,
                         "QUANTITY=[-]COLUMN of the values table, e.g. top_force_x=f_2[1]");
    checkCmd->add_option("--role", check.roles, roleHelp);
    checkCmd->add_flag("--roles-by-y", check.rolesByY,
                       "boundary disks take their wall from their height (upper half of the box: "
                       "top): for inputs that give both walls one type");
    checkCmd
        ->add_option("--half-step-dt", check.halfStepDt,
                     "rebuild the half-step velocities v - (dt/2m) f the damping saw "
                     "(velocity-Verlet dumps)")
        ->check(realIn(0.0, kNoBound, true, true));
    checkCmd->add_option("--tol", check.tolerances,
                         "CLASS=FACTOR: tolerance factor of a class (force, energy, virial, "
                         "bulk_virial, wall_force; default 1e-10 of its scale)");
    checkCmd
        ->add_option("--reference-max", check.referenceMaxDisks,
                     "also run the O(N^2) reference engine on frames of at most this many "
                     "disks")
        ->check(integerIn(0L, 1000000000L));
    checkCmd->add_option("--json", check.json, "write the verdict as JSON ('-': stdout)");
    checkCmd->add_option("--junit", check.junit, "write the verdict as JUnit XML");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 2;
    }
    judging = checkCmd->parsed();
    try {
        checkThreadEnvironment();
        if (*demoCmd) return runDemo(demo);
        if (*sceneCmd) {
            if (printSchema) {
                std::fputs(sceneSchemaJson().c_str(), stdout);
                return 0;
            }
            if (printDefault && scenePath.empty()) {
                std::fputs(defaultSceneText(), stdout);
                return 0;
            }
            std::fputs(checkedSceneText(sceneFrom(scenePath)).c_str(), stdout);
            return 0;
        }
        if (*forcesCmd) return runForcesCommand(forces);
        if (*outputsCmd) {
            nlohmann::json j = nlohmann::json::array();
            for (const OutputField& f : outputSchema())
                j.push_back(
                    {{"file", f.file}, {"name", f.name}, {"unit", f.unit}, {"meaning", f.meaning}});
            std::puts(j.dump(1).c_str());
            return 0;
        }
        if (*checkCmd) return runCheckCommand(check);
        catchInterrupts();
        if (*testStateCmd) {
            checkTestStateOptions(testStateOptions(testState)); // before the plan is printed
            const Scene sc = sceneFrom(testState.scene);
            useThreads(sc.run.threads);
            checkedPlan(sc, std::nullopt, false);
            return runTestStateCommand(testState);
        }
        if (*prepareCmd) {
            checkOutputPath(prepareOut, {scenePath});
            const Scene sc = sceneFrom(scenePath);
            useThreads(sc.run.threads);
            checkedPlan(sc, std::nullopt, ignoreMemoryLimit);
            const PreparedPacking p = preparePacking(sc);
            std::FILE* info = prepareOut == "-" ? stderr : stdout; // stdout may be the file
            printPreparation(p, info);
            writePacking(prepareOut, p, "the packing", info);
            return 0;
        }
        if (*runCmd) {
            RunReport r;
            if (runCmd->get_option("--resume")->count() > 0) {
                if (resumeDir.empty())
                    throw std::invalid_argument("run --resume: an empty directory name");
                // A resumed run is what its directory says: nothing given beside it may differ.
                for (const char* o : {"scene", "--output", "--from", "--role", "--overwrite",
                                      "--allow-unstable-dt", "--ignore-memory-limit"})
                    if (runCmd->get_option(o)->count() > 0)
                        throw std::invalid_argument(
                            std::string("run --resume ") + resumeDir + ": " + o +
                            " cannot be given with --resume (the run continues with " + resumeDir +
                            "/scene.toml into " + resumeDir + ")");
                runDir = resumeDir;
                const RunDirectory owner(runDir, RunDirectory::Claim::Resume, runOutputs());
                r = resumeRun(resumeDir);
                if (r.alreadyComplete) {
                    std::printf("%s: already complete (%ld steps); nothing to do, nothing "
                                "written\n",
                                runDir.c_str(), r.steps);
                    return 0;
                }
            } else {
                Scene sc = sceneFrom(scenePath);
                // Preparing a periodic scene needs no run length; running one does (its strain
                // never advances).
                if (sc.shear.mode == ShearSpec::Mode::None && !(sc.run.time > 0.0))
                    throw SceneError(sc.source + ": [run] time is required to run shear mode "
                                                 "\"none\" (a periodic scene: its strain never "
                                                 "advances): allowed a time > 0");
                sc.run.allowUnstableDt = sc.run.allowUnstableDt || allowUnstable;
                useThreads(sc.run.threads);
                std::optional<PackingFile> file = packingFile(sc, fromFile, rolesFrom(roles));
                checkedPlan(sc, file, ignoreMemoryLimit);
                RunDirectory owner(
                    runDir, overwrite ? RunDirectory::Claim::Overwrite : RunDirectory::Claim::New,
                    runOutputs(), {scenePath, sc.packing.from});
                PreparedPacking p = packingFor(sc, std::move(file));
                printPreparation(p);
                owner.clearStaleOutputs();
                r = runScene(sc, std::move(p), runDir);
            }
            char mean[64] = "no samples in the averaging window";
            if (r.sampled) std::snprintf(mean, sizeof mean, "mean Sigma %.6e", r.meanSigma);
            std::printf("%s: %ld steps in %.2f s (%.0f steps/s), %s%s%s; outputs in %s/\n",
                        r.interrupted ? "interrupted" : "done", r.steps, r.seconds,
                        static_cast<double>(r.steps) / r.seconds, mean,
                        r.verdict.empty() ? "" : "; ", r.verdict.c_str(), runDir.c_str());
            if (r.interrupted)
                std::printf("%s%scheckpoint written: continue with granshear run --resume %s\n",
                            r.signal ? signalName(r.signal) : "", r.signal ? ": " : "",
                            runDir.c_str());
            return r.interrupted ? 130 : 0;
        }
    } catch (const Interrupted& i) {
        std::fprintf(stderr, "granshear: interrupted by %s during %s: nothing was written\n",
                     signalName(i.signal), i.phase);
        return 130;
    } catch (const RunFailure& e) {
        std::fprintf(stderr, "granshear: %s\n", e.what());
        return 3;
    } catch (const std::invalid_argument& e) { // SceneError and engine refusals
        std::fprintf(stderr, "granshear: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "granshear: error: %s\n", e.what());
        return 1;
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    bool judging = false;
    const int status = runCommand(argc, argv, judging);
    // What went to standard output is flushed and closed here with its error checked: output
    // lost to a full disk is a failure, 1 as for any file, never 0 (and for check, whose 1 means
    // "disagree", not judged: 2).
    const bool lost = std::fflush(stdout) != 0 || std::ferror(stdout) != 0;
    const int err = errno;
    if (std::fclose(stdout) != 0 || lost) {
        std::fprintf(stderr,
                     "granshear: writing standard output failed (%s): its output is "
                     "incomplete\n",
                     std::strerror(lost ? err : errno));
        if (judging) return 2;
        return status == 0 ? 1 : status;
    }
    return status;
}
