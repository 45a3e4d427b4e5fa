// The subcommands apps/ itself provides (the libraries export theirs in <folder>/commands.h; only
// apps/main.cpp lists them all). int name(argc, argv) with argv[0] the subcommand's name; each
// returns the process exit code (0 only on success) and prints --help on request.
#pragma once

#include <string>

namespace foresight::cmd {

// True if `foresight NAME` exists (apps/main.cpp's table).
bool has(const std::string& name);

int config(int argc, char** argv);      // print default configurations, check files (apps/config_cmd.cpp)
int launch(int argc, char** argv);      // start the components of a launch file (apps/launch_cmd.cpp)
int run(int argc, char** argv);         // run a scenario in lockstep and measure it (apps/run_cmd.cpp)
int compare(int argc, char** argv);     // every controller on a scenario, tabulated (apps/compare_cmd.cpp)
int identify(int argc, char** argv);    // identification experiment, in-process (apps/identify/identify_cmd.cpp)
int optimality(int argc, char** argv);  // the optimality gap of a recorded run's controller (apps/optimality_cmd.cpp)
int security(int argc, char** argv);    // DDS Security files for a domain (apps/security_cmd.cpp)
int group(int argc, char** argv);       // several components composed in one process (apps/group_cmd.cpp)
// Recordings: recording/commands.h.

}  // namespace foresight::cmd
