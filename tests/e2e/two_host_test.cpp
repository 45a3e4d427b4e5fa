// One launch file over two machines, made on this one: two network namespaces joined by a veth pair
// and nothing else, the plant in one, the planner, estimators, controller and recorder in the
// other, each started by `foresight launch FILE --host NAME` inside its namespace with the Cyclone
// configuration the launcher generates for it. The launch file is the shipped example
// (launch/two_hosts.textproto) with the pair's addresses. In lockstep its recorded commands are
// bit-identical to the one-machine run's. Needs root and iproute2 (`ip netns`); skipped otherwise.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;
using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;
constexpr const char* kPrefix = "fs-e2e-";  // every namespace this test makes: fs-e2e-<pid>-{a,b}

// Kills what runs in a namespace and deletes it (and so the veth end inside it).
void remove_namespace(const std::string& ns) {
  sh("ip netns pids " + ns + " 2>/dev/null | xargs -r kill -9");
  sh("ip netns del " + ns + " 2>/dev/null");
}

// Namespaces and veth ends left by an earlier run of this test that died before its cleanup (its
// pid is gone): removed, so that a crash never leaves them for good.
void remove_strays() {
  std::string list;
  sh("ip netns list", &list);
  const std::regex ns_re(std::string(kPrefix) + "([0-9]+)-[ab]");
  for (std::sregex_iterator it(list.begin(), list.end(), ns_re), end; it != end; ++it) {
    const pid_t pid = static_cast<pid_t>(std::stol((*it)[1]));
    if (kill(pid, 0) != 0 && errno == ESRCH) remove_namespace(it->str());
  }
  std::string links;
  sh("ip -o link show", &links);
  const std::regex veth_re("fsv([0-9]+)a[@:]");
  for (std::sregex_iterator it(links.begin(), links.end(), veth_re), end; it != end; ++it) {
    const pid_t pid = static_cast<pid_t>(std::stol((*it)[1]));
    if (kill(pid, 0) != 0 && errno == ESRCH) sh("ip link del fsv" + (*it)[1].str() + "a 2>/dev/null");
  }
}

// The recorded JointTorqueCommand samples of steps 0..total-1 of a recording, one line each
// without the log time (seq, stamp and torques, doubles printed to round-trip exactly).
std::vector<std::string> recorded_commands(const fs::path& mcap, const fs::path& csv_dir, size_t total, std::string* log) {
  std::vector<std::string> rows;
  if (sh(kBin + " export " + mcap.string() + " --csv " + csv_dir.string(), log) != 0) return rows;
  std::istringstream in(slurp(csv_dir / "joint_torque_command.csv"));
  std::string line;
  std::getline(in, line);  // header: log_time_ns,robot_id,seq,...
  while (std::getline(in, line)) {
    const std::string fields = line.substr(line.find(',') + 1);
    const size_t a = fields.find(',');
    const unsigned long long seq = std::stoull(fields.substr(a + 1, fields.find(',', a + 1) - a - 1));
    if (seq < total) rows.push_back(fields);  // an answer to the final state moves nothing (a race)
  }
  return rows;
}

class TwoHosts : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "needs root: it makes network namespaces and a veth pair";
    if (sh("ip netns list >/dev/null") != 0) GTEST_SKIP() << "`ip netns` is unavailable (iproute2 missing?)";
    remove_strays();
    const std::string id = std::to_string(getpid());
    ns_a_ = kPrefix + id + "-a";
    ns_b_ = kPrefix + id + "-b";
    veth_a_ = "fsv" + id + "a";
    veth_b_ = "fsv" + id + "b";
    made_ = true;
    std::string log;
    const std::string setup = "ip netns add " + ns_a_ + " && ip netns add " + ns_b_ + " && ip link add " + veth_a_ +
                              " type veth peer name " + veth_b_ + " && ip link set " + veth_a_ + " netns " + ns_a_ +
                              " && ip link set " + veth_b_ + " netns " + ns_b_ + " && ip -n " + ns_a_ +
                              " addr add 10.211.0.1/24 dev " + veth_a_ + " && ip -n " + ns_b_ +
                              " addr add 10.211.0.2/24 dev " + veth_b_ + " && ip -n " + ns_a_ + " link set " + veth_a_ +
                              " up && ip -n " + ns_b_ + " link set " + veth_b_ + " up && ip -n " + ns_a_ +
                              " link set lo up && ip -n " + ns_b_ + " link set lo up";
    if (sh(setup, &log) != 0) GTEST_SKIP() << "cannot make network namespaces and a veth pair here: " << log;
    dir_ = fs::temp_directory_path() / ("foresight_two_hosts_" + id);
    fs::remove_all(dir_);
  }
  void TearDown() override {
    if (!made_) return;
    remove_namespace(ns_a_);
    remove_namespace(ns_b_);
    sh("ip link del " + veth_a_ + " 2>/dev/null");  // if it never moved into its namespace
    if (!HasFailure()) fs::remove_all(dir_);
  }
  bool made_ = false;
  std::string ns_a_, ns_b_, veth_a_, veth_b_;
  fs::path dir_;
};

