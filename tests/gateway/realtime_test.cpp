// Real-time settings of the launch file (components/realtime.h): checks, what a launch hands each
// child, refusals reported with the setting and errno, and the latency statistics.
#include <gtest/gtest.h>

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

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

TEST(Realtime, StepLatencyCountsOnlyTheAnswerToTheStepSent) {
  StepLatency l("test", 4);
  l.sent(0, 1000);
  l.answered(0, 5000);
  l.answered(0, 9000);  // a second answer to the same step: not counted
  l.sent(1, 10000);
  l.answered(2, 12000);  // an answer to a step not sent yet: not counted
  ASSERT_EQ(l.samples_ns().size(), 1u);
  EXPECT_EQ(l.samples_ns()[0], 4000);
}

}  // namespace
}  // namespace foresight
