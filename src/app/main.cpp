/// granshear command line. Bad input prints one line naming the file, key and allowed range,
/// exits with status 2 and writes nothing.

#include "app/Demo.hpp"
#include "io/AtomicFile.hpp"
#include "io/DataFile.hpp"
#include "protocols/Preparation.hpp"
#include "protocols/ShearRun.hpp"
#include "scene/Scene.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <exception>
#include <stdexcept>

namespace {

using namespace granshear;

Scene sceneFrom(const std::string& path) {
    return path.empty() ? parseScene(defaultSceneText(), "<default scene>") : loadScene(path);
}

void printPreparation(const PreparedPacking& p) {
    const PackingDiagnostics& d = p.diagnostics;
    std::printf("packing: N0 = %ld bulk, N_top = %ld, N_bottom = %ld, L_x = %.6f, L_y = %.6f, "
                "h = %.3f\n",
                p.nBulk, p.nTop, p.nBottom, p.state.box.Lx, p.state.box.Ly, p.h);
    std::printf("  phi (quench box) = %.6f, phi (bulk) = %.6f\n", p.phiQuench, p.phiBulk);
    if (!p.quench.method.empty())
        std::printf("  quench (%s): %s, %ld iterations\n", p.quench.method.c_str(),
                    p.quench.method == "none" ? "skipped (random placement)"
                    : p.quench.converged      ? "converged"
                                              : "NOT converged",
                    p.quench.iterations);
    std::printf("  energy %.10e, max force %.3e, pressure %.6e, z (no rattlers) %.4f, rattlers "
                "%ld%s\n",
                d.energy, d.maxForce, d.pressure, d.contactNumber, d.rattlers,
                d.unjammed ? ", UNJAMMED (no load-bearing network)" : "");
}

PreparedPacking packingFor(const Scene& sc, const std::string& fromFlag) {
    const std::string from = fromFlag.empty() ? sc.packing.from : fromFlag;
    if (from.empty()) return preparePacking(sc);
    PackingInfo info;
    const State s = readDataFile(from, &info);
    PreparedPacking p = describePacking(s, info.h);
    p.phiQuench = info.phi;
    EngineOptions eo;
    eo.skin = sc.run.skin;
    auto engine = makeEngine(sc.run.engine, eo);
    engine->prepare(s, sc.interaction);
    p.diagnostics = diagnosePacking(*engine, s); // as read: no quench was run
    return p;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"granshear: boundary-driven shear of 2D frictionless granular packings"};
    app.require_subcommand(1);

    DemoOptions demo;
    auto* demoCmd = app.add_subcommand(
        "demo", "Quench a periodic packing, run it on both engines, compare and time them");
    demoCmd->add_option("--n", demo.n, "number of disks")->check(CLI::Range(2, 100000000));
    demoCmd->add_option("--phi", demo.phi, "packing fraction")->check(CLI::Range(0.01, 2.0));
    demoCmd->add_option("--seed", demo.seed, "random seed");
    demoCmd->add_option("--steps", demo.steps, "steps per engine")
        ->check(CLI::Range(1L, 1000000000L));
    demoCmd->add_option("--dt", demo.dt, "time step")->check(CLI::PositiveNumber);

    bool printDefault = false;
    std::string scenePath;
    auto* sceneCmd = app.add_subcommand("scene", "Print a scene with every default filled in");
    sceneCmd->add_flag("--default", printDefault, "print the embedded default scene");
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
                       "continue the interrupted run in this directory from its checkpoint");

    std::string forcesData, forcesOut = "forces.json", forcesEngine = "cells";
    auto* forcesCmd = app.add_subcommand(
        "forces", "Evaluate a packing file once: per-disk forces, virials, bulk stress (JSON)");
    forcesCmd->add_option("data", forcesData, "LAMMPS data file")->required();
    forcesCmd->add_option("scene", scenePath,
                          "scene for the interaction (default: the embedded one)");
    forcesCmd->add_option("-o,--output", forcesOut, "JSON file to write");
    forcesCmd->add_option("--engine", forcesEngine, "engine")
        ->check(CLI::IsMember({"cells", "reference"}));

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 2;
    }
    try {
        if (*demoCmd) return runDemo(demo);
        if (*sceneCmd) {
            if (printDefault && scenePath.empty()) {
                std::fputs(defaultSceneText(), stdout);
                return 0;
            }
            std::fputs(sceneToToml(sceneFrom(scenePath)).c_str(), stdout);
            return 0;
        }
        if (*forcesCmd) {
            const Scene sc = sceneFrom(scenePath);
            const State s = readDataFile(forcesData);
            EngineOptions eo;
            eo.skin = sc.run.skin;
            auto engine = makeEngine(forcesEngine, eo);
            engine->prepare(s, sc.interaction);
            Result r;
            engine->evaluate(s, Request::all(), r);
            auto tensor = [](const Tensor2& w) {
                return nlohmann::json{{"xx", w.xx}, {"xy", w.xy}, {"yx", w.yx}, {"yy", w.yy}};
            };
            const nlohmann::json j = {{"engine", forcesEngine},
                                      {"fx", r.fx},
                                      {"fy", r.fy},
                                      {"potential_energy", r.potentialEnergy},
                                      {"virial_all", tensor(r.virialAll)},
                                      {"virial_bulk", tensor(r.virialBulk)},
                                      {"max_pair_force", r.maxPairForce},
                                      {"top_force_x", r.topForceX},
                                      {"bottom_force_x", r.bottomForceX},
                                      {"Lx", s.box.Lx},
                                      {"Ly", s.box.Ly}};
            writeFileAtomically(forcesOut, j.dump(1) + "\n");
            return 0;
        }
        if (*prepareCmd) {
            const Scene sc = sceneFrom(scenePath);
            const PreparedPacking p = preparePacking(sc);
            printPreparation(p);
            writeDataFile(prepareOut, p.state,
                          PackingInfo{p.nBulk, p.h, p.phiQuench, sc.packing.seed});
            std::printf("wrote %s\n", prepareOut.c_str());
            return 0;
        }
        if (*runCmd) {
            RunReport r;
            if (!resumeDir.empty()) {
                runDir = resumeDir;
                r = resumeRun(resumeDir);
            } else {
                Scene sc = sceneFrom(scenePath);
                sc.run.allowUnstableDt = sc.run.allowUnstableDt || allowUnstable;
                const PreparedPacking p = packingFor(sc, fromFile);
                printPreparation(p);
                r = runScene(sc, p, runDir);
            }
            std::printf("%s: %ld steps in %.2f s (%.0f steps/s), mean Sigma %.6e; outputs in %s/\n",
                        r.interrupted ? "interrupted" : "done", r.steps, r.seconds,
                        r.steps / r.seconds, r.meanSigma, runDir.c_str());
            if (r.interrupted)
                std::printf("checkpoint written: continue with granshear run --resume %s\n",
                            runDir.c_str());
            return r.interrupted ? 130 : 0;
        }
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