TEST_F(TwoHosts, ThesisRunOverAVethPairGivesTheOneMachineRunsCommandsBitForBit) {
  // The one-machine run: its configuration files are the ones the two hosts then use.
  std::string log;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(sh(kBin + " run --scenario thesis --controller empi --quiet --domain 72 --out " + dir_.string(), &log), 0)
      << log;
  const auto t1 = std::chrono::steady_clock::now();
  fs::rename(dir_ / "run.mcap", dir_ / "one_machine.mcap");

  // The shipped example with the pair's addresses (and a timeout that fits the test).
  std::string text = slurp(fs::path(FORESIGHT_SOURCE_DIR) / "launch/two_hosts.textproto");
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"192.168.1.10", "10.211.0.1"},
                                 {"192.168.1.20", "10.211.0.2"}, {"timeout_s: 600", "timeout_s: 80"}}) {
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << "launch/two_hosts.textproto has no '" << from << "'";
    text.replace(at, from.size(), to);
  }
  { std::ofstream(dir_ / "two_hosts.textproto") << text; }

  // Both hosts at once, each in its namespace; `timeout` bounds them even if this test dies.
  const std::string host = "cd " + dir_.string() + " && timeout -s KILL 90 ip netns exec ";
  const std::string cmd = "(" + host + ns_a_ + " " + kBin + " launch two_hosts.textproto --host robot >robot.log 2>&1; echo $? >robot.rc) & " +
                          "(" + host + ns_b_ + " " + kBin + " launch two_hosts.textproto --host control --force >control.log 2>&1; echo $? >control.rc) & wait";
  sh(cmd);
  const auto t2 = std::chrono::steady_clock::now();
  // For the record, not a check: how long each run took on this machine.
  std::printf("one machine: %.1f s, two hosts over the veth pair: %.1f s (wall, with process start-up)\n",
              std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count());
  const std::string robot = slurp(dir_ / "robot.log"), control = slurp(dir_ / "control.log");
  ASSERT_EQ(slurp(dir_ / "robot.rc"), "0\n") << "host robot:\n" << robot << "\nhost control:\n" << control;
  ASSERT_EQ(slurp(dir_ / "control.rc"), "0\n") << "host control:\n" << control << "\nhost robot:\n" << robot;
  // Each launcher saw the other host's components appear, over the link.
  EXPECT_NE(robot.find("controller (on host control) appeared"), std::string::npos) << robot;
  EXPECT_NE(control.find("plant (on host robot) appeared"), std::string::npos) << control;
  EXPECT_NE(robot.find("on 10.211.0.1"), std::string::npos) << "host robot is not on its veth address:\n" << robot;

  const size_t total = 8000;  // the thesis scenario: 8 s at 1 kHz
  const auto one = recorded_commands(dir_ / "one_machine.mcap", dir_ / "csv_one", total, &log);
  ASSERT_EQ(one.size(), total) << "the one-machine recording is incomplete: " << log;
  const auto two = recorded_commands(dir_ / "run.mcap", dir_ / "csv_two", total, &log);
  ASSERT_EQ(two.size(), total) << "the two-host recording is incomplete: " << log << "\n" << control;
  for (size_t k = 0; k < total; ++k)
    ASSERT_EQ(two[k], one[k]) << "the two-host and one-machine commands differ first at row " << k;
}


