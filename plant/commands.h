// The subcommands plant/ provides (apps/main.cpp lists every subcommand). Each returns the exit code
// (0 only on success) and prints --help on request; argv[0] is the subcommand's name.
#pragma once

namespace foresight::cmd {

int plant(int argc, char** argv);  // the sim plant process (plant/plant_node.cpp)
int sim(int argc, char** argv);    // open-loop plant simulation from a torque CSV (plant/sim_cli.cpp)

}  // namespace foresight::cmd
