#include "realtime.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <thread>

#include <google/protobuf/text_format.h>

#include "measures.h"

namespace foresight {

bool restarted_by_launcher() {
  const char* r = std::getenv(kRestartEnv);
  return r && *r && std::string(r) != "0";
}

config::RealtimeSettings effective_realtime(const config::LaunchFile& l, const config::ComponentLaunch& c) {
  return c.has_realtime() ? c.realtime() : l.realtime();
}

std::string describe(const config::RealtimeSettings& s) {
  std::string d = s.fifo_priority() > 0 ? "SCHED_FIFO " + std::to_string(s.fifo_priority()) : "normal scheduler";
  if (s.cpu_size() == 0) {
    d += ", any CPU";
  } else {
    d += ", CPU";
    for (int i = 0; i < s.cpu_size(); ++i) d += (i ? "," : " ") + std::to_string(s.cpu(i));
  }
  if (s.mlockall()) d += ", mlockall";
  return d;
}

WakeupCalibration calibrate_wakeups(int64_t period_ns, double duration_s, uint32_t fifo_priority) {
  WakeupCalibration c;
  const uint64_t n = period_ns > 0 && duration_s > 0 ? static_cast<uint64_t>(duration_s * 1e9 / static_cast<double>(period_ns)) : 0;
  if (n == 0) return c;
  std::vector<int64_t> late_ns(n);  // allocated before the thread runs
  std::thread t([&] {
    if (fifo_priority > 0) {
      sched_param sp{};
      sp.sched_priority = static_cast<int>(fifo_priority);
      if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); rc != 0)
        c.refused = "SCHED_FIFO " + std::to_string(fifo_priority) + " refused: " + std::strerror(rc);
      if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) c.refused += (c.refused.empty() ? "" : "; ") + std::string("mlockall refused: ") + std::strerror(errno);
    }
    auto now_ns = [] {
      timespec ts{};
      clock_gettime(CLOCK_MONOTONIC, &ts);
      return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
    };
    int64_t next_ns = now_ns();
    for (uint64_t i = 0; i < n; ++i) {
      next_ns += period_ns;
      const timespec next{static_cast<time_t>(next_ns / 1000000000LL), static_cast<long>(next_ns % 1000000000LL)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      late_ns[i] = now_ns() - next_ns;
    }
    if (fifo_priority > 0) munlockall();
  });
  t.join();
  c.periods = n;
  for (int64_t l : late_ns) c.late_full_period += l >= period_ns ? 1 : 0;
  const LatencyStats st = latency_stats(late_ns);
  c.p99_us = st.p99_us;
  c.max_us = st.max_us;
  return c;
}

std::vector<std::string> apply_realtime(const config::RealtimeSettings& s) {
  std::vector<std::string> refused;
  auto why = [](const std::string& what) { return what + " refused: " + std::strerror(errno) + " (errno " + std::to_string(errno) + ")"; };
  if (s.cpu_size() > 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (uint32_t c : s.cpu()) {
      if (c >= CPU_SETSIZE) {
        refused.push_back("CPU affinity refused: CPU " + std::to_string(c) + " is beyond CPU_SETSIZE");
        continue;
      }
      CPU_SET(c, &set);
    }
    if (CPU_COUNT(&set) > 0 && sched_setaffinity(0, sizeof set, &set) != 0) {
      std::string cpus;
      for (uint32_t c : s.cpu()) cpus += (cpus.empty() ? "" : ",") + std::to_string(c);
      refused.push_back(why("CPU affinity " + cpus));
    }
  }
  if (s.mlockall() && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) refused.push_back(why("mlockall"));
  if (s.fifo_priority() > 0) {
    sched_param sp{};
    sp.sched_priority = static_cast<int>(s.fifo_priority());
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
      refused.push_back(why("SCHED_FIFO priority " + std::to_string(s.fifo_priority())));
  }
  return refused;
}

int apply_realtime_from_env(const std::string& who) {
  const char* text = std::getenv(kRealtimeEnv);
  if (!text || !*text) return 0;
  config::RealtimeSettings s;
  if (!google::protobuf::TextFormat::ParseFromString(text, &s)) {
    std::fprintf(stderr, "%s: real-time settings refused: $%s is not RealtimeSettings text: '%s'\n", who.c_str(),
                 kRealtimeEnv, text);
    return 1;
  }
  const std::vector<std::string> refused = apply_realtime(s);
  for (const auto& r : refused)
    std::fprintf(stderr, "%s: %s; going on without it\n", who.c_str(), r.c_str());
  std::fprintf(stderr, "%s: real-time settings %s%s\n", who.c_str(), describe(s).c_str(),
               refused.empty() ? "" : " (partly refused, see above)");
  return static_cast<int>(refused.size());
}

std::vector<std::string> realtime_host_notes(const std::string& sysfs_root) {
  std::vector<std::string> notes;
  const std::string dir = sysfs_root + "/kernel/mm/damon/admin/kdamonds";
  std::ifstream nf(dir + "/nr_kdamonds");
  int n = 0;
  if (!(nf >> n)) return notes;
  for (int i = 0; i < n; ++i) {
    const std::string k = dir + "/" + std::to_string(i);
    std::string state;
    std::ifstream(k + "/state") >> state;
    if (state != "on") continue;
    std::string ops;
    std::ifstream(k + "/contexts/0/operations") >> ops;
    notes.push_back("DAMON kdamond " + std::to_string(i) + " is on (" + (ops.empty() ? "?" : ops) +
                    " monitoring): its scans stall real-time processes for up to a few hundred us every sample "
                    "interval; a real-time host turns it off (echo off > " + k + "/state)");
  }
  return notes;
}

