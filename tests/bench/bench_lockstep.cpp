// Lockstep closed-loop steps per second across processes (plant, planner, controller and the run's
// monitor, each its own process over Cyclone DDS on loopback), reported beside the DDS round-trip
// time that Cyclone's own ddsperf measures on the same machine in the same run.
#include <benchmark/benchmark.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "cyclone.h"

namespace {

std::string run_capture(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return "";
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

// Median round trip of ddsperf ping/pong (µs) over the same loopback configuration; NaN if absent.
double ddsperf_rtt_p50_us(int domain) {
  foresight::config::DdsConfig d;
  const std::string env = "CYCLONEDDS_URI='" + foresight::cyclone_xml(d) + "' ";
  const std::string dom = " -i " + std::to_string(domain);
  std::system((env + "timeout 6 ddsperf" + dom + " -D 5 pong >/dev/null 2>&1 &").c_str());
  usleep(300000);
  const std::string out = run_capture(env + "timeout 6 ddsperf" + dom + " -D 3 ping");
  const std::regex re("50% ([0-9.]+)us");
  double last = std::nan("");
  for (std::sregex_iterator it(out.begin(), out.end(), re), end; it != end; ++it) last = std::stod((*it)[1]);
  return last;
}

void BM_LockstepAcrossProcesses(benchmark::State& st) {
  const auto dir = std::filesystem::temp_directory_path() / ("foresight_bench_lockstep_" + std::to_string(getpid()));
  double steps_per_s = 0;
  for (auto _ : st) {
    const std::string out = run_capture(std::string(FORESIGHT_BIN) +
                                        " run --scenario thesis --controller stiffness --quiet --no-record"
                                        " --domain 61 --out " + dir.string());
    std::ifstream f(dir / "run_stats.json");
    std::stringstream ss;
    ss << f.rdbuf();
    std::smatch m;
    const std::string text = ss.str();
    if (std::regex_search(text, m, std::regex("\"lockstep_steps_per_s\": ([0-9.]+)"))) steps_per_s = std::stod(m[1]);
    else st.SkipWithError(("run failed: " + out).c_str());
  }
  st.counters["steps_per_s"] = steps_per_s;
  st.counters["us_per_step"] = steps_per_s > 0 ? 1e6 / steps_per_s : 0;
  st.counters["ddsperf_rtt_p50_us"] = ddsperf_rtt_p50_us(62);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LockstepAcrossProcesses)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