// A host that disappears mid-run (every process in its namespace frozen, then killed: no goodbye,
// no stop handler) is reported by the other host's launcher within the participant lease
// (components/core/cyclone.h). Killed without the freeze, the launcher dies first and its children's
// parent-death signal lets them say FINISHED, which is a normal end, not a vanished host.
TEST_F(TwoHosts, AHostThatDisappearsIsReportedByTheOtherHostsLauncher) {
  std::string log;
  // The run's configuration files, from a one-second run; then a run long enough to be cut.
  ASSERT_EQ(sh(kBin + " run --scenario thesis --quiet --no-record --domain 73 --plant-set 'runtime { duration_s: 1 }' --out " +
                   dir_.string(),
               &log),
            0)
      << log;
  for (const char* f : {"plant.textproto", "planner.textproto", "controller.textproto", "force.textproto", "rls.textproto"}) {
    std::string t = slurp(dir_ / f);
    const size_t at = t.find("duration_s: 1\n");
    ASSERT_NE(at, std::string::npos) << f << ": " << t;
    t.replace(at, 14, "duration_s: 60\n");
    std::ofstream(dir_ / f) << t;
  }
  std::string text = slurp(fs::path(FORESIGHT_SOURCE_DIR) / "launch/two_hosts.textproto");
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"192.168.1.10", "10.211.0.1"},
                                 {"192.168.1.20", "10.211.0.2"}, {"timeout_s: 600", "timeout_s: 40"},
                                 {"component { kind: \"recorder\"", "# component { kind: \"recorder\""}}) {
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << "launch/two_hosts.textproto has no '" << from << "'";
    text.replace(at, from.size(), to);
  }
  { std::ofstream(dir_ / "two_hosts.textproto") << text; }

  const std::string host = "cd " + dir_.string() + " && timeout -s KILL 45 ip netns exec ";
  // In the background (their subshells must not hold this shell's output open, or sh() waits for them).
  ASSERT_EQ(sh("(" + host + ns_a_ + " " + kBin + " launch two_hosts.textproto --host robot >robot.log 2>&1; echo $? >robot.rc) " +
               ">/dev/null 2>&1 & (" + host + ns_b_ + " " + kBin + " launch two_hosts.textproto --host control >control.log 2>&1) " +
               ">/dev/null 2>&1 & true"),
            0);
  const auto started = std::chrono::steady_clock::now();
  // Until the robot's launcher has seen the controller (bounded: 20 s), and the loop runs a second.
  const std::string seen = "controller (on host control) appeared on DDS domain";
  for (int i = 0; i < 200 && slurp(dir_ / "robot.log").find(seen) == std::string::npos; ++i) usleep(100000);
  ASSERT_NE(slurp(dir_ / "robot.log").find(seen), std::string::npos) << slurp(dir_ / "robot.log") << slurp(dir_ / "control.log");
  std::printf("the robot's launcher saw the controller %.1f s after the start\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  usleep(1000000);
  const auto killed = std::chrono::steady_clock::now();
  std::string pids;
  sh("ip netns pids " + ns_b_, &pids);
  sh("ip netns pids " + ns_b_ + " | xargs -r kill -STOP");  // the host is gone: nothing runs there any more
  sh("ip netns pids " + ns_b_ + " | xargs -r kill -9");
  std::printf("killed on host control: %s\n", pids.c_str());
  bool reported = false;
  for (int i = 0; i < 150 && !reported; ++i) {  // at most 15 s
    usleep(100000);
    reported = slurp(dir_ / "robot.log").find("controller (on host control) is gone") != std::string::npos;
  }
  const double after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_TRUE(reported) << slurp(dir_ / "robot.log");
  EXPECT_LT(after_s, 5.0 + 3.0) << "reported " << after_s << " s after the host went, beyond the 5 s lease";
  std::printf("the other host's components reported gone %.1f s after the host went\n", after_s);
  // The robot's side then ends on its own: the plant gets no command and fails the run.
  for (int i = 0; i < 400 && !fs::exists(dir_ / "robot.rc"); ++i) usleep(100000);
  EXPECT_EQ(slurp(dir_ / "robot.rc"), "1\n") << slurp(dir_ / "robot.log");
}

}  // namespace
