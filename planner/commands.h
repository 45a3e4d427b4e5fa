// The subcommands planner/ provides (apps/main.cpp lists every subcommand). Each returns the exit
// code (0 only on success) and prints --help on request; argv[0] is the subcommand's name.
#pragma once

#include <string>

namespace foresight {
struct ComponentParts;  // components/dds/: what a process runs (complete where it is used)
}  // namespace foresight

namespace foresight::cmd {

// The planner process's parts from its configuration (what `foresight group` composes).
ComponentParts make_planner(const std::string& config_path, const std::string& name);

int planner(int argc, char** argv);  // the reference trajectory process (planner/planner_node.cpp)

}  // namespace foresight::cmd
