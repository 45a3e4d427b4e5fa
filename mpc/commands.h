// The subcommands mpc/ provides (apps/main.cpp lists every subcommand). Each returns the exit code
// (0 only on success) and prints --help on request; argv[0] is the subcommand's name.
#pragma once

#include <string>

namespace foresight {
struct ComponentParts;  // components/dds/: what a process runs (complete where it is used)
}  // namespace foresight

namespace foresight::cmd {

// The controller process's parts from its configuration, `kind` (non-empty) overriding its law
// (what `foresight group` composes).
ComponentParts make_controller(const std::string& config_path, const std::string& name, const std::string& kind = "");

int controller(int argc, char** argv);  // the controller process (mpc/controller_node.cpp)
int nlp(int argc, char** argv);         // the full-horizon NLP beside the loop (mpc/nlp_node.cpp)

}  // namespace foresight::cmd
