// The subcommands planner/ provides (apps/main.cpp lists every subcommand). Each returns the exit
// code (0 only on success) and prints --help on request; argv[0] is the subcommand's name.
#pragma once

namespace foresight::cmd {

int planner(int argc, char** argv);  // the reference trajectory process (planner/planner_node.cpp)

}  // namespace foresight::cmd
