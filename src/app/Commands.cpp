#include "app/Commands.hpp"
#include "core/Version.hpp"

#include "check/CheckInput.hpp"
#include "engine/Engine.hpp"
#include "io/AtomicFile.hpp"
#include "io/DataFile.hpp"
#include "io/TextFields.hpp"
#include "observe/Stress.hpp"
#include "protocols/RunPlan.hpp"
#include "protocols/TestState.hpp"
#include "registry/EngineRegistry.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace granshear {

namespace {
nlohmann::json tensor(const Tensor2& w) {
    return {{"xx", w.xx}, {"xy", w.xy}, {"yx", w.yx}, {"yy", w.yy}};
}

} // namespace

Scene sceneFrom(const std::string& path) {
    return path.empty() ? parseScene(defaultSceneText(), "<default scene>") : loadScene(path);
}

std::string checkedSceneText(const Scene& sc) {
    if (sc.packing.from.empty()) planRun(sc, nullptr);
    return sceneToToml(sc);
}

TypeRoles rolesFrom(const std::vector<std::string>& assignments) {
    return assignments.empty() ? TypeRoles::standard() : TypeRoles::fromAssignments(assignments);
}

int runForcesCommand(const ForcesCommand& c) {
    requireUtf8Path("data", c.data); // the JSON records it
    checkOutputPath(c.output, {c.data, c.scene});
    const Scene sc = sceneFrom(c.scene);
    const PackingFile file = loadDataFile(c.data, rolesFrom(c.roles));
    const State& s = file.state;
    auto engine = makeEngine(c.engine, sc.run.engineOptions());
    try {
        engine->prepare(s, sc.interaction);
    } catch (const std::invalid_argument& e) { // the file is the cause: named with it
        throw std::invalid_argument(c.data + ": " + e.what());
    }
    Result r;
    engine->evaluate(s, Request::all(), r);
    // MODEL.md §4's Σ: the virial part always; the kinetic part, about the stress bins' mean
    // velocities, only when the file gives velocities.
    const double volume = s.box.Lx * s.box.Ly;
    const StressBins bins(s.box.Ly, sc.run.binWidth);
    const StressSample m = measureStress(s, r, bins);
    const double sigmaVirial = -r.virialBulk.xy / volume;
    if (!std::isfinite(m.sigma + m.pressure + sigmaVirial + r.potentialEnergy + r.maxPairForce))
        throw std::invalid_argument(c.data + ": the evaluation is not finite (velocities or "
                                             "positions too large for the model)");
    for (std::size_t i = 0; i < s.size(); ++i)
        if (!std::isfinite(r.fx[i] + r.fy[i]))
            throw std::invalid_argument(c.data + ": the force on atom id " +
                                        std::to_string(s.id[i]) + " is not finite");
    nlohmann::json stress = {
        {"sigma_virial", sigmaVirial},
        {"sigma_kinetic",
         file.hasVelocities ? nlohmann::json(m.sigma - sigmaVirial) : nlohmann::json(nullptr)},
        {"sigma", file.hasVelocities ? nlohmann::json(m.sigma) : nlohmann::json(nullptr)},
        {"pressure", file.hasVelocities ? nlohmann::json(m.pressure) : nlohmann::json(nullptr)},
        {"bin_width", sc.run.binWidth}};
    const nlohmann::json j = {
        {"granshear", GRANSHEAR_VERSION},
        {"engine", c.engine},
        {"input", {{"file", c.data}, {"sha256", file.sha256}, {"velocities", file.hasVelocities}}},
        {"units",
         {{"length", "sigma (small diameter)"},
          {"force", "epsilon/sigma"},
          {"energy", "epsilon"},
          {"virial", "epsilon (W_ab = sum over pairs of r_ij,a F_ij,b)"},
          {"stress", "epsilon/sigma^2"}}},
        {"Lx", s.box.Lx},
        {"Ly", s.box.Ly},
        {"walled", !s.box.periodicY},
        {"id", s.id},
        {"fx", r.fx},
        {"fy", r.fy},
        {"contacts", r.contacts},
        {"contact_pairs", r.contactPairs},
        {"potential_energy", r.potentialEnergy},
        {"virial_all", tensor(r.virialAll)},
        {"virial_bulk", tensor(r.virialBulk)},
        {"stress", stress},
        {"max_pair_force", r.maxPairForce},
        {"top_force_x", r.topForceX},
        {"top_force_y", r.topForceY},
        {"bottom_force_x", r.bottomForceX},
        {"bottom_force_y", r.bottomForceY}};
    writeOutput(c.output, j.dump(1) + "\n");
    return 0;
}

CheckOutcome judgedOutcome(const CheckVerdict& v, nlohmann::json inputs) {
    CheckOutcome out;
    out.json = v.json();
    out.json["inputs"] = std::move(inputs);
    out.table = v.table();
    out.junit = v.junit();
    out.exitCode = v.exitCode();
    return out;
}

CheckOutcome badInputOutcome(const std::string& why, const std::string& table) {
    CheckOutcome out;
    out.error = why;
    out.exitCode = 2;
    out.table = table;
    out.json = {{"verdict", "bad_input"}, {"error", why}};
    out.junit = junitForError(why);
    return out;
}

