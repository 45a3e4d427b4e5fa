// The subcommands mpc/ provides (apps/main.cpp lists every subcommand). Each returns the exit code
// (0 only on success) and prints --help on request; argv[0] is the subcommand's name.
#pragma once

namespace foresight::cmd {

int controller(int argc, char** argv);  // the controller process (mpc/controller_node.cpp)
int nlp(int argc, char** argv);         // the full-horizon NLP beside the loop (mpc/nlp_node.cpp)

}  // namespace foresight::cmd
