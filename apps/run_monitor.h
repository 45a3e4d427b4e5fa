// `foresight run`, part 2 of 3: the launch and the monitor. Starts a plan's components as processes
// (the launcher's ProcessGroup; several arms one after another) and joins the run as one more
// participant of every arm (a Node serving every robot, docs/design.md §1.5): it takes each arm's
// truth, reference, status, commands and estimates, writes each arm's commands.csv as they come,
// stops the run at a second writer of a single-writer topic, and ends when every arm's run is over
// (run_end, components/framework/run_end.h) or a plant failed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "launcher.h"
#include "run.h"
#include "run_plan.h"
#include "series.h"

namespace foresight {

// What the monitor saw of one arm.
struct ArmSeen {
  uint32_t robot_id = 1;
  RunSeries series;                    // built from its truth (or measured state), reference, status, commands
  uint64_t commands = 0;               // commands written to its commands.csv
  uint64_t truth_seen = 0;             // newest plant step seen
  int64_t first_ns = 0, last_ns = 0;   // when the plant wrote the first and the last step seen (source timestamps)
  bool has_estimate = false;           // its RLS published a ParameterEstimate: the latest one
  double theta[5] = {0, 0, 0, 0, 0};
  double covariance[25] = {};
  uint64_t estimate_updates = 0;
  uint64_t deadline_misses = 0;        // over its components' latest Health
};

// What the monitor saw of the run.
struct RunWatch {
  bool ok = false;                     // every required process exited 0 within the launch's timeout
  std::string conflict;                // a second writer of a single-writer topic stopped the run ("" if none)
  std::string first_failure;           // the first component whose Health said FAILED, and why ("" if none)
  // The first required process that ended on its own with a failure, when and its last error line
  // (ProcessGroup::failure), or the launch's timeout; "" if none.
  std::string process_failure;
  bool process_failed_first = false;   // it came before any Health said FAILED (that one a consequence)
  std::string write_error;             // a file the monitor could not write (commands.csv), and why ("" if none)
  uint64_t deadline_misses = 0;        // every component's, over every arm
  std::vector<ArmSeen> arms;           // robot 1 first
  std::vector<ChildResult> processes;  // how each process ended and the CPU it used
};

// Why a run that did not end well ended: the Health failure of the component that failed (its own
// words), unless a process failed first and the Health failures came after the others were stopped
// (a robot whose port was taken exits before any component said FAILED); "" if neither.
std::string run_failure(const RunWatch& w);

// Runs `plan` (its files already in `dir`): *started is set once its processes are about to start,
// and from then on DIR/measures.json says the run is not complete until the report replaces it.
RunWatch launch_and_watch(const RunPlan& plan, const RunOptions& o, const std::filesystem::path& dir, bool* started);

}  // namespace foresight
