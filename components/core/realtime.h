// Real-time settings of one process (launch file: LaunchFile.realtime, ComponentLaunch.realtime;
// docs/design.md §1.5): SCHED_FIFO priority, CPU affinity, mlockall. The launcher hands each child
// its settings in one environment variable; the process applies them at start, before its DDS
// participant exists, so that every thread it creates later (Cyclone's receive threads too)
// inherits them. A refusal is printed with the setting and errno, never silent.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "config.pb.h"

namespace foresight {

// Environment variable with a process's RealtimeSettings (protobuf text), set by the launcher.
inline constexpr const char* kRealtimeEnv = "FORESIGHT_REALTIME";
// Environment variable naming the JSON file a real-time plant writes its step latencies to.
inline constexpr const char* kLatencyFileEnv = "FORESIGHT_LATENCY_FILE";
// Environment variable the launcher sets in a component it started again: the restart's number.
inline constexpr const char* kRestartEnv = "FORESIGHT_RESTART";

// Whether this process is a launcher's restart of a component that ended ($FORESIGHT_RESTART set).
bool restarted_by_launcher();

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

// What of this host is known to stall real-time processes, one note each (empty: nothing found).
// Read only: DAMON's kdamond threads (a paddr monitor with a reclaim scheme scans every page's
// accessed bit every sample interval, and its bursts coincided with 4 in 10 deadline misses here).
// `sysfs_root` is /sys (a test passes its own tree).
std::vector<std::string> realtime_host_notes(const std::string& sysfs_root = "/sys");

// What the host gives a bare real-time thread: one SCHED_FIFO thread (memory locked) woken every
// period on the steady clock for a while, as cyclictest does; the floor a real-time run is judged
// against.
struct WakeupCalibration {
  uint64_t periods = 0;           // wakeups
  uint64_t late_full_period = 0;  // woken a full period or more after its time (a deadline the bare thread missed)
  double p99_us = 0, max_us = 0;  // wakeup latency
  std::string refused;            // a real-time setting the system refused ("" if none)
};

// Runs that thread at `fifo_priority` (0: the normal scheduler) for duration_s, waking every
// period_ns; blocks until it is done.
WakeupCalibration calibrate_wakeups(int64_t period_ns, double duration_s, uint32_t fifo_priority);

// Latency percentiles of a series of samples, µs, and how the steps were answered.
struct LatencyStats {
  uint64_t samples = 0;     // steps answered (in time or late)
  double p50_us = 0, p99_us = 0, max_us = 0;
  uint64_t late = 0;        // answered after their deadline (a deadline miss, counted in the stats)
  uint64_t unanswered = 0;  // sent, but no command of theirs ever came (superseded or lost)
  // A gateway's watchdog (gateway/PROTOCOL.md), periods: held, zeroed, longest gap; -1: no gateway.
  int64_t watchdog_held = -1, watchdog_zeroed = -1, watchdog_longest_gap = -1;
};

// Nearest-rank percentiles (p50, p99; measures.h percentile) and the max of ns samples, in µs.
LatencyStats latency_stats(const std::vector<int64_t>& ns);

// Sensor-to-command latency of a plant in real time: from publishing step k's sensor samples to
// the first command of step k, in time or after its deadline. Preallocated for the run's steps: no
// allocation in the step. A late answer counts at its real latency, so a miss shows in p99 and max.
class StepLatency {
 public:
  // Room for steps 0..steps; `who` prefixes the summary line.
  StepLatency(std::string who, uint64_t steps);
  StepLatency(const StepLatency&) = delete;
  StepLatency& operator=(const StepLatency&) = delete;
  // Prints the summary and writes $FORESIGHT_LATENCY_FILE (when set and steps were sent).
  ~StepLatency();
  // Step k's sensor samples left at now_ns; its command is due by deadline_ns (steady clock, ns).
  void sent(uint64_t k, int64_t now_ns, int64_t deadline_ns = INT64_MAX);
  // A command of step k was taken at now_ns (the first time only counts; steps not sent are ignored).
  void answered(uint64_t k, int64_t now_ns);
  // Every answered step's latency, ns, in step order (allocates: for the end of a run).
  std::vector<int64_t> samples_ns() const;
  // The stats of the steps sent so far (allocates: for the end of a run).
  LatencyStats stats() const;
  // Up to `max` steps whose answer came after their deadline, or never: (step, latency ns; -1 never).
  std::vector<std::pair<uint64_t, int64_t>> misses(size_t max) const;

 private:
  std::string who_;
  std::vector<int64_t> sent_ns_;    // per step, -1 until sent
  std::vector<int64_t> due_ns_;     // per step, its deadline
  std::vector<int64_t> answer_ns_;  // per step, -1 until answered
  uint64_t sent_count_ = 0;
  uint64_t last_sent_ = 0;
};

// The period clock of a real-time loop: the current period's start and end, steady-clock ns. A
// step that starts a whole period or more after its tick starts in the current period instead: the
// periods passed are skipped (and counted), not run as a burst of catch-up steps no one could answer.
class PeriodClock {
 public:
  // The first period starts at start_ns.
  PeriodClock(int64_t start_ns, int64_t period_ns) : start_ns_(start_ns), period_ns_(period_ns) {}
  // At a step's start: moves to the period now_ns is in when whole periods have passed; returns how many.
  uint64_t catch_up(int64_t now_ns);
  // The current period's start.
  int64_t start_ns() const { return start_ns_; }
  // The current period's end: the deadline of its step's command.
  int64_t deadline_ns() const { return start_ns_ + period_ns_; }
  // To the next period.
  void next() { start_ns_ += period_ns_; }

 private:
  int64_t start_ns_;
  int64_t period_ns_;
};

// The JSON text of latency stats, as the latency file holds it; `misses` (step, latency ns or -1)
// are listed after the stats, then `start_monotonic_ns` (the first step's CLOCK_MONOTONIC time, ns)
// when it is not negative.
std::string latency_json(const LatencyStats& s, const std::vector<std::pair<uint64_t, int64_t>>& misses = {},
                         int64_t start_monotonic_ns = -1);

}  // namespace foresight
