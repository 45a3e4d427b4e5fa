// Lockstep closed-loop steps per second across processes (plant, planner, controller and the run's
// monitor, each its own process over Cyclone DDS on loopback), reported beside the DDS round-trip
// time that Cyclone's own ddsperf measures on the same machine in the same run; and the same with
// N independent arms on one domain (`foresight run --arms N`, each arm plant, planner, force, rls
// and empi controller processes): steps per second in all and per arm, the plant's state -> command
// latency, and the CPU every process spends per arm step, as N grows; both for every component its
// own process and for each arm's components composed (`run --compose`).
#include <benchmark/benchmark.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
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

const char* const kLayouts[] = {"none", "loop", "all"};  // run --compose

// The README's run (empi, the force and RLS estimators, the recorder) in each process layout
// (`run --compose none|loop|all`): steps per second, the CPU of every process per step, beside the
// ddsperf round trip.
void BM_LockstepLayouts(benchmark::State& st) {
  const char* layout = kLayouts[st.range(0)];
  const auto dir = std::filesystem::temp_directory_path() / ("foresight_bench_layout_" + std::string(layout) + "_" + std::to_string(getpid()));
  std::string log;
  for (auto _ : st)
    log = run_capture(std::string(FORESIGHT_BIN) + " run --scenario thesis --controller empi --estimators --quiet --compose " +
                      layout + " --domain 64 --out " + dir.string());
  std::ifstream f(dir / "run_stats.json");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  std::smatch m;
  if (std::regex_search(text, m, std::regex("\"lockstep_steps_per_s\": ([0-9.]+)"))) {
    const double steps_per_s = std::stod(m[1]);
    st.counters["steps_per_s"] = steps_per_s;
    st.counters["x_real_time"] = steps_per_s / 1000.0;
    st.counters["us_per_step"] = 1e6 / steps_per_s;
    std::smatch c;
    if (std::regex_search(log, c, std::regex("sum ([0-9.]+) ms"))) st.counters["cpu_ms_per_step"] = std::stod(c[1]);
  } else {
    st.SkipWithError(("run failed: " + log.substr(log.size() > 2000 ? log.size() - 2000 : 0)).c_str());
  }
  st.SetLabel(std::string("--compose ") + layout);
  if (st.range(0) == 0) st.counters["ddsperf_rtt_p50_us"] = ddsperf_rtt_p50_us(65);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LockstepLayouts)->Arg(0)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond);

// The first number `re` captures in text, NaN if none.
double number(const std::string& text, const std::string& re) {
  std::smatch m;
  return std::regex_search(text, m, std::regex(re)) ? std::stod(m[1]) : std::nan("");
}

// Processes of the run still alive (their command lines name its folder): the run must leave none.
int leftover_processes(const std::filesystem::path& dir) {
  // "[/]" keeps the pattern from matching the shell that runs pgrep.
  const std::string out = run_capture("pgrep -c -f '[/]" + dir.string().substr(1) + "/' || true");
  return std::atoi(out.c_str());
}

void BM_LockstepArms(benchmark::State& st) {
  const int arms = static_cast<int>(st.range(0));
  const char* layout = kLayouts[st.range(1)];
  st.SetLabel(std::string("--compose ") + layout);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("foresight_bench_arms_" + std::to_string(arms) + "_" + std::to_string(getpid()));
  // Short runs: 16 arms are 81 processes on this machine. The rates are taken between the first and
  // the last step the run's monitor saw, so the start (discovery) is not in them.
  const double duration_s = arms <= 4 ? 1.0 : 0.5;
  char set[128];
  std::snprintf(set, sizeof set, "runtime { duration_s: %.1f start_timeout_s: 120 step_timeout_s: 60 }", duration_s);
  std::string log;
  for (auto _ : st) {
    log = run_capture(std::string(FORESIGHT_BIN) + " run --scenario thesis --quiet --no-record --arms " +
                      std::to_string(arms) + " --compose " + layout + " --domain 63 --plant-set '" + set + "' --out " + dir.string());
  }
  std::ifstream f(dir / "run_stats.json");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string stats = ss.str();
  const double total = number(stats, arms == 1 ? "\"lockstep_steps_per_s\": ([0-9.e+]+)" : "\"lockstep_steps_per_s_total\": ([0-9.e+]+)");
  std::ifstream mf(dir / "measures.json");
  std::stringstream ms;
  ms << mf.rdbuf();
  if (!(total > 0) || ms.str().find("\"complete\": true") == std::string::npos) {
    // The log's lines that say what failed (the run's own reason comes last).
    std::string why;
    std::istringstream lines(log);
    for (std::string line; std::getline(lines, line);)
      if (line.find("error") != std::string::npos || line.find("failed") != std::string::npos) why += line + "\n";
    st.SkipWithError(("run failed:\n" + why.substr(why.size() > 3000 ? why.size() - 3000 : 0)).c_str());
  } else {
    // Every arm's latency percentiles: their mean p50, their largest p99.
    double p50_sum = 0, p99_max = 0;
    int n = 0;
    const std::regex p50("\"latency_us_p50\": ([0-9.e+]+)"), p99("\"latency_us_p99\": ([0-9.e+]+)");
    for (std::sregex_iterator it(stats.begin(), stats.end(), p50), end; it != end; ++it, ++n) p50_sum += std::stod((*it)[1]);
    for (std::sregex_iterator it(stats.begin(), stats.end(), p99), end; it != end; ++it) p99_max = std::max(p99_max, std::stod((*it)[1]));
    st.counters["steps_per_s_total"] = total;
    st.counters["steps_per_s_per_arm"] = total / arms;
    st.counters["us_per_step"] = 1e6 / total;
    st.counters["loop_latency_p50_us"] = n > 0 ? p50_sum / n : 0;
    st.counters["loop_latency_p99_us"] = p99_max;
    st.counters["cpu_ms_per_arm_step"] = number(log, "sum ([0-9.]+) ms");
  }
  st.counters["leftover_processes"] = leftover_processes(dir);
  std::filesystem::remove_all(dir);
}
// Arms × layout (0: every component its own process, 2: each arm's loop, planner and rls composed).
BENCHMARK(BM_LockstepArms)
    ->ArgsProduct({{1, 2, 4, 8, 16}, {0, 2}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
