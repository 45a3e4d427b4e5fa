// The `foresight` subcommands that recording/ provides: int name(argc, argv) with argv[0] the
// subcommand's name, returning the process exit code (0 only on success); each prints --help on
// request. The program's main (apps/main.cpp) lists them in its table.
#pragma once

namespace foresight::cmd {

int recorder(int argc, char** argv);    // the recorder process: every topic to an MCAP file (recorder_node.cpp)
int info(int argc, char** argv);        // what a recording holds, and what a damaged one lost (info_cmd.cpp)
int recover(int argc, char** argv);     // rewrite a truncated or damaged recording as an indexed one (recover_cmd.cpp)
int measure(int argc, char** argv);     // the run's measures from a recording (measure_cmd.cpp)
int export_csv(int argc, char** argv);  // `export`: one CSV per topic (export_cmd.cpp)
int replay(int argc, char** argv);      // publish a recording, paced or in lockstep (replay_cmd.cpp)
int plot(int argc, char** argv);        // gnuplot figures of a recording (plot_cmd.cpp)
int view(int argc, char** argv);        // HTML page animating a recording (view_cmd.cpp)

}  // namespace foresight::cmd
