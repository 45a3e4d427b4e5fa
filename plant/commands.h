// The `foresight` subcommands that plant/ provides: int name(argc, argv) with argv[0] the
// subcommand's name, returning the process exit code (0 only on success); each prints --help on
// request. The program's main (apps/main.cpp) lists them in its table.
#pragma once

namespace foresight::cmd {

int plant(int argc, char** argv);  // the sim plant process (plant_node.cpp)
int sim(int argc, char** argv);    // open-loop plant simulation from a torque CSV (sim_cli.cpp)

}  // namespace foresight::cmd
