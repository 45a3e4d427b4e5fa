// The `foresight` subcommands that planner/ provides: int name(argc, argv) with argv[0] the
// subcommand's name, returning the process exit code (0 only on success); each prints --help on
// request. The program's main (apps/main.cpp) lists them in its table.
#pragma once

namespace foresight::cmd {

int planner(int argc, char** argv);  // the reference trajectory process (planner_node.cpp)

}  // namespace foresight::cmd
