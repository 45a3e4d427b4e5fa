// `foresight run`, part 3 of 3: the report. From what the monitor saw (apps/run_monitor.h), the
// run's result and its files: each arm's series.csv and measures.json (docs/design.md §6),
// run_stats.json, the run's measures.json (every arm's, with several), and on stderr the CPU every
// process spent per step.
#pragma once

#include <filesystem>
#include <string>

#include "measures.h"
#include "realtime.h"
#include "run.h"
#include "run_monitor.h"
#include "run_plan.h"

namespace foresight {

// Writes one file of a run folder; throws std::runtime_error naming the file and why (a full disk
// too: the write is checked when the file is closed).
void write_run_file(const std::filesystem::path& p, const std::string& text);

// The result of `plan`'s run as `w` saw it; writes its files into `dir`.
RunResult report_run(const RunPlan& plan, const RunOptions& o, const std::filesystem::path& dir, RunWatch w);

// measures.json of one arm: whether the run is complete and, if not, why; a real-time run's latency.
std::string measures_file(const Measures& m, bool complete, const std::string& reason, const LatencyStats& lat = {});

// measures.json of a run of several arms: whether the run is complete, the run-level sums, and each
// arm's measures (as a one-arm run's measures.json has them) with its robot id.
std::string arms_measures_file(const RunResult& r, bool complete, const std::string& reason);

}  // namespace foresight
