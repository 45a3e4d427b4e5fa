// Real-time settings of the launch file (components/core/realtime.h): checks, what a launch hands each
// child, refusals reported with the setting and errno, the latency statistics, the period clock
// and the host check.
#include <gtest/gtest.h>

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "config.h"
#include "launch_config.h"
#include "launcher.h"
#include "realtime.h"

namespace foresight {
namespace {

config::LaunchFile launch_of(const std::string& text, std::string* error) {
  config::LaunchFile l = default_launch();
  ConfigSource src("launch.textproto", text);
  merge_text("launch.textproto", text, &l, &src);
  try {
    validate(l, &src);
  } catch (const ConfigError& e) {
    *error = e.what();
  }
  return l;
}

TEST(Realtime, LaunchDefaultAppliesUnlessAComponentHasItsOwn) {
  std::string err;
  const config::LaunchFile l = launch_of(
      "realtime { fifo_priority: 30 mlockall: true }\n"
      "component { kind: \"plant\" }\n"
      "component { kind: \"recorder\" realtime { } }\n"
      "component { kind: \"controller\" realtime { fifo_priority: 20 cpu: [1] } }\n",
      &err);
  ASSERT_EQ(err, "");
  EXPECT_EQ(describe(effective_realtime(l, l.component(0))), "SCHED_FIFO 30, any CPU, mlockall");
  EXPECT_EQ(describe(effective_realtime(l, l.component(1))), "normal scheduler, any CPU");
  EXPECT_EQ(describe(effective_realtime(l, l.component(2))), "SCHED_FIFO 20, CPU 1");
  // What the child gets: its settings in its own environment; none for the normal scheduler.
  EXPECT_EQ(child_for(l, l.component(0), "/").env.at(kRealtimeEnv), "fifo_priority: 30 mlockall: true");
  EXPECT_EQ(child_for(l, l.component(1), "/").env.count(kRealtimeEnv), 0u);
}

TEST(Realtime, PrioritiesAboveTheKernelsAreRefusedWithTheLine) {
  std::string err;
  launch_of("component { kind: \"plant\" }\nrealtime { fifo_priority: 99 }\n", &err);
  EXPECT_NE(err.find("launch.textproto:2"), std::string::npos) << err;
  EXPECT_NE(err.find("realtime.fifo_priority"), std::string::npos) << err;
  err.clear();
  launch_of("component { kind: \"plant\" realtime { cpu: [5000] } }\n", &err);
  EXPECT_NE(err.find("cpu must be in [0, 1023]"), std::string::npos) << err;
}

TEST(Realtime, ARefusalNamesTheSettingAndErrno) {
  config::RealtimeSettings s;
  s.add_cpu(1000);  // no such CPU: sched_setaffinity refuses with EINVAL
  const std::vector<std::string> r = apply_realtime(s);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NE(r[0].find("CPU affinity 1000 refused"), std::string::npos) << r[0];
  EXPECT_NE(r[0].find("errno"), std::string::npos) << r[0];
  EXPECT_TRUE(apply_realtime(config::RealtimeSettings()).empty());  // the defaults change nothing
}

// In a child process (the test's own scheduling stays normal): what is granted is what was asked;
// where the system refuses (not root), the refusal names SCHED_FIFO.
TEST(Realtime, SchedFifoAndAffinityAreAppliedOrRefusedAloud) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    config::RealtimeSettings s;
    s.set_fifo_priority(10);
    s.add_cpu(0);
    const std::vector<std::string> r = apply_realtime(s);
    if (!r.empty()) _exit(r.size() == 1 && r[0].find("SCHED_FIFO priority 10 refused") != std::string::npos ? 0 : 3);
    cpu_set_t set;
    sched_getaffinity(0, sizeof set, &set);
    const bool ok = sched_getscheduler(0) == SCHED_FIFO && CPU_COUNT(&set) == 1 && CPU_ISSET(0, &set);
    _exit(ok ? 0 : 4);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(Realtime, LatencyPercentilesAreNearestRank) {
  std::vector<int64_t> ns;
  for (int i = 1; i <= 1000; ++i) ns.push_back(i * 1000);  // 1 .. 1000 µs
  const LatencyStats s = latency_stats(ns);
  EXPECT_EQ(s.samples, 1000u);
  EXPECT_DOUBLE_EQ(s.p50_us, 500.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 990.0);
  EXPECT_DOUBLE_EQ(s.max_us, 1000.0);
  EXPECT_EQ(latency_stats({}).samples, 0u);
}

TEST(Realtime, StepLatencyCountsTheFirstAnswerOfEachStepSent) {
  StepLatency l("test", 4);
  l.sent(0, 1000);
  l.answered(0, 5000);
  l.answered(0, 9000);  // a second answer to the same step: not counted
  l.sent(1, 10000);
  l.answered(2, 12000);  // an answer to a step not sent yet: not counted
  const std::vector<int64_t> ns = l.samples_ns();
  ASSERT_EQ(ns.size(), 1u);
  EXPECT_EQ(ns[0], 4000);
}

// A late answer is a deadline miss, and its latency is in the stats: a miss is not invisible in
// p99 and max. A step no command ever answered is counted apart; the last step sent is not due.
TEST(Realtime, StepLatencyCountsLateAnswersAtTheirLatencyAndUnansweredSteps) {
  const int64_t period = 1000000;
  StepLatency l("test", 200);
  for (uint64_t k = 0; k < 100; ++k) {
    const int64_t t = static_cast<int64_t>(k) * period;
    l.sent(k, t, t + period);
    if (k == 10) continue;                 // never answered: step 11's command came first
    if (k == 20) l.answered(k, t + 3 * period);  // 3 ms late
    else l.answered(k, t + 200000);
  }
  const LatencyStats s = l.stats();
  EXPECT_EQ(s.samples, 99u);  // 100 sent, step 10 never answered
  EXPECT_EQ(s.late, 1u);
  EXPECT_EQ(s.unanswered, 1u);
  EXPECT_DOUBLE_EQ(s.max_us, 3000.0);
  EXPECT_DOUBLE_EQ(s.p50_us, 200.0);
  const auto m = l.misses(10);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].first, 10u);
  EXPECT_EQ(m[0].second, -1);
  EXPECT_EQ(m[1].first, 20u);
  EXPECT_EQ(m[1].second, 3 * period);
  // The file's text carries them.
  const std::string j = latency_json(s, m);
  EXPECT_NE(j.find("\"latency_late\": 1"), std::string::npos) << j;
  EXPECT_NE(j.find("\"missed_steps\": [[10, -1.0], [20, 3000.0]]"), std::string::npos) << j;
}

