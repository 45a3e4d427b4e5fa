// The `foresight` subcommands that mpc/ provides: int name(argc, argv) with argv[0] the
// subcommand's name, returning the process exit code (0 only on success); each prints --help on
// request. The program's main (apps/main.cpp) lists them in its table.
#pragma once

namespace foresight::cmd {

int controller(int argc, char** argv);  // the controller process (controller_node.cpp)
int nlp(int argc, char** argv);         // the full-horizon NLP process, out of the loop (nlp_node.cpp)

}  // namespace foresight::cmd
