// The launcher's restart policy (components/launcher/launcher.h): back-off, when a process is started again,
// the launch's end with RESTART_ALWAYS components, the status lines as plain lines on change, and
// the launch file's checks of the policy. The children are small shell commands.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <google/protobuf/text_format.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "config.h"
#include "fixtures/shell.h"
#include "launch_config.h"
#include "launcher.h"

namespace {

namespace fs = std::filesystem;
namespace config = foresight::config;
using foresight::ChildSpec;
using foresight::ProcessGroup;

config::RestartSettings policy(config::RestartPolicy p, uint32_t max, double backoff_s, double max_backoff_s = 0) {
  config::RestartSettings r;
  r.set_policy(p);
  r.set_max_restarts(max);
  r.set_backoff_s(backoff_s);
  r.set_max_backoff_s(max_backoff_s);
  return r;
}

ChildSpec shell(const std::string& name, const std::string& script, const config::RestartSettings& r) {
  ChildSpec s;
  s.name = name;
  s.argv = {"/bin/sh", "-c", script};
  s.restart = r;
  return s;
}

// Runs the group to its end with stderr into a file; returns what it printed.
std::string run_group(ProcessGroup& g, bool* ok) {
  const fs::path p = fs::temp_directory_path() / ("foresight_restart_" + std::to_string(getpid()) + ".log");
  std::fflush(stderr);
  const int saved = dup(STDERR_FILENO);
  const int fd = open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(fd, STDERR_FILENO);
  close(fd);
  *ok = g.wait_all(60.0);
  std::fflush(stderr);
  dup2(saved, STDERR_FILENO);
  close(saved);
  const std::string text = foresight::fixtures::slurp(p);
  fs::remove(p);
  return text;
}

TEST(RestartPolicy, BackOffDoublesUpToItsMaximumAndTheLimitCounts) {
  const auto r = policy(config::RESTART_ON_FAILURE, 5, 0.5, 3.0);
  EXPECT_DOUBLE_EQ(foresight::restart_delay_s(r, 1), 0.5);
  EXPECT_DOUBLE_EQ(foresight::restart_delay_s(r, 2), 1.0);
  EXPECT_DOUBLE_EQ(foresight::restart_delay_s(r, 3), 2.0);
  EXPECT_DOUBLE_EQ(foresight::restart_delay_s(r, 4), 3.0);
  EXPECT_DOUBLE_EQ(foresight::restart_delay_s(config::RestartSettings(), 1), 1.0);  // defaults: 1 s
  EXPECT_EQ(foresight::restart_limit(config::RestartSettings()), 0u);             // never
  EXPECT_EQ(foresight::restart_limit(policy(config::RESTART_ALWAYS, 0, 0)), 3u);   // 0: 3
  EXPECT_TRUE(foresight::restart_wanted(r, 1, 0, 0));
  EXPECT_TRUE(foresight::restart_wanted(r, -1, 9, 4));   // killed
  EXPECT_FALSE(foresight::restart_wanted(r, 0, 0, 0));   // a clean end is not a failure
  EXPECT_FALSE(foresight::restart_wanted(r, 1, 0, 5));   // used up
  EXPECT_TRUE(foresight::restart_wanted(policy(config::RESTART_ALWAYS, 2, 0), 0, 0, 1));
  EXPECT_FALSE(foresight::restart_wanted(config::RestartSettings(), 1, 0, 0));
}

TEST(RestartPolicy, AFailingChildIsStartedAgainUntilItsRestartsAreUsedAndThenFailsTheLaunch) {
  ProcessGroup g({});
  g.show_status(true);  // stderr is a file here: plain lines on change
  g.start(shell("flaky", "echo try; exit 3", policy(config::RESTART_ON_FAILURE, 2, 0.1)));
  bool ok = true;
  const std::string log = run_group(g, &ok);
  EXPECT_FALSE(ok) << log;
  ASSERT_EQ(g.results().size(), 1u);
  EXPECT_EQ(g.results()[0].exit_code, 3);
  EXPECT_EQ(g.results()[0].restarts, 2u);
  int tries = 0;
  for (size_t at = 0; (at = log.find("[flaky] try", at)) != std::string::npos; ++at) ++tries;
  EXPECT_EQ(tries, 3) << log;
  EXPECT_NE(log.find("exited with code 3 after"), std::string::npos) << log;
  EXPECT_NE(log.find("restarting in 0.1 s (restart 1 of 2)"), std::string::npos) << log;
  EXPECT_NE(log.find("restarting in 0.2 s (restart 2 of 2)"), std::string::npos) << log;  // doubled
  EXPECT_NE(log.find("launch: flaky: failed: exited rc 3"), std::string::npos) << log;
  EXPECT_NE(log.find("no restart left"), std::string::npos) << log;
}

TEST(RestartPolicy, AChildThatRecoversEndsTheLaunchCleanly) {
  const fs::path flag = fs::temp_directory_path() / ("foresight_restart_flag_" + std::to_string(getpid()));
  fs::remove(flag);
  ProcessGroup g({});
  // Fails the first time, succeeds the second.
  g.start(shell("once", "if [ -e " + flag.string() + " ]; then exit 0; fi; touch " + flag.string() + "; exit 1",
                policy(config::RESTART_ON_FAILURE, 3, 0.05)));
  bool ok = false;
  const std::string log = run_group(g, &ok);
  fs::remove(flag);
  EXPECT_TRUE(ok) << log;
  ASSERT_EQ(g.results().size(), 1u);
  EXPECT_EQ(g.results()[0].exit_code, 0);
  EXPECT_EQ(g.results()[0].restarts, 1u);
}

TEST(RestartPolicy, NeverRestartsAndAlwaysChildrenStopWhenTheOthersHaveEnded) {
  ProcessGroup g({});
  g.show_status(true);
  g.start(shell("main", "sleep 1.5", config::RestartSettings()));
  // Ends at once and cleanly, again and again, until "main" is over; then it is stopped.
  g.start(shell("helper", "exit 0", policy(config::RESTART_ALWAYS, 1000, 0.05, 0.05)));
  bool ok = false;
  const std::string log = run_group(g, &ok);
  EXPECT_TRUE(ok) << log;
  ASSERT_EQ(g.results().size(), 2u);
  uint32_t helper_restarts = 0;
  for (const auto& r : g.results())
    if (r.name == "helper") helper_restarts = r.restarts;
  EXPECT_GE(helper_restarts, 2u) << log;
  EXPECT_LT(helper_restarts, 1000u) << log;
  EXPECT_NE(log.find("every other component has ended; stopping those restarted always"), std::string::npos) << log;
  EXPECT_NE(log.find("launch: main: exited rc 0"), std::string::npos) << log;
}

TEST(RestartPolicy, TheLaunchFileRefusesBadRestartSettingsNamingTheComponent) {
  auto refusal = [](const std::string& text) -> std::string {
    config::LaunchFile l = foresight::default_launch();
    EXPECT_TRUE(google::protobuf::TextFormat::MergeFromString(text, &l)) << text;
    try {
      foresight::validate(l, nullptr);
    } catch (const foresight::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refusal("component { kind: \"controller\" restart { policy: RESTART_ON_FAILURE max_restarts: 5 backoff_s: 1 } }"), "");
  std::string m = refusal("component { kind: \"controller\" restart { policy: RESTART_ON_FAILURE backoff_s: -1 } }");
  EXPECT_NE(m.find("'controller') restart.backoff_s"), std::string::npos) << m;
  m = refusal("component { kind: \"planner\" restart { policy: RESTART_ALWAYS backoff_s: 10 max_backoff_s: 2 } }");
  EXPECT_NE(m.find("must not exceed max_backoff_s"), std::string::npos) << m;
  m = refusal("component { kind: \"rls\" restart { max_restarts: 3 } }");
  EXPECT_NE(m.find("its policy is RESTART_NEVER"), std::string::npos) << m;
  // The example launch file is valid and restarts its controller.
  const std::string example = foresight::fixtures::slurp(fs::path(FORESIGHT_SOURCE_DIR) / "launch/supervised_gateway.textproto");
  ASSERT_FALSE(example.empty());
  EXPECT_EQ(refusal(example), "");
  config::LaunchFile l;
  ASSERT_TRUE(google::protobuf::TextFormat::ParseFromString(example, &l));
  bool restarted = false;
  for (const auto& c : l.component())
    if (c.kind() == "controller") restarted = c.restart().policy() == config::RESTART_ON_FAILURE;
  EXPECT_TRUE(restarted);
}

}  // namespace
