// The subcommands gateway/ provides (apps/main.cpp lists every subcommand). Each returns the exit
// code (0 only on success) and prints --help on request; argv[0] is the subcommand's name.
#pragma once

namespace foresight::cmd {

int gateway(int argc, char** argv);   // the hardware gateway process (gateway/gateway_node.cpp)
int emulator(int argc, char** argv);  // the hardware emulator process (gateway/emulator_node.cpp)

}  // namespace foresight::cmd
