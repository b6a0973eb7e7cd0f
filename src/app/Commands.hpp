#pragma once
/// \file Commands.hpp
/// The `forces` and `check` subcommands: one evaluation of a file, and the gate for other codes.

#include "io/TypeRoles.hpp"
#include "scene/Scene.hpp"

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
/// Exit status: 0 agree, 1 disagree, 2 the check could not judge (bad input, too few digits,
/// nothing to compare, an output that cannot be written). The verdict goes to stdout as a table,
/// and as JSON / JUnit XML where asked — also for status 2, marked "bad_input" / an error.
int runCheckCommand(const CheckCommand& c);

/// The scene file at `path`, or the embedded default scene when it is empty.
Scene sceneFrom(const std::string& path);

/// Types → roles from --role assignments (SPEC §2b's numbering when none are given).
TypeRoles rolesFrom(const std::vector<std::string>& assignments);

} // namespace granshear
