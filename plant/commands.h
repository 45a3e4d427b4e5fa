// The subcommands plant/ provides (apps/main.cpp lists every subcommand). Each returns the exit code
// (0 only on success) and prints --help on request; argv[0] is the subcommand's name.
#pragma once

#include <string>
#include <vector>

namespace foresight {
struct PlantParts;  // components/dds/: what a process runs (complete where it is used)
}  // namespace foresight

namespace foresight::cmd {

// The sim plant process's parts from its configuration (what `foresight group` composes).
PlantParts make_plant(const std::string& config_path, const std::string& name, const std::vector<std::string>& extra_wait);

int plant(int argc, char** argv);  // the sim plant process (plant/plant_node.cpp)
int sim(int argc, char** argv);    // open-loop plant simulation from a torque CSV (plant/sim_cli.cpp)

}  // namespace foresight::cmd
