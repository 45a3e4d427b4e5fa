// The subcommands estimator/ provides (apps/main.cpp lists every subcommand). Each returns the exit
// code (0 only on success) and prints --help on request; argv[0] is the subcommand's name.
#pragma once

namespace foresight::cmd {

int force(int argc, char** argv);  // the force estimator process (estimator/force_node.cpp)
int rls(int argc, char** argv);    // the RLS parameter estimator process (estimator/rls_node.cpp)

}  // namespace foresight::cmd
