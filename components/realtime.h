// Real-time settings of one process (launch file: LaunchFile.realtime, ComponentLaunch.realtime;
// docs/design.md §1.5): SCHED_FIFO priority, CPU affinity, mlockall. The launcher hands each child
// its settings in one environment variable; the process applies them at start, before its DDS
// participant exists, so that every thread it creates later (Cyclone's receive threads too)
// inherits them. A refusal is printed with the setting and errno, never silent.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config.pb.h"

namespace foresight {

// Environment variable with a process's RealtimeSettings (protobuf text), set by the launcher.
inline constexpr const char* kRealtimeEnv = "FORESIGHT_REALTIME";
// Environment variable naming the JSON file a real-time plant writes its step latencies to.
inline constexpr const char* kLatencyFileEnv = "FORESIGHT_LATENCY_FILE";

// A component's effective settings: its own if it has any, else the launch file's default.
config::RealtimeSettings effective_realtime(const config::LaunchFile& l, const config::ComponentLaunch& c);

// One-line text of settings ("SCHED_FIFO 40, CPUs 1, mlockall" or "normal scheduler, any CPU").
std::string describe(const config::RealtimeSettings& s);

// Applies s to the calling thread (and the threads it creates after): CPU affinity, then mlockall,
// then SCHED_FIFO. Returns one message per setting the system refused, naming it and errno.
std::vector<std::string> apply_realtime(const config::RealtimeSettings& s);

// Applies the settings in $FORESIGHT_REALTIME, if set, and prints on stderr what was applied and
// every refusal, prefixed by `who`. Returns the number of refusals (0 also when unset).
int apply_realtime_from_env(const std::string& who);

// Latency percentiles of a series of samples, µs.
struct LatencyStats {
  uint64_t samples = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
};

// Nearest-rank percentiles (p50, p99; measures.h percentile) and the max of ns samples, in µs.
LatencyStats latency_stats(const std::vector<int64_t>& ns);

// Sensor-to-command latency of a plant in real time: from publishing step k's sensor samples to
// taking step k's command. Preallocated for the run's steps: no allocation in the step.
class StepLatency {
 public:
  // Room for `steps` steps; `who` prefixes the summary line.
  StepLatency(std::string who, uint64_t steps);
  StepLatency(const StepLatency&) = delete;
  StepLatency& operator=(const StepLatency&) = delete;
  // Prints the summary and writes $FORESIGHT_LATENCY_FILE (when set and samples exist).
  ~StepLatency();
  // Step k's sensor samples left at now_ns.
  void sent(uint64_t k, int64_t now_ns);
  // Step k's command was taken at now_ns (the first time only counts).
  void answered(uint64_t k, int64_t now_ns);
  // The answered steps' latencies, ns.
  const std::vector<int64_t>& samples_ns() const { return lat_ns_; }

 private:
  std::string who_;
  uint64_t sent_k_ = UINT64_MAX;
  int64_t sent_ns_ = 0;
  std::vector<int64_t> lat_ns_;
};

// The JSON text of latency stats, as the latency file holds it.
std::string latency_json(const LatencyStats& s);

}  // namespace foresight
