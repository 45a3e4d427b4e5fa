// Every `foresight` subcommand: int name(argc, argv) with argv[0] the subcommand's name.
// Each returns the process exit code (0 only on success) and prints --help on request.
#pragma once

#include <string>

namespace foresight::cmd {

// True if `foresight NAME` exists (apps/main.cpp's table).
bool has(const std::string& name);

int plant(int argc, char** argv);       // sim plant process (plant/plant_node.cpp)
int planner(int argc, char** argv);     // reference trajectory process (planner/planner_node.cpp)
int controller(int argc, char** argv);  // controller process (mpc/controller_node.cpp)
int nlp(int argc, char** argv);         // full-horizon NLP process, out of the loop (mpc/nlp_node.cpp)
int sim(int argc, char** argv);         // open-loop plant simulation from a torque CSV (plant/sim_cli.cpp)
int config(int argc, char** argv);      // print default configurations, check files (apps/config_cmd.cpp)
int launch(int argc, char** argv);      // start the components of a launch file (apps/launch_cmd.cpp)
int run(int argc, char** argv);         // run a scenario in lockstep and measure it (apps/run_cmd.cpp)
int compare(int argc, char** argv);     // every controller on a scenario, tabulated (apps/compare_cmd.cpp)
int force(int argc, char** argv);       // force estimator process (estimator/force_node.cpp)
int rls(int argc, char** argv);         // RLS parameter estimator process (estimator/rls_node.cpp)
int identify(int argc, char** argv);    // identification experiment, in-process (estimator/identify_cmd.cpp)
// Recordings: recording/commands.h.

}  // namespace foresight::cmd
