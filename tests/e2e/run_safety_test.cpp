// `foresight run` and `launch` refuse bad input before anything starts, never share a DDS domain by
// default, leave no child behind when killed, and mark a run that did not finish (issue 14).
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;

using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;
// Two seconds of the thesis scenario: enough to start every component and touch nothing.
const std::string kShort = " --scenario thesis --quiet --no-record --plant-set 'runtime { duration_s: 2 }'";

fs::path tmpdir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("foresight_safety_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(RunSafety, BadScenariosAreRefusedBeforeAnythingStartsNamingTheFile) {
  const fs::path d = tmpdir("bad");
  { std::ofstream(d / "wall.textproto") << "environment { wall_x_m: 0.25 }\nstart_m: [0.30, 0.10]\nsegment { t_end_s: 1 }\n"; }
  { std::ofstream(d / "nan.textproto") << "segment { t_end_s: 1 to_m: [nan, 0.1] }\n"; }
  { std::ofstream(d / "far.textproto") << "segment { t_end_s: 1 to_m: [0.9, 0.1] }\n"; }
  { std::ofstream(d / "empty.textproto") << ""; }
  for (const char* f : {"wall.textproto", "nan.textproto", "far.textproto", "empty.textproto", ""}) {
    const fs::path p = d / f;  // "" is the folder itself
    std::string log;
    EXPECT_NE(sh(kBin + " run --quiet --no-record --scenario " + p.string() + " --out " + (d / "out").string(), &log), 0) << f;
    EXPECT_NE(log.find(p.string()), std::string::npos) << f << ": " << log;
    if (*f == 0) {
      EXPECT_NE(log.find("is a directory"), std::string::npos) << log;
    }
    EXPECT_EQ(log.find("[plant]"), std::string::npos) << "a component started: " << log;
    // A refused run still leaves measures.json, saying it is not complete and why.
    const std::string m = slurp(d / "out" / "measures.json");
    EXPECT_NE(m.find("\"complete\": false"), std::string::npos) << f << ": " << m;
    EXPECT_NE(m.find("\"reason\": \"" + p.string()), std::string::npos) << f << ": " << m;
    fs::remove(d / "out" / "measures.json");
    EXPECT_NE(sh(kBin + " config --check " + p.string() + " --kind scenario", &log), 0) << f;
    EXPECT_NE(log.find(p.string()), std::string::npos) << f << ": " << log;
  }
  std::string log;
  EXPECT_NE(sh(kBin + " run" + kShort + " --controller-set 'stiffness { kp_n_m: [nan, 1] }' --out " + (d / "o").string(), &log), 0);
  EXPECT_NE(log.find("--controller-set:1:"), std::string::npos) << log;
}

TEST(RunSafety, TwoDefaultRunsAtOnceEachGetTheirOwnDomainAndSucceed) {
  const fs::path a = tmpdir("two_a"), b = tmpdir("two_b");
  const std::string cmd = "(" + kBin + " run" + kShort + " --out " + a.string() + " > " + (a / "log").string() +
                          " 2>&1; echo $? > " + (a / "rc").string() + ") & " + kBin + " run" + kShort + " --out " +
                          b.string() + " > " + (b / "log").string() + " 2>&1; echo $? > " + (b / "rc").string() + "; wait";
  sh(cmd);
  EXPECT_EQ(slurp(a / "rc"), "0\n") << slurp(a / "log");
  EXPECT_EQ(slurp(b / "rc"), "0\n") << slurp(b / "log");
  for (const fs::path& d : {a, b}) {
    const std::string m = slurp(d / "measures.json");
    EXPECT_NE(m.find("\"complete\": true"), std::string::npos) << m;
    EXPECT_EQ(m.find("\"free_rms_mm\": null"), std::string::npos) << m;
    EXPECT_EQ(slurp(d / "log").find("writers on this domain"), std::string::npos) << slurp(d / "log");
  }
}

// A stray controller already on the run's domain answers every step too: the plant sees a second
// writer of its command topic and fails the run at once, naming both components (issue 14). The
// stray starts first, so its writer is discovered before the plant's first step; the outcome does
// not depend on timing.
TEST(RunSafety, AStrayControllerOnTheDomainFailsTheRunNamingBothWriters) {
  const fs::path d = tmpdir("stray");
  { std::ofstream(d / "stray.textproto") << "kind: \"stiffness\"\ndds { domain_id: 77 }\n"; }
  // The stray ends when the run's plant fails (it follows the plant's Health); killed anyway at the end.
  ASSERT_EQ(sh(kBin + " controller --config " + (d / "stray.textproto").string() + " > " +
               (d / "stray.log").string() + " 2>&1 & echo $! > " + (d / "stray.pid").string()), 0);
  const std::string stray = std::to_string(std::stoi(slurp(d / "stray.pid")));
  usleep(500000);  // the stray's participant is up before the run starts
  std::string log;
  const int rc = sh(kBin + " run --scenario thesis --quiet --no-record --domain 77 --plant-set 'runtime { duration_s: 3 }' --out " +
                        d.string() + " 2>&1",
                    &log);
  sh("kill " + stray + " 2>/dev/null");
  EXPECT_NE(rc, 0) << log;
  const std::string m = slurp(d / "measures.json");
  EXPECT_NE(m.find("\"complete\": false"), std::string::npos) << m;
  EXPECT_NE(m.find("joint_torque_command has 2 writers for robot "), std::string::npos) << m << log;
  // Both writers by name: two 'controller's, the stray with its pid.
  const size_t first = m.find("'controller' (pid ");
  ASSERT_NE(first, std::string::npos) << m;
  EXPECT_NE(m.find("'controller' (pid ", first + 1), std::string::npos) << m;
  EXPECT_NE(m.find("(pid " + stray + " "), std::string::npos) << "the stray's pid " << stray << " not named: " << m;
}

