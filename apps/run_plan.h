// `foresight run`, part 1 of 3: the plan. Pure: the options, the scenario and the run's DDS settings
// in; the launch file and every configuration file of the run out. Nothing is read, written or
// started here (the monitor, apps/run_monitor.h, runs the plan; apps/run_report.h writes the results).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "config.pb.h"
#include "run.h"

namespace foresight {

// Everything a run starts, as files in its folder.
struct RunPlan {
  config::Scenario scenario;           // checked against the plant's arm
  config::PlantConfig plant;           // arm 1's plant (robot 1): the run's runtime, arm and wait list
  config::DdsConfig dds;               // every component's and the monitor's
  config::LaunchFile launch;           // launch.textproto
  // Every file of the run folder but measures.json and the results: path relative to the folder, text.
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<std::string> arm_dirs;   // each arm's folder relative to the run's: "" for one arm, "armR/"
  double duration_s = 0.0;             // the run's length (a --plant-set may change the scenario's)
  uint64_t steps = 0;                  // control periods: the plant's last step
  bool record = false;                 // the recorder runs
  bool with_rls = false;               // the RLS estimator runs (the monitor waits for its final estimate)
  bool truth = true;                   // the plant publishes PlantTruth (the sim; not the gateway)
};

// Refuses options that cannot make a run (arms out of range, security with several arms, an unknown
// --plant), before anything is read; throws std::invalid_argument saying which.
void check_run_options(const RunOptions& o);

// The plan of a run of scenario `sc` (already checked against the default arm) with `o`'s options on
// `dds` (its domain and security folder as the run resolved them): the plant of the scenario made
// "true" by the offsets under test (plant_config_for), the planner, controller, estimators, NLP,
// recorder and, for --plant gateway, the emulated robot behind the gateway, per arm; the real-time
// settings of run --realtime (component_kinds.h realtime_plan). `out_dir` only names files in the
// recorder's arguments. Throws ConfigError for a bad --plant-set / --controller-set (with its place),
// std::invalid_argument when the run does not fit on one host.
RunPlan plan_run(const RunOptions& o, const config::Scenario& sc, const config::DdsConfig& dds);

}  // namespace foresight