LatencyStats latency_stats(const std::vector<int64_t>& ns) {
  LatencyStats s;
  s.samples = ns.size();
  if (ns.empty()) return s;
  std::vector<double> us(ns.size());
  for (size_t i = 0; i < ns.size(); ++i) us[i] = static_cast<double>(ns[i]) * 1e-3;
  s.p50_us = percentile(us, 50);
  s.p99_us = percentile(us, 99);
  s.max_us = *std::max_element(us.begin(), us.end());
  return s;
}

std::string latency_json(const LatencyStats& s, const std::vector<std::pair<uint64_t, int64_t>>& misses,
                         int64_t start_monotonic_ns) {
  char b[384];
  std::snprintf(b, sizeof b,
                "{\n  \"latency_samples\": %llu,\n  \"latency_us_p50\": %.1f,\n  \"latency_us_p99\": %.1f,\n"
                "  \"latency_us_max\": %.1f,\n  \"latency_late\": %llu,\n  \"latency_unanswered\": %llu",
                static_cast<unsigned long long>(s.samples), s.p50_us, s.p99_us, s.max_us,
                static_cast<unsigned long long>(s.late), static_cast<unsigned long long>(s.unanswered));
  std::string j = b;
  if (s.watchdog_held >= 0)
    j += ",\n  \"watchdog_held_periods\": " + std::to_string(s.watchdog_held) + ",\n  \"watchdog_zeroed_periods\": " +
         std::to_string(s.watchdog_zeroed) + ",\n  \"watchdog_longest_gap_periods\": " + std::to_string(s.watchdog_longest_gap);
  if (!misses.empty()) {
    j += ",\n  \"missed_steps\": [";
    for (size_t i = 0; i < misses.size(); ++i) {
      std::snprintf(b, sizeof b, "%s[%llu, %.1f]", i ? ", " : "", static_cast<unsigned long long>(misses[i].first),
                    misses[i].second < 0 ? -1.0 : static_cast<double>(misses[i].second) * 1e-3);
      j += b;
    }
    j += "]";
  }
  if (start_monotonic_ns >= 0) j += ",\n  \"start_monotonic_ns\": " + std::to_string(start_monotonic_ns);
  return j + "\n}\n";
}

uint64_t PeriodClock::catch_up(int64_t now_ns) {
  const int64_t behind_ns = now_ns - start_ns_;
  if (behind_ns < period_ns_) return 0;
  const int64_t n = behind_ns / period_ns_;
  start_ns_ += n * period_ns_;
  return static_cast<uint64_t>(n);
}

StepLatency::StepLatency(std::string who, uint64_t steps)
    : who_(std::move(who)), sent_ns_(steps + 1, -1), due_ns_(steps + 1, INT64_MAX), answer_ns_(steps + 1, -1) {}

StepLatency::~StepLatency() {
  if (sent_count_ == 0) return;
  const LatencyStats s = stats();
  std::fprintf(stderr,
               "%s: sensor -> command latency over %llu answered steps: p50 %.1f us, p99 %.1f us, max %.1f us; "
               "%llu answered late, %llu never\n",
               who_.c_str(), static_cast<unsigned long long>(s.samples), s.p50_us, s.p99_us, s.max_us,
               static_cast<unsigned long long>(s.late), static_cast<unsigned long long>(s.unanswered));
  const char* path = std::getenv(kLatencyFileEnv);
  if (!path || !*path) return;
  std::ofstream f(path);
  // The first step's time on CLOCK_MONOTONIC: a step's misses can be found in a system trace
  // (perf record -k CLOCK_MONOTONIC) at start + k periods.
  f << latency_json(s, misses(1000), sent_ns_[0] >= 0 ? sent_ns_[0] : 0);
  if (!f) std::fprintf(stderr, "%s: %s cannot be written\n", who_.c_str(), path);
}

void StepLatency::sent(uint64_t k, int64_t now_ns, int64_t deadline_ns) {
  if (k >= sent_ns_.size() || sent_ns_[k] >= 0) return;
  sent_ns_[k] = now_ns;
  due_ns_[k] = deadline_ns;
  last_sent_ = k;
  ++sent_count_;
}

void StepLatency::answered(uint64_t k, int64_t now_ns) {
  if (k >= sent_ns_.size() || sent_ns_[k] < 0 || answer_ns_[k] >= 0) return;
  answer_ns_[k] = now_ns;
}

std::vector<int64_t> StepLatency::samples_ns() const {
  std::vector<int64_t> ns;
  for (size_t k = 0; k < sent_ns_.size(); ++k)
    if (sent_ns_[k] >= 0 && answer_ns_[k] >= 0) ns.push_back(answer_ns_[k] - sent_ns_[k]);
  return ns;
}

LatencyStats StepLatency::stats() const {
  LatencyStats s = latency_stats(samples_ns());
  for (const auto& [k, ns] : misses(SIZE_MAX)) (ns < 0 ? s.unanswered : s.late) += 1;
  return s;
}

std::vector<std::pair<uint64_t, int64_t>> StepLatency::misses(size_t max) const {
  std::vector<std::pair<uint64_t, int64_t>> m;
  for (size_t k = 0; k < sent_ns_.size() && m.size() < max; ++k) {
    // The last step sent ends the run (or was cut by a stop): nothing is due to answer it.
    if (sent_ns_[k] < 0 || (k == last_sent_ && answer_ns_[k] < 0)) continue;
    if (answer_ns_[k] < 0) m.emplace_back(k, -1);
    else if (answer_ns_[k] > due_ns_[k]) m.emplace_back(k, answer_ns_[k] - sent_ns_[k]);
  }
  return m;
}

}  // namespace foresight
