// The subcommands gateway/ provides (apps/main.cpp lists every subcommand). Each returns the exit
// code (0 only on success) and prints --help on request; argv[0] is the subcommand's name.
#pragma once

#include <string>
#include <vector>

namespace foresight {
struct PlantParts;  // components/dds/: what a process runs (complete where it is used)
}  // namespace foresight

namespace foresight::cmd {

// The gateway process's parts from its configuration (what `foresight group` composes); `after`
// adds the watchdog's counts to the latency file and prints the link's summary.
PlantParts make_gateway(const std::string& config_path, const std::string& name, const std::vector<std::string>& extra_wait);

int gateway(int argc, char** argv);   // the hardware gateway process (gateway/gateway_node.cpp)
int emulator(int argc, char** argv);  // the hardware emulator process (gateway/emulator_node.cpp)

}  // namespace foresight::cmd
