// The subcommands estimator/ provides (apps/main.cpp lists every subcommand). Each returns the exit
// code (0 only on success) and prints --help on request; argv[0] is the subcommand's name.
#pragma once

#include <string>

namespace foresight {
struct ComponentParts;  // components/dds/: what a process runs (complete where it is used)
}  // namespace foresight

namespace foresight::cmd {

// The force estimator's and RLS estimator's process parts from their configurations (what
// `foresight group` composes).
ComponentParts make_force(const std::string& config_path, const std::string& name);
ComponentParts make_rls(const std::string& config_path, const std::string& name);

int force(int argc, char** argv);  // the force estimator process (estimator/force_node.cpp)
int rls(int argc, char** argv);    // the RLS parameter estimator process (estimator/rls_node.cpp)

}  // namespace foresight::cmd
