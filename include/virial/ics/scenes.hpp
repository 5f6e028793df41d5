// `virial ics SCENE [options] -o FILE`: initial-condition generators, one per scene,
// each with its own options (`virial ics SCENE --help`).
#pragma once
#include <string>
#include <vector>

namespace virial {

// Runs the `ics` subcommand on the arguments after "ics"; returns the exit code.
int run_ics_command(const std::vector<std::string>& args);

}  // namespace virial
