// The gateway's watchdog on a real arm's terms, end to end (issue 27): `foresight run --plant
// gateway --realtime` with every component its own process, whose controller is stopped (SIGSTOP)
// mid-run and resumed. A 5 ms stop rides through (the last command held, the run completes, the
// watchdog's counts in measures.json and latency.json); a 200 ms stop gives torque 0 after
// hold_periods + 1 periods, latches in the 20th, and the run fails naming the watchdog and the period.
#include <gtest/gtest.h>

#include <sched.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;

// A real-time gateway run of 4 s in the background, its log, exit code and folder.
struct BackgroundRun {
  fs::path dir;
  std::string pid;
  BackgroundRun(const std::string& name, int domain) {
    dir = fs::temp_directory_path() / ("foresight_ride_through_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string cmd = kBin + " run --plant gateway --realtime --no-record --quiet --domain " + std::to_string(domain) +
                            " --plant-set 'runtime { duration_s: 4 }' --out " + (dir / "out").string();
    sh("(" + cmd + " > " + (dir / "log").string() + " 2>&1 & echo $! > " + (dir / "pid").string() + "; wait $!; echo $? > " +
       (dir / "rc").string() + ") > /dev/null 2>&1 &");
    for (int i = 0; i < 200 && slurp(dir / "pid").empty(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    pid = std::to_string(std::stoi(slurp(dir / "pid")));
  }
  ~BackgroundRun() {
    if (!fs::exists(dir / "rc")) ::kill(std::stoi(pid), SIGTERM);
  }
  std::string log() const { return slurp(dir / "log"); }
  // Waits until the log matches `re` (at most timeout_s); the match in *m.
  bool wait_log(const std::regex& re, double timeout_s, std::smatch* m) const {
    static std::string text;
    const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < until) {
      text = log();
      if (std::regex_search(text, *m, re)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  // Waits for the run to end; its exit code, or -1 on timeout.
  int wait_end(double timeout_s) const {
    const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < until) {
      const std::string rc = slurp(dir / "rc");
      if (!rc.empty()) return std::stoi(rc);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }
  nlohmann::json json(const std::string& file) const { return nlohmann::json::parse(slurp(dir / "out" / file)); }
};

// Stops process `pid` for stop_ms and resumes it, from a SCHED_FIFO thread above the run's (so
// that the stop lasts what it should on a busy host); the stop's measured length, ms.
double stop_for(const std::string& pid, int stop_ms) {
  sched_param hi{};
  hi.sched_priority = 60;
  const bool fifo = sched_setscheduler(0, SCHED_FIFO, &hi) == 0;
  const auto t0 = Clock::now();
  ::kill(std::stoi(pid), SIGSTOP);
  const timespec ts{stop_ms / 1000, (stop_ms % 1000) * 1000000L};
  clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, nullptr);
  ::kill(std::stoi(pid), SIGCONT);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  sched_param normal{};
  if (fifo) sched_setscheduler(0, SCHED_OTHER, &normal);
  std::printf("controller stopped for %.2f ms (%s)\n", ms, fifo ? "SCHED_FIFO 60" : "normal scheduler: not root");
  return ms;
}

// The controller process of the run (a child of `run`), once the gateway's link is armed and the
// loop has run for a second (its watchdog armed after 50 valid commands).
std::string controller_of(const BackgroundRun& run) {
  std::smatch m;
  if (!run.wait_log(std::regex("gateway: link armed in period 0"), 90, &m)) return "";
  std::this_thread::sleep_for(std::chrono::seconds(1));
  std::string pid;
  // ("[c]" keeps the shell that runs pgrep, whose command line holds the pattern, from matching.)
  if (sh("pgrep -f '[c]ontroller --config' -P " + run.pid, &pid) != 0) return "";
  return std::to_string(std::stoi(pid));
}

TEST(RideThrough, AControllerStoppedFor5msIsRiddenThroughAndTheRunCompletes) {
  BackgroundRun run("5ms", 94);
  const std::string controller = controller_of(run);
  ASSERT_FALSE(controller.empty()) << run.log();
  const double stopped_ms = stop_for(controller, 5);
  ASSERT_LT(stopped_ms, 15.0) << "the test's own stop lasted longer than asked: it tests nothing then";
  const int rc = run.wait_end(120);
  const std::string log = run.log();
  ASSERT_EQ(rc, 0) << log;
  const auto m = run.json("measures.json");
  EXPECT_EQ(m.at("complete"), true) << m.dump(2);
  // The stop is in the watchdog's counts: at least 4 periods in a row without a command (a 5 ms
  // stop at 1 kHz), held; none latched.
  const auto lat = run.json("latency.json");
  for (const char* k : {"watchdog_held_periods", "watchdog_zeroed_periods", "watchdog_longest_gap_periods"}) {
    ASSERT_TRUE(m.contains(k)) << k << " not in measures.json: " << m.dump(2);
    ASSERT_TRUE(lat.contains(k)) << k << " not in latency.json: " << lat.dump(2);
    EXPECT_EQ(m.at(k), lat.at(k)) << k;
  }
  std::printf("watchdog: held %lld, zeroed %lld, longest gap %lld periods; deadline misses %lld\n",
              m.at("watchdog_held_periods").get<long long>(), m.at("watchdog_zeroed_periods").get<long long>(),
              m.at("watchdog_longest_gap_periods").get<long long>(), m.value("deadline_misses", -1LL));
  EXPECT_GE(m.at("watchdog_longest_gap_periods").get<long long>(), 4) << m.dump(2);
  EXPECT_GE(m.at("watchdog_held_periods").get<long long>(), 4) << m.dump(2);
  EXPECT_EQ(log.find("watchdog latched"), std::string::npos) << log;
}

TEST(RideThrough, AControllerStoppedFor200msLatchesAndTheRunFailsNamingTheWatchdogAndThePeriod) {
  BackgroundRun run("200ms", 95);
  const std::string controller = controller_of(run);
  ASSERT_FALSE(controller.empty()) << run.log();
  const size_t before_stop = run.log().size();  // a loaded host's own gaps before the stop are not the stop's
  stop_for(controller, 200);
  const int rc = run.wait_end(120);
  const std::string whole = run.log();
  EXPECT_NE(rc, 0) << whole;
  const std::string log = whole.substr(before_stop);
  // Torque 0 from the hold_periods + 1 = 6th period after the last valid command, unlatched ...
  std::smatch z;
  ASSERT_TRUE(std::regex_search(log, z, std::regex("gateway: torque 0 from period ([0-9]+): no valid command for 6 periods "
                                                   "\\(the last in period ([0-9]+), held for 5\\)")))
      << log;
  const long zero_period = std::stol(z[1]), last_valid = std::stol(z[2]);
  EXPECT_EQ(zero_period - last_valid, 6);
  // ... and the latch in the 20th.
  std::smatch l;
  ASSERT_TRUE(std::regex_search(log, l, std::regex("gateway: watchdog latched in period ([0-9]+): no valid command for 20 "
                                                   "periods \\(the last in period ([0-9]+)\\)")))
      << log;
  const long latched = std::stol(l[1]);
  EXPECT_EQ(std::stol(l[2]), last_valid);
  EXPECT_EQ(latched - last_valid, 20);
  std::printf("watchdog: last valid command in period %ld, torque 0 from period %ld, latched in period %ld\n", last_valid,
              zero_period, latched);
  // The run's record says why it failed: the watchdog, and the period it latched in.
  const auto m = run.json("measures.json");
  EXPECT_EQ(m.at("complete"), false) << m.dump(2);
  const std::string reason = m.value("reason", "");
  EXPECT_NE(reason.find("the watchdog latched in period " + std::to_string(latched)), std::string::npos) << reason;
  std::printf("measures.json reason: %s\n", reason.c_str());
}

}  // namespace
