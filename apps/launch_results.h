// `foresight launch` of a run folder: the result files a launch writes anew (the recording, and
// from it each arm's measures.json, series.csv and commands.csv, as `foresight run` writes them),
// and the check that an earlier run's results are not left beside new ones.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "config.pb.h"

namespace foresight {

// The files of an earlier run that launching `here` (the part of launch file `whole` this host
// runs) would write anew, those that exist: none without a recorder in `here`; with one, its output,
// and in the launch folder and each arm's (its plant's or gateway's configuration folder)
// measures.json, series.csv, commands.csv, run_stats.json and latency.json.
std::vector<std::filesystem::path> earlier_results(const config::LaunchFile& here, const config::LaunchFile& whole,
                                                   const std::filesystem::path& launch_dir);

// After a launch whose part `here` has a recorder: from its recording, for every arm of `whole`, each arm's measures.json, series.csv and
// commands.csv in the arm's configuration folder, a run of several arms' measures.json in the launch
// folder, and run_stats.json (steps, wall time); `ok` and `reason` are the launch's outcome. Does
// nothing (returns false) when the launch has no recorder or its recording was not written.
bool write_launch_results(const config::LaunchFile& here, const config::LaunchFile& whole,
                          const std::filesystem::path& launch_dir, bool ok,
                          const std::string& reason, double wall_s);

}  // namespace foresight
