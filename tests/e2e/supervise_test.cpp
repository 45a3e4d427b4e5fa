// Supervision end to end with real processes (issues 10 and 11): a real-time run with the emulated
// robot behind the gateway, whose controller is killed (kill -9) mid-run. The launcher reports the
// death and restarts the controller by its policy, the plant reports the writer's liveliness lost,
// the gateway's watchdog puts the torque to 0 within hold_periods + 1 (6) periods of the last valid
// command and latches within latch_periods (20), the restarted controller rejoins (not taken for a
// second writer) and its commands are refused until the explicit reset.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;
constexpr int kDomain = 91;

fs::path tmpdir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("foresight_supervise_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Replaces every `from` by `to` in file p; returns how many.
int replace_in(const fs::path& p, const std::string& from, const std::string& to) {
  std::string s = slurp(p);
  int n = 0;
  for (size_t at = 0; (at = s.find(from, at)) != std::string::npos; at += to.size(), ++n) s.replace(at, from.size(), to);
  std::ofstream(p, std::ios::binary) << s;
  return n;
}

// Gives the component of `kind` in launch file p the policy RESTART_ON_FAILURE, at most 2 restarts,
// 1 s back-off: in its printed `restart { ... }` block, or as a new one.
bool set_restart(const fs::path& p, const std::string& kind) {
  std::string s = slurp(p);
  const size_t at = s.find("kind: \"" + kind + "\"");
  if (at == std::string::npos) return false;
  const size_t end = s.find("\ncomponent {", at);
  const size_t block = s.find("restart {", at);
  const std::string mine = "restart { policy: RESTART_ON_FAILURE max_restarts: 2 backoff_s: 1 }";
  if (block != std::string::npos && block < end) {
    const size_t close = s.find('}', block);
    s.replace(block, close + 1 - block, mine);
  } else {
    s.insert(at, mine + "\n  ");
  }
  std::ofstream(p, std::ios::binary) << s;
  return true;
}

// Waits (polling every 10 ms, at most timeout_s) until the log holds a match of `re` after offset
// `from`; returns the seconds waited since `t0`, or -1 on timeout. *m gets the match.
double wait_for(const fs::path& log, const std::regex& re, Clock::time_point t0, double timeout_s, std::smatch* m,
                size_t from = 0) {
  static std::string text;  // kept for the match's iterators
  const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < until) {
    text = slurp(log);
    if (text.size() > from && std::regex_search(text.cbegin() + static_cast<long>(from), text.cend(), *m, re))
      return std::chrono::duration<double>(Clock::now() - t0).count();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return -1.0;
}

TEST(Supervise, KilledControllerIsReportedTorqueGoesSafeAndTheRestartedOneResumesOnlyAfterReset) {
  const fs::path d = tmpdir("kill");
  // The run's folder of a real-time gateway run of 0.3 s, written and not run (the configurations of
  // every component, with the real-time settings of `run --realtime`: SCHED_FIFO, CPUs, mlockall).
  std::string out;
  ASSERT_EQ(sh(kBin + " run --plant gateway --realtime --no-record --quiet --configs-only --domain " +
                   std::to_string(kDomain) + " --plant-set 'runtime { duration_s: 0.3 }' --out " + d.string(),
               &out),
            0)
      << out;
  ASSERT_FALSE(fs::exists(d / "measures.json")) << "--configs-only ran the scenario: " << out;
  // 12 s of the thesis scenario, the controller restarted on failure after 1 s, a reset file.
  for (const char* f : {"emulator", "gateway", "planner", "controller", "force", "rls"})
    ASSERT_GT(replace_in(d / (std::string(f) + ".textproto"), "duration_s: 0.3", "duration_s: 12"), 0) << f;
  // The controller takes the RLS's live parameters: what a restarted one must get back.
  ASSERT_EQ(replace_in(d / "controller.textproto", "use_live_estimate: false", "use_live_estimate: true"), 1);
  // (The written file names every field: its empty reset_file is replaced; a second one is refused.)
  ASSERT_EQ(replace_in(d / "gateway.textproto", "reset_file: \"\"", "reset_file: \"" + (d / "reset").string() + "\""), 1);
  ASSERT_TRUE(set_restart(d / "launch.textproto", "controller")) << slurp(d / "launch.textproto");
  const fs::path log = d / "launch.log";
  ASSERT_EQ(sh("cd " + d.string() + " && (" + kBin + " launch launch.textproto > " + log.string() +
               " 2>&1 & echo $! > pid; wait $!; echo $? > rc) > /dev/null 2>&1 &"),
            0);
  for (int i = 0; i < 100 && slurp(d / "pid").empty(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const std::string launcher = std::to_string(std::stoi(slurp(d / "pid")));
  // Whatever happens below, the launch (and with it every component) ends with the test.
  struct Stop {
    std::string pid;
    fs::path rc;
    ~Stop() {
      if (!fs::exists(rc)) ::kill(std::stoi(pid), SIGTERM);
    }
  } stop{launcher, d / "rc"};
  const auto t_start = Clock::now();
  std::smatch m;
  // The loop runs: the launcher's status line says so for the plant; 2 s into it, kill the controller.
  ASSERT_GT(wait_for(log, std::regex("launch: plant: running"), t_start, 40, &m), 0) << slurp(log);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  std::string pid;
  // ("[c]" keeps the shell that runs pgrep, whose command line holds the pattern, from matching.)
  ASSERT_EQ(sh("pgrep -f '[c]ontroller --config ./controller.textproto' -P " + launcher, &pid), 0) << pid;
  pid = std::to_string(std::stoi(pid));
  // A loaded machine's scheduling can leave a 20-period gap and latch the watchdog before the kill:
  // reset it, and kill as soon as torque flows again, so that the latch measured is the kill's.
  const size_t before_reset = slurp(log).size();
  std::ofstream(d / "reset") << "";
  ASSERT_GT(wait_for(log, std::regex("gateway: torque enabled again in period"), Clock::now(), 10, &m, before_reset), 0)
      << slurp(log);
  const size_t before_kill = slurp(log).size();
  const auto t_kill = Clock::now();
  ASSERT_EQ(kill(std::stoi(pid), SIGKILL), 0);

  // The launcher: at once (its own child, from waitpid). README bound: 0.2 s.
  const double launcher_s = wait_for(
      log, std::regex("launch: controller \\(pid " + pid + "\\) ended by signal 9 after [0-9.]+ s; restarting in 1.0 s"),
      t_kill, 10, &m, before_kill);
  // The others: the plant, whose input's writer lost its liveliness. README bound: 1.5 s.
  const double others_s = wait_for(
      log, std::regex("\\[plant\\] plant: 'controller' \\(pid " + pid + " on host [^)]*\\), writer of "
                      "foresight/joint_torque_command, lost its liveliness"),
      t_kill, 10, &m, before_kill);
  std::printf("death -> launcher line %.3f s, death -> plant's report %.3f s\n", launcher_s, others_s);
  EXPECT_GE(launcher_s, 0) << slurp(log);
  EXPECT_LT(launcher_s, 2.0);
  EXPECT_GE(others_s, 0) << slurp(log);
  EXPECT_LT(others_s, 4.0);

  // The gateway: the last valid command held for at most hold_periods (5), torque 0 from at most
  // the 6th period after it, unlatched ...
  ASSERT_GT(wait_for(log, std::regex("gateway: torque 0 from period ([0-9]+): no valid command for ([0-9]+) periods "
                                     "\\(the last in period ([0-9]+), held for ([0-9]+)\\)"),
                     t_kill, 10, &m, before_kill),
            0)
      << slurp(log);
  const long zeroed = std::stol(m[1]), zero_last_valid = std::stol(m[3]), held = std::stol(m[4]);
  // ... and the latch within latch_periods (20) of it: by the period rule, or by the wall-clock rule
  // (watchdog_timeout_s) when the gateway's own loop was not scheduled for whole periods.
  ASSERT_GT(wait_for(log, std::regex("gateway: watchdog latched in period ([0-9]+): no valid command for [0-9.]+ "
                                     "(periods|ms of wall time) \\(the last in period ([0-9]+)\\)"),
                     t_kill, 10, &m, before_kill),
            0)
      << slurp(log);
  const long latched = std::stol(m[1]), last_valid = std::stol(m[3]);
  std::printf("watchdog: last valid command in period %ld, held %ld periods, torque 0 from period %ld (%ld periods), "
              "latched in period %ld (%ld periods)\n",
              last_valid, held, zeroed, zeroed - last_valid, latched, latched - last_valid);
  EXPECT_EQ(zero_last_valid, last_valid);
  EXPECT_LE(zeroed - last_valid, 6) << "hold_periods + 1";
  EXPECT_GE(zeroed - last_valid, 1);
  EXPECT_LE(held, 5);
  EXPECT_LE(latched - last_valid, 20) << "latch_periods";
  EXPECT_GT(latched, zeroed);

  // The restart: a new controller, which rejoins the run with the latest parameters and commands
  // again; the gateway refuses its commands while latched.
  ASSERT_GT(wait_for(log, std::regex("launch: controller started again \\(pid ([0-9]+), restart 1 of 2\\)"), t_kill,
                     10, &m, before_kill),
            0)
      << slurp(log);
  const std::string pid2 = m[1];
  ASSERT_GT(wait_for(log, std::regex("\\[controller\\] controller: joined the run in progress at step ([0-9]+)"), t_kill,
                     10, &m, before_kill),
            0)
      << slurp(log);
  // A restarted real-time component's stream readers take only what is written after they matched
  // (not the writers' history, which once made it join at step 256 and answer thousands of old
  // steps first): it joins at a step after the kill.
  const long joined_step = std::stol(m[1]);
  EXPECT_GT(joined_step, latched) << "the restarted controller joined at a step before the kill";
  ASSERT_GT(wait_for(log, std::regex("\\[controller\\] controller: rejoined with the latest parameter_estimate \\(of step "
                                     "([0-9]+)\\)"),
                     t_kill, 10, &m, before_kill),
            0)
      << slurp(log);
  std::printf("restarted controller joined at step %ld with the parameter estimate of step %s\n", joined_step,
              m[1].str().c_str());
  const double refused_s =
      wait_for(log, std::regex("gateway: valid commands again in period ([0-9]+), refused"), t_kill, 10, &m, before_kill);
  ASSERT_GT(refused_s, 0) << slurp(log);
  const long refused_period = std::stol(m[1]);
  std::printf("restarted controller commands again %.2f s after the kill, in period %ld (refused while latched)\n",
              refused_s, refused_period);
  // A command is new only for a step past the last one applied (the plant driver holds otherwise):
  // the restarted controller answers the run's current steps, not its history.
  EXPECT_GT(refused_period, latched) << "the restarted controller's first new command is for a step after the kill";
  EXPECT_LT(refused_s, 5.0) << "restart back-off 1 s, then start-up";
  EXPECT_EQ(slurp(log).find("writers for robot"), std::string::npos) << "the restart was taken for a second writer";

  // The explicit reset: torque again from the restarted controller's next command.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto t_reset = Clock::now();
  std::ofstream(d / "reset") << "";
  ASSERT_GT(wait_for(log, std::regex("gateway: reset in period ([0-9]+)"), t_reset, 10, &m, before_kill), 0) << slurp(log);
  const long reset_period = std::stol(m[1]);
  ASSERT_GT(wait_for(log, std::regex("gateway: torque enabled again in period ([0-9]+)"), t_reset, 10, &m, before_kill), 0)
      << slurp(log);
  const long enabled_period = std::stol(m[1]);
  std::printf("reset in period %ld, torque enabled in period %ld\n", reset_period, enabled_period);
  EXPECT_GE(enabled_period, reset_period);
  EXPECT_LE(enabled_period - reset_period, 2);
  EXPECT_FALSE(fs::exists(d / "reset")) << "the gateway consumes the reset file";

  // The run ends by itself; every component's last end is clean. A run that ends latched fails (the
  // arm was held at zero torque), and on a loaded machine a scheduling stall of 20 periods can latch
  // the watchdog again in the seconds left: as an operator would, the test resets each such latch,
  // and counts them.
  int operator_resets = 0;
  size_t seen = slurp(log).size();
  for (int i = 0; i < 600 && !fs::exists(d / "rc"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::string now = slurp(log);
    const size_t at = now.find("gateway: watchdog latched in period", seen);
    if (at != std::string::npos) {
      seen = at + 1;
      ++operator_resets;
      std::ofstream(d / "reset") << "";
    }
  }
  std::printf("latches after the test's checks (scheduling stalls), reset as an operator would: %d\n", operator_resets);
  const std::string text = slurp(log);
  EXPECT_EQ(slurp(d / "rc"), "0\n") << text;
  EXPECT_NE(text.find("resets " + std::to_string(2 + operator_resets)), std::string::npos) << text;
  EXPECT_NE(text.find("launch: controller exited with code 0 (CPU"), std::string::npos) << text;
  EXPECT_NE(text.find("after 1 restarts"), std::string::npos) << text;
  EXPECT_NE(text.find("launch: controller: restarting in 1.0 s (restart 1 of 2)"), std::string::npos) << text;
  EXPECT_NE(text.find("(pid " + pid2 + "), restarted 1x"), std::string::npos)
      << "no status line of the restarted controller: " << text;
}

}  // namespace