TEST(RunSafety, KillingTheRunLeavesNoChildAndAStoppedRunIsMarkedIncomplete) {
  const fs::path d = tmpdir("kill");
  // Real time, 60 s: the run is still going when it is killed.
  const std::string run = kBin + " run --scenario thesis --quiet --no-record --realtime --plant-set 'runtime { duration_s: 60 }' --out " +
                          d.string() + " > " + (d / "log").string() + " 2>&1 & echo $! > " + (d / "pid").string();
  ASSERT_EQ(sh(run), 0);
  const std::string pid = std::to_string(std::stoi(slurp(d / "pid")));
  // Wait (bounded) until the children are up, note them, kill -9 the run.
  std::string kids;
  for (int i = 0; i < 100 && kids.find('\n') == std::string::npos; ++i) {
    usleep(100000);
    sh("pgrep -P " + pid, &kids);
  }
  ASSERT_NE(kids.find('\n'), std::string::npos) << "no child started: " << slurp(d / "log");
  sh("kill -9 " + pid);
  std::string alive = "x";
  for (int i = 0; i < 100 && !alive.empty(); ++i) {  // at most 10 s
    usleep(100000);
    alive.clear();
    size_t at = 0;
    while (at < kids.size()) {
      const size_t nl = kids.find('\n', at);
      const std::string k = kids.substr(at, nl - at);
      at = nl == std::string::npos ? kids.size() : nl + 1;
      if (!k.empty() && sh("kill -0 " + k + " 2>/dev/null && ! grep -q '^State:.*Z' /proc/" + k + "/status") == 0)
        alive += k + " ";
    }
  }
  EXPECT_TRUE(alive.empty()) << "children left behind by the killed run: " << alive;
  if (!alive.empty()) sh("kill -9 " + alive);

  // A run stopped by SIGTERM exits non-zero and says in measures.json that it is not complete.
  const fs::path e = tmpdir("term");
  ASSERT_EQ(sh(kBin + " run --scenario thesis --quiet --no-record --realtime --plant-set 'runtime { duration_s: 60 }' --out " +
               e.string() + " > " + (e / "log").string() + " 2>&1 & echo $! > " + (e / "pid").string()), 0);
  const std::string pid2 = std::to_string(std::stoi(slurp(e / "pid")));
  std::string kids2;
  for (int i = 0; i < 100 && kids2.find('\n') == std::string::npos; ++i) {
    usleep(100000);
    sh("pgrep -P " + pid2, &kids2);
  }
  usleep(1000000);
  sh("kill -TERM " + pid2);
  for (int i = 0; i < 300 && sh("kill -0 " + pid2 + " 2>/dev/null") == 0; ++i) usleep(100000);
  const std::string m = slurp(e / "measures.json");
  EXPECT_NE(m.find("\"complete\": false"), std::string::npos) << m << slurp(e / "log");
  EXPECT_NE(m.find("\"reason\""), std::string::npos) << m;
}

TEST(RunSafety, LaunchRefusesDuplicateNamesAndSimRefusesAnOverlongRun) {
  const fs::path d = tmpdir("launch");
  { std::ofstream(d / "l.textproto") << "component { kind: \"plant\" }\ncomponent { kind: \"plant\" }\n"; }
  std::string log;
  EXPECT_NE(sh(kBin + " launch " + (d / "l.textproto").string(), &log), 0);
  EXPECT_NE(log.find("both named 'plant'"), std::string::npos) << log;
  EXPECT_EQ(log.find("launch: starting"), std::string::npos) << log;
  { std::ofstream(d / "tau.csv") << "t,tau1,tau2\n0,0,0\n1000,0,0\n"; }
  EXPECT_NE(sh(kBin + " sim --torques " + (d / "tau.csv").string() + " --out " + (d / "o.csv").string(), &log), 0);
  EXPECT_NE(log.find("--max-duration 600"), std::string::npos) << log;
}

}  // namespace
