#pragma once
/// \file Commands.hpp
/// The `forces` and `check` subcommands: one evaluation of a file, and the gate for other codes.

#include "check/Check.hpp"
#include "io/TypeRoles.hpp"
#include "protocols/Preparation.hpp"
#include "protocols/TestState.hpp"
#include "scene/Scene.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace granshear {

struct ForcesCommand {
    std::string data, scene, output = "forces.json", engine = "cells";
    std::vector<std::string> roles;
};
/// Writes the JSON; throws std::invalid_argument for bad input.
int runForcesCommand(const ForcesCommand& c);

struct CheckCommand {
    std::string state, scene, forces, values;
    std::vector<std::string> valueMap, roles, tolerances;
    double halfStepDt = 0.0;
    bool rolesByY = false;
    long referenceMaxDisks = 5000;
    std::string json, junit;
};
/// What a check judged, for the command and the Python bindings alike.
struct CheckOutcome {
    int exitCode = 2;    ///< 0 agree, 1 disagree, 2 not judged
    std::string table;   ///< the command's stdout
    nlohmann::json json; ///< the verdict (`--json`), inputs included
    std::string junit;   ///< `--junit`
    std::string error;   ///< why the input could not be judged ("" when it was)
};
/// Reads the inputs and judges them; writes nothing, never throws.
CheckOutcome judgeCheck(const CheckCommand& c);
/// The outcome of a verdict, its JSON with the inputs it judged.
CheckOutcome judgedOutcome(const CheckVerdict& v, nlohmann::json inputs);
/// The outcome of input that could not be judged: exit 2, JSON "bad_input", a JUnit error case.
CheckOutcome badInputOutcome(const std::string& why, const std::string& table);

/// Exit status: 0 agree, 1 disagree, 2 the check could not judge (bad input, too few digits,
/// nothing to compare, an output that cannot be written). The verdict goes to stdout as a table,
/// and as JSON / JUnit XML where asked — also for status 2, marked "bad_input" / an error.
int runCheckCommand(const CheckCommand& c);

struct TestStateCommand {
    std::string scene, output = "state.data";
    double jitter = 0.05, speed = 0.01;
    std::uint64_t seed = 1;
    int nearContact = 4;
};
/// The options of protocols/TestState.hpp that `c` asks for.
TestStateOptions testStateOptions(const TestStateCommand& c);
/// `granshear test-state`: the scene's packing made discriminating (protocols/TestState.hpp),
/// written as a data file with velocities; prints what its per-disk forces catch.
int runTestStateCommand(const TestStateCommand& c);

/// A prepared packing (or test state) as a data file at `path` ('-': stdout, then `what` names
/// it in the line written to `info`).
void writePacking(const std::string& path, const PreparedPacking& p, const char* what,
                  std::FILE* info);

/// The scene file at `path`, or the embedded default scene when it is empty.
Scene sceneFrom(const std::string& path);
/// The scene printed with every default filled in (`granshear scene FILE`, and granshear.scenes
/// from Python), after the checks `prepare` applies to the packing it would make (one rule
/// for N0 and every combination of keys); a scene reading its packing from a file is checked
/// key by key here and as a whole by `run`, when the file exists.
std::string checkedSceneText(const Scene& scene);

/// Types → roles from --role assignments (MODEL.md §2b's numbering when none are given).
TypeRoles rolesFrom(const std::vector<std::string>& assignments);

} // namespace granshear