CheckOutcome judgeCheck(const CheckCommand& c) {
    try {
        if (!(c.halfStepDt >= 0.0 && std::isfinite(c.halfStepDt)))
            throw std::invalid_argument("--half-step-dt must be a finite time step > 0");
        const Scene sc = sceneFrom(c.scene);
        CheckInputSpec spec;
        spec.state = c.state;
        spec.forces = c.forces;
        spec.values = c.values;
        spec.valueMap = c.valueMap;
        spec.roles = rolesFrom(c.roles);
        spec.mass = sc.mass;
        spec.halfStepDt = c.halfStepDt;
        spec.needVelocities = sc.interaction.damping > 0.0;
        spec.rolesByY = c.rolesByY;
        const CheckInputs in = loadCheckInputs(spec);
        CheckSettings settings = checkSettings(sc, c.tolerances, c.referenceMaxDisks);
        settings.printed = {c.state, c.forces, c.values, in.kind == "dump"};
        settings.roles = (c.rolesByY ? "by height; " : "") + spec.roles.describe();
        return judgedOutcome(runCheck(in.frames, settings),
                             {{"state", c.state},
                              {"kind", in.kind},
                              {"scene", c.scene.empty() ? "<default scene>" : c.scene},
                              {"forces", c.forces},
                              {"values", c.values},
                              {"half_step_dt", c.halfStepDt},
                              {"roles_by_y", c.rolesByY}});
    } catch (const std::exception& e) {
        return badInputOutcome(e.what(),
                               "verdict: bad input (not judged; the reason is on stderr)\n");
    }
}

int runCheckCommand(const CheckCommand& c) {
    auto refuse = [](const std::string& why) {
        std::fprintf(stderr, "granshear check: %s\n", why.c_str());
        return 2;
    };
    // Outputs first: one that cannot be written is refused before anything is read, and is
    // never written, not even with the error.
    try {
        const std::vector<std::string> inputs{c.state, c.scene, c.forces, c.values};
        for (const auto& [option, path] : {std::pair{"state", c.state},
                                           {"scene", c.scene},
                                           {"--forces", c.forces},
                                           {"--values", c.values}})
            requireUtf8Path(option, path); // the JSON verdict records each
        if (!c.json.empty()) checkOutputPath(c.json, inputs);
        if (!c.junit.empty()) checkOutputPath(c.junit, inputs);
        if (!c.json.empty() && !c.junit.empty() &&
            (c.json == c.junit || (c.json != "-" && sameFile(c.json, c.junit))))
            throw std::invalid_argument("--json and --junit name the same file");
    } catch (const std::exception& e) {
        return refuse(e.what());
    }
    const CheckOutcome out = judgeCheck(c);
    if (!out.error.empty()) refuse(out.error);
    // With the JSON verdict on stdout, the table goes to stderr.
    std::fputs(out.table.c_str(), c.json == "-" ? stderr : stdout);
    try { // the machine-readable outputs say so too when the check could not judge
        if (!c.json.empty()) writeOutput(c.json, out.json.dump(1) + "\n");
        if (!c.junit.empty()) writeOutput(c.junit, out.junit);
    } catch (const std::exception& e) { // a verdict that was not delivered judged nothing
        return refuse(std::string(e.what()) + ": the verdict was not delivered (not judged)");
    }
    return out.exitCode;
}

TestStateOptions testStateOptions(const TestStateCommand& c) {
    return {c.jitter, c.speed, c.seed, c.nearContact};
}

int runTestStateCommand(const TestStateCommand& c) {
    checkOutputPath(c.output, {c.scene});
    const Scene sc = sceneFrom(c.scene);
    const TestState t = discriminatingState(sc, testStateOptions(c));
    const PreparedPacking& p = t.packing;
    std::FILE* info = c.output == "-" ? stderr : stdout; // stdout may be the file
    std::fprintf(info,
                 "test state: %zu disks (%ld bulk), positions jittered within %g small "
                 "diameters, velocities %g r.m.s., %d pairs within 1e-12 of contact\n",
                 p.state.size(), p.nBulk, c.jitter, c.speed, c.nearContact);
    std::fprintf(info, "its per-disk forces catch (largest move over the tolerance):\n");
    for (const ModelPower& m : t.power.power) {
        const bool required =
            std::find(t.mustCatch.begin(), t.mustCatch.end(), m.model) != t.mustCatch.end();
        const auto& w = wrongModel(m.model);
        if (required)
            std::fprintf(info, "  %-18s caught %.3gx\n", w.name, m.best);
        else
            std::fprintf(info, "  %-18s %s\n", w.name,
                         m.caught ? "caught" : ("not by forces alone: " + m.reason).c_str());
    }
    writePacking(c.output, p, "the state", info);
    return 0;
}

void writePacking(const std::string& path, const PreparedPacking& p, const char* what,
                  std::FILE* info) {
    const PackingInfo packing{p.nBulk, p.h, p.phiQuench, p.seed};
    if (path == "-")
        writeOutput(path, formatDataFile(p.state, packing));
    else
        writeDataFile(path, p.state, packing); // in pieces: never all in memory
    std::fprintf(info, "wrote %s\n",
                 path == "-" ? (std::string(what) + " to stdout").c_str() : path.c_str());
}

} // namespace granshear
