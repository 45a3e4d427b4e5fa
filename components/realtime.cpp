#include "realtime.h"

#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include <google/protobuf/text_format.h>

#include "measures.h"

namespace foresight {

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

std::string latency_json(const LatencyStats& s) {
  char b[256];
  std::snprintf(b, sizeof b,
                "{\n  \"latency_samples\": %llu,\n  \"latency_us_p50\": %.1f,\n  \"latency_us_p99\": %.1f,\n"
                "  \"latency_us_max\": %.1f\n}\n",
                static_cast<unsigned long long>(s.samples), s.p50_us, s.p99_us, s.max_us);
  return b;
}

StepLatency::StepLatency(std::string who, uint64_t steps) : who_(std::move(who)) { lat_ns_.reserve(steps + 1); }

StepLatency::~StepLatency() {
  if (lat_ns_.empty()) return;
  const LatencyStats s = latency_stats(lat_ns_);
  std::fprintf(stderr, "%s: sensor -> command latency over %llu steps: p50 %.1f us, p99 %.1f us, max %.1f us\n",
               who_.c_str(), static_cast<unsigned long long>(s.samples), s.p50_us, s.p99_us, s.max_us);
  const char* path = std::getenv(kLatencyFileEnv);
  if (!path || !*path) return;
  std::ofstream f(path);
  f << latency_json(s);
  if (!f) std::fprintf(stderr, "%s: %s cannot be written\n", who_.c_str(), path);
}

void StepLatency::sent(uint64_t k, int64_t now_ns) {
  sent_k_ = k;
  sent_ns_ = now_ns;
}

void StepLatency::answered(uint64_t k, int64_t now_ns) {
  if (k != sent_k_ || lat_ns_.size() == lat_ns_.capacity()) return;
  lat_ns_.push_back(now_ns - sent_ns_);
  sent_k_ = UINT64_MAX;
}

}  // namespace foresight
