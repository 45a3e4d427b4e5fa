// Running a scenario end to end: generate every component's configuration into an output folder,
// launch each component as its own process in lockstep, watch the run, and measure it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config.pb.h"
#include "measures.h"
#include "realtime.h"

namespace foresight {

// Most arms `foresight run --arms` runs on one domain (robot ids 1..N).
inline constexpr uint32_t kMaxArms = 32;
// Most DDS participants (processes) of one domain on one host: Cyclone's MaxAutoParticipantIndex + 1
// in cyclone_xml(), each index a pair of ports below the next domain's.
inline constexpr int kMaxParticipantsPerHost = 120;
// Most components `foresight launch` takes from one launch file (launch_config.h validate).
inline constexpr int kLaunchComponentsMax = 64;

// What to run.
struct RunOptions {
  std::string scenario = "thesis";     // built-in name or a Scenario textproto path
  std::string controller = "empi";
  std::string out_dir = "runs/thesis";
  uint32_t domain_id = 0;              // DDS domain (tests running in parallel use distinct ones)
  bool auto_domain = false;            // ignore domain_id: take a free domain (one lock file per id)
  std::string plant_overrides;         // PlantConfig text merged over the generated one
  std::string controller_overrides;    // ControllerConfig text merged over the generated one
  std::string planner_overrides;       // PlannerConfig text merged over the generated one
  bool with_rls = false;               // run the RLS estimator process too
  std::string rls_overrides;           // RlsConfig text merged over the default
  double wall_offset_m = 0.0;          // true wall this far beyond where the controller believes it
  double stiffness_scale = 1.0;        // true contact stiffness = scale × the scenario's
  bool record = true;                  // record every topic to out_dir/run.mcap (when available)
  bool with_estimators = true;         // run the force and RLS estimators (controllers read the filtered force)
  bool progress = true;                // progress bar on stderr
  bool realtime = false;               // steady-clock real time instead of lockstep
  bool realtime_settings = true;       // with realtime: SCHED_FIFO, CPUs and mlockall per component (component_kinds.h realtime_plan)
  double calibrate_s = 2.0;            // with realtime: a bare SCHED_FIFO thread woken every period this long first, s (0: none)
  bool with_nlp = false;               // run the full-horizon NLP beside the loop (foresight nlp)
  bool configs_only = false;           // write the run folder (configurations, launch.textproto) and start nothing
  // Processes: "none" (every component its own), "loop" (plant or gateway, force and controller in
  // one process per arm), "all" (the planner and rls in it too); the recorder, nlp and emulator
  // always their own.
  std::string compose = "none";
  std::string plant_kind = "plant";    // plant: the sim plant; gateway: the emulator behind the gateway
  std::string security_dir;            // DDS Security on with this `foresight security init` folder; empty: off
  uint32_t arms = 1;                   // independent arms on the domain, robot ids 1..arms, each its own processes
};

// How one arm of a run went (every run has at least one).
struct ArmResult {
  uint32_t robot_id = 1;
  bool ok = false;                     // its plant ran every step (lockstep) and the run succeeded
  Measures measures{};
  RunSeries series;
  uint64_t commands = 0;               // its commands seen
  uint64_t tail_lost = 0;              // steps after the series' last row up to the plant's last (tail_lost)
  double steps_per_s = 0.0;            // its lockstep steps per wall second
  bool has_estimate = false;           // its RLS published a ParameterEstimate
  double theta[5] = {0, 0, 0, 0, 0};
  double covariance[25] = {};
  uint64_t estimate_updates = 0;
  LatencyStats latency;                // real time: its plant's sensor samples out -> command in
  LatencyStats lockstep_latency;       // lockstep: the same, for run_stats.json only
};

// How it went.
struct RunResult {
  bool ok = false;
  std::string error;
  uint32_t domain_id = 0;              // the DDS domain the run used
  Measures measures{};
  RunSeries series;
  uint64_t commands = 0;               // commands seen
  double steps_per_s = 0.0;            // lockstep steps per wall second across the processes
  bool has_estimate = false;           // a ParameterEstimate arrived (with_rls)
  double theta[5] = {0, 0, 0, 0, 0};   // the latest one
  double covariance[25] = {};          // its covariance, row-major
  uint64_t estimate_updates = 0;
  LatencyStats latency;                // real time: the plant's sensor samples out -> command in
  // The fields above are the first arm's (robot 1); with several arms, every arm's:
  std::vector<ArmResult> arms;
  double steps_per_s_total = 0.0;      // steps of every arm per wall second
  WakeupCalibration calibration;       // real time: what a bare thread got from the host just before (periods 0: none)
  uint64_t series_deadline_misses = 0; // every component's deadline misses, summed over the arms
};

// Runs the scenario; writes out_dir/{launch.textproto, *.textproto, measures.json, commands.csv,
// series.csv, run_stats.json}; with several arms, each arm's configurations, commands.csv, series.csv
// and measures.json in out_dir/armR/, and every arm's measures in out_dir/measures.json ("arms"). Never throws for a failed run: ok=false with error, and a
// measures.json that started is marked "complete": false with the reason.
RunResult run_scenario(const RunOptions& o);

}  // namespace foresight
