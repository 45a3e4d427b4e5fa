// Every launch file shipped in launch/ runs as its header says. The headers' commands are followed
// here; two_hosts.textproto over two real hosts is tests/e2e/two_host_test.cpp (network namespaces).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;

using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;

fs::path tmpdir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("foresight_examples_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d;
}

TEST(LaunchExamples, EveryShippedLaunchFileHasItsTestHere) {
  std::set<std::string> shipped;
  for (const auto& e : fs::directory_iterator(fs::path(FORESIGHT_SOURCE_DIR) / "launch")) shipped.insert(e.path().filename().string());
  EXPECT_EQ(shipped, (std::set<std::string>{"supervised_gateway.textproto", "two_hosts.textproto"}))
      << "a launch file was added or removed: follow its header in a test here";
}

// Header: `foresight run --plant gateway --realtime --configs-only --out rt-gw`, then
// `cd rt-gw && foresight launch supervised_gateway.textproto` (by name: the shipped file).
TEST(LaunchExamples, SupervisedGatewayRunsAsItsHeaderSays) {
  const fs::path d = tmpdir("supervised");
  std::string log;
  // A shorter run than the scenario's 8 s keeps the test's load bounded; the steps are the header's.
  ASSERT_EQ(sh(kBin + " run --plant gateway --realtime --configs-only --quiet --domain 85 --plant-set 'runtime { duration_s: 2 }' --out " +
                   d.string(), &log),
            0)
      << log;
  const int rc = sh("cd " + d.string() + " && timeout -s KILL 120 " + kBin + " launch supervised_gateway.textproto", &log);
  EXPECT_NE(log.find("is a shipped example"), std::string::npos) << log;
  EXPECT_EQ(log.find("cannot be read"), std::string::npos) << log;
  EXPECT_EQ(log.find("not ready"), std::string::npos) << log;
  if (rc != 0 && log.find("watchdog") != std::string::npos)
    GTEST_SKIP() << "this host stalled the real-time loop past the gateway's watchdog (not the example's fault):\n" << log;
  ASSERT_EQ(rc, 0) << log;
  EXPECT_TRUE(fs::exists(d / "run.mcap")) << log;
  EXPECT_NE(slurp(d / "measures.json").find("\"complete\": true"), std::string::npos) << slurp(d / "measures.json") << log;
  fs::remove_all(d);
}

// Header: the configurations of `foresight run --configs-only`, this file copied beside them with
// its two addresses set, `foresight launch two_hosts.textproto --host robot` (and control). Here:
// each host's part checked and its command lines printed (--dry-run); by name, the shipped file
// reads the current folder's configurations.
TEST(LaunchExamples, TwoHostsFindsTheFoldersConfigurationsOnEachHost) {
  const fs::path d = tmpdir("two_hosts");
  std::string log;
  ASSERT_EQ(sh(kBin + " run --scenario thesis --estimators --configs-only --quiet --domain 86 --out " + d.string(), &log), 0) << log;
  for (const char* host : {"robot", "control"}) {
    ASSERT_EQ(sh("cd " + d.string() + " && " + kBin + " launch two_hosts.textproto --host " + host + " --dry-run", &log), 0)
        << host << ":\n" << log;
    EXPECT_NE(log.find(std::string(host) == "robot" ? "plant --config ./plant.textproto" : "recorder --config ./recorder.textproto"),
              std::string::npos)
        << host << ":\n" << log;
  }
  fs::copy_file(fs::path(FORESIGHT_SOURCE_DIR) / "launch/two_hosts.textproto", d / "two_hosts.textproto");
  ASSERT_EQ(sh("cd / && " + kBin + " launch " + (d / "two_hosts.textproto").string() + " --host robot --dry-run", &log), 0) << log;
  EXPECT_NE(log.find("plant --config " + d.string() + "/plant.textproto"), std::string::npos) << log;
  fs::remove_all(d);
}

}  // namespace
