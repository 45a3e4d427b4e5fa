// The `foresight` subcommands that estimator/ provides: int name(argc, argv) with argv[0] the
// subcommand's name, returning the process exit code (0 only on success); each prints --help on
// request. The program's main (apps/main.cpp) lists them in its table.
#pragma once

namespace foresight::cmd {

int force(int argc, char** argv);  // the force estimator process (force_node.cpp)
int rls(int argc, char** argv);    // the RLS parameter estimator process (rls_node.cpp)

}  // namespace foresight::cmd