// Late is after the step's deadline (the next tick), not a period after its samples left: a
// step sent 0.6 ms into its period and answered 0.5 ms later missed it.
TEST(Realtime, StepLatencyJudgesLatenessByTheDeadline) {
  StepLatency l("test", 10);
  l.sent(0, 600000, 1000000);
  l.answered(0, 1100000);
  l.sent(1, 1000000, 2000000);
  l.answered(1, 1900000);
  const LatencyStats s = l.stats();
  EXPECT_EQ(s.late, 1u);
  EXPECT_DOUBLE_EQ(s.max_us, 900.0);
}

// A step that starts within its period keeps it; one that starts whole periods late starts in the
// current period, and the periods passed are counted (they are deadline misses, not catch-up steps).
TEST(Realtime, PeriodClockSkipsThePeriodsAStalledLoopMissedAndCountsThem) {
  const int64_t p = 1000000;
  PeriodClock c(0, p);
  EXPECT_EQ(c.catch_up(999999), 0u);  // late within the period: same period
  EXPECT_EQ(c.deadline_ns(), p);
  c.next();
  EXPECT_EQ(c.start_ns(), p);
  EXPECT_EQ(c.catch_up(p + 3500000), 3u);  // 3.5 periods late: periods 1, 2, 3 passed
  EXPECT_EQ(c.start_ns(), 4 * p);
  EXPECT_EQ(c.deadline_ns(), 5 * p);
  EXPECT_EQ(c.catch_up(4 * p + 10), 0u);
}

// The host check reads DAMON's sysfs tree: a kdamond that is on gets a note naming how to turn it
// off; one that is off, or no DAMON at all, none.
// The bare-thread calibration wakes once per period for its duration and measures each wakeup's
// lateness (how many are late is the host's business, not the test's).
TEST(Realtime, TheBareThreadCalibrationCountsEveryPeriodAndTheLateOnes) {
  const WakeupCalibration c = calibrate_wakeups(1000000, 0.2, 0);  // 1 ms, 0.2 s, normal scheduler
  EXPECT_EQ(c.periods, 200u);
  EXPECT_LE(c.late_full_period, c.periods);
  EXPECT_GE(c.max_us, c.p99_us);
  EXPECT_GE(c.p99_us, 0.0);
  EXPECT_TRUE(c.refused.empty()) << c.refused;
  EXPECT_EQ(calibrate_wakeups(1000000, 0.0, 0).periods, 0u);  // none asked for, none made
}

TEST(Realtime, HostNotesNameARunningKdamond) {
  const std::string root = std::string(::testing::TempDir()) + "/sys_damon";
  const std::string k = root + "/kernel/mm/damon/admin/kdamonds";
  std::filesystem::create_directories(k + "/0/contexts/0");
  std::filesystem::create_directories(k + "/1/contexts/0");
  std::ofstream(k + "/nr_kdamonds") << "2\n";
  std::ofstream(k + "/0/state") << "off\n";
  std::ofstream(k + "/1/state") << "on\n";
  std::ofstream(k + "/1/contexts/0/operations") << "paddr\n";
  const auto notes = realtime_host_notes(root);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("kdamond 1 is on (paddr"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find(k + "/1/state"), std::string::npos) << notes[0];
  EXPECT_TRUE(realtime_host_notes(root + "/none").empty());
}

TEST(Realtime, StepLatencyDoesNotCountTheLastStepSentAsUnanswered) {
  StepLatency l("test", 10);
  l.sent(0, 0, 1000000);
  l.answered(0, 100);
  l.sent(1, 1000000, 2000000);  // the run ends here
  EXPECT_EQ(l.stats().unanswered, 0u);
  EXPECT_TRUE(l.misses(10).empty());
}

}  // namespace
}  // namespace foresight
