// End to end: real processes over Cyclone DDS (loopback only), launched by `foresight`.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;

using foresight::fixtures::sh;
using foresight::fixtures::slurp;

fs::path tmpdir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("foresight_e2e_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const std::string kBin = FORESIGHT_BIN;

TEST(EndToEnd, LockstepThesisRunFinishesAndIsBitIdenticalTwice) {
  const fs::path a = tmpdir("a"), b = tmpdir("b");
  std::string log;
  ASSERT_EQ(sh(kBin + " run --scenario thesis --controller stiffness --no-estimators --quiet --no-record --domain 41 --out " + a.string(), &log), 0) << log;
  ASSERT_EQ(sh(kBin + " run --scenario thesis --controller stiffness --no-estimators --quiet --no-record --domain 42 --out " + b.string(), &log), 0) << log;
  const std::string ca = slurp(a / "commands.csv"), cb = slurp(b / "commands.csv");
  // 8 s at 1 kHz: 8000 answered steps (plus a possible answer to the final state) and a header.
  size_t lines = 0;
  for (char c : ca) lines += c == '\n';
  EXPECT_GE(lines, 8001u);
  EXPECT_EQ(ca, cb) << "two lockstep runs gave different command sequences";
  const std::string m = slurp(a / "measures.json");
  for (const char* key : {"free_rms_mm", "impact_peak_n", "impact_slip_mm", "bounces", "hold_force_rms_n",
                          "slide_force_rms_n", "slide_track_rms_mm", "step_us_p50", "step_us_p99",
                          "deadline_misses", "lost_samples"})
    EXPECT_NE(m.find(std::string("\"") + key + "\""), std::string::npos) << key << " missing in " << m;
  EXPECT_NE(m.find("\"lost_samples\": 0"), std::string::npos) << m;
  EXPECT_EQ(m.find("\"impact_peak_n\": null"), std::string::npos) << "the stiffness run never touched the wall: " << m;
  // The run folder says how to reproduce it.
  for (const char* f : {"launch.textproto", "plant.textproto", "planner.textproto", "controller.textproto", "scenario.textproto"})
    EXPECT_TRUE(fs::exists(a / f)) << f;
}

TEST(EndToEnd, BadConfigurationIsRefusedBeforeAnythingStarts) {
  const fs::path d = tmpdir("bad");
  { std::ofstream(d / "plant.textproto") << "environment {\n  stiffness_n_m: -5\n}\n"; }
  std::string log;
  EXPECT_NE(sh(kBin + " plant --config " + (d / "plant.textproto").string(), &log), 0);
  EXPECT_NE(log.find("plant.textproto:2:"), std::string::npos) << log;
  EXPECT_NE(log.find("stiffness_n_m"), std::string::npos) << log;
}

TEST(EndToEnd, LaunchFailsWhenARequiredComponentFails) {
  const fs::path d = tmpdir("launch");
  // A component that fails once started (an option it does not know): the launch fails with it,
  // its log lines prefixed with its name.
  {
    std::ofstream(d / "launch.textproto") << "dds { domain_id: 43 }\ntimeout_s: 60\n"
                                             "component { kind: \"planner\" }\n"
                                             "component { kind: \"controller\" args: \"--no-such-option\" }\n";
  }
  std::string log;
  EXPECT_NE(sh(kBin + " launch " + (d / "launch.textproto").string(), &log), 0) << log;
  EXPECT_NE(log.find("[controller]"), std::string::npos) << "logs are not prefixed: " << log;
  EXPECT_NE(log.find("no-such-option"), std::string::npos) << log;
  // A bad configuration is refused before any component starts, at its file:line:col.
  { std::ofstream(d / "bad_controller.textproto") << "kind: \"no-such-controller\"\n"; }
  {
    std::ofstream(d / "bad_launch.textproto") << "dds { domain_id: 43 }\ntimeout_s: 60\n"
                                                 "component { kind: \"planner\" }\n"
                                                 "component { kind: \"controller\" config: \"bad_controller.textproto\" }\n";
  }
  EXPECT_NE(sh(kBin + " launch " + (d / "bad_launch.textproto").string(), &log), 0) << log;
  EXPECT_NE(log.find("bad_controller.textproto:1:1: field 'kind'"), std::string::npos) << log;
  EXPECT_EQ(log.find("launch: starting"), std::string::npos) << "a component started: " << log;
}

TEST(EndToEnd, IdentifyOverProcessesMatchesTheInProcessExperimentExactly) {
  // The identification experiment through real processes (plant, excitation planner, stiffness
  // controller, RLS) is the same computation as the in-process one: same θ to the last digit.
  // Each writes θ(t) (a row per 0.1 s) and its figure; the in-process one into a folder not made yet.
  const fs::path d = tmpdir("identify");
  std::string log;
  ASSERT_EQ(sh(kBin + " identify --duration 5 --domain 44 --out " + (d / "proc.textproto").string(), &log), 0) << log;
  const fs::path fresh = d / "new" / "folder";
  ASSERT_EQ(sh(kBin + " identify --duration 5 --in-process --out " + (fresh / "inproc.textproto").string(), &log), 0) << log;
  fs::copy_file(fresh / "inproc.textproto", d / "inproc.textproto");
  for (const fs::path& out : {d / "proc.textproto", fresh / "inproc.textproto"}) {
    SCOPED_TRACE(out.string());
    std::istringstream csv(slurp(out.string() + ".csv"));
    std::string line;
    size_t rows = 0;
    ASSERT_TRUE(std::getline(csv, line));
    EXPECT_EQ(line.rfind("t_s,theta1,", 0), 0u) << line;
    while (std::getline(csv, line)) ++rows;
    EXPECT_GE(rows, 50u) << "θ(t) every 0.1 s over 5 s";
    EXPECT_LE(rows, 52u);
    if (sh("command -v gnuplot >/dev/null 2>&1") == 0) {
      ASSERT_TRUE(fs::exists(out.string() + ".png")) << log;
      EXPECT_GT(fs::file_size(out.string() + ".png"), 10000u);
    }
  }
  auto theta_lines = [](const std::string& text) {
    std::string out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line))
      if (line.find("theta") != std::string::npos && line[0] != '#') out += line + "\n";
    return out;
  };
  const std::string a = theta_lines(slurp(d / "proc.textproto")), b = theta_lines(slurp(d / "inproc.textproto"));
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

// `foresight compare` runs each controller over real processes and writes the table, each run's
// measures and recording, and the figures; the table agrees with the runs' own measures.
TEST(EndToEnd, CompareWritesTheTableTheMeasuresAndTheFigures) {
  const fs::path d = tmpdir("compare");
  std::string log;
  // Domains 46 and 47, one per run (no other test may force either: the NLP test once took 47).
  ASSERT_EQ(sh(kBin + " compare --scenario thesis --controllers empi stiffness --no-variants --quiet --domain 46 --out " +
                   d.string(),
               &log),
            0)
      << log;
  const std::string md = slurp(d / "compare.md");
  EXPECT_NE(md.find("| empi |"), std::string::npos) << md;
  EXPECT_NE(md.find("| stiffness |"), std::string::npos) << md;
  for (const char* f : {"force.png", "impact_force.png", "tracking_x.png", "tracking_y.png", "torques.png",
                        "compute_time.png"}) {
    ASSERT_TRUE(fs::exists(d / "plots" / f)) << f;
    EXPECT_GT(fs::file_size(d / "plots" / f), 1000u) << f;
  }
  EXPECT_TRUE(fs::exists(d / "empi" / "plots" / "force.png"));
  EXPECT_TRUE(fs::exists(d / "stiffness" / "run.mcap"));
  // The table's impact peak of each controller is the one in its measures.json (2 decimals).
  auto impact = [&](const std::string& k) {
    const std::string j = slurp(d / k / "measures.json");
    const size_t at = j.find("\"impact_peak_n\":");
    return at == std::string::npos ? -1.0 : std::atof(j.c_str() + at + 16);
  };
  const double e = impact("empi"), s = impact("stiffness");
  char row[64];
  std::snprintf(row, sizeof row, "| %.2f |", e);
  EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  EXPECT_GT(e, 0.0);
  EXPECT_LT(e, s);  // the predictive law meets the wall more gently than the stiffness controller
  fs::remove_all(d);
}

// The full-horizon NLP beside an EMPI loop (out of the loop): the run finishes, its recording holds
// the NLP's solutions and every one has a finite cost.
TEST(EndToEnd, RunWithTheNlpRecordsItsSolutions) {
  const fs::path d = tmpdir("nlp");
  std::string log;
  ASSERT_EQ(sh(kBin + " run --scenario thesis --controller empi --nlp --quiet --domain 45 --out " + d.string(), &log), 0) << log;
  ASSERT_TRUE(fs::exists(d / "nlp.textproto"));
  std::string info;
  ASSERT_EQ(sh(kBin + " info " + (d / "run.mcap").string(), &info), 0) << info;
  std::istringstream lines(info);
  std::string line;
  long msgs = -1;
  while (std::getline(lines, line)) {
    std::istringstream w(line);
    std::string topic, type;
    if (w >> topic >> type >> msgs && topic == "foresight/nlp_solution") break;
    msgs = -1;
  }
  // A solve every 50 ms of the 8 s run when the NLP keeps up; fewer when it does not.
  EXPECT_GE(msgs, 10) << info;
  EXPECT_LE(msgs, 161) << info;
  ASSERT_EQ(sh(kBin + " export " + (d / "run.mcap").string() + " --topics nlp_solution --csv " + (d / "csv").string(), &log), 0)
      << log;
  std::istringstream csv(slurp(d / "csv" / "nlp_solution.csv"));
  ASSERT_TRUE(std::getline(csv, line));
  // Column of the cost in the header.
  int cost_col = -1, col = 0;
  {
    std::istringstream h(line);
    std::string name;
    while (std::getline(h, name, ',')) {
      if (name == "cost") cost_col = col;
      ++col;
    }
  }
  ASSERT_GE(cost_col, 0) << line;
  long rows = 0;
  while (std::getline(csv, line)) {
    std::istringstream r(line);
    std::string v;
    for (int i = 0; i <= cost_col; ++i) std::getline(r, v, ',');
    const double c = std::strtod(v.c_str(), nullptr);
    EXPECT_TRUE(std::isfinite(c) && c >= 0) << line;
    ++rows;
  }
  EXPECT_EQ(rows, msgs);
  fs::remove_all(d);
}

TEST(EndToEnd, EveryCommandHasHelp) {
  std::string out;
  ASSERT_EQ(sh(kBin + " --help", &out), 0);
  std::istringstream lines(out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("  ", 0) != 0) continue;
    std::istringstream w(line);
    std::string name;
    w >> name;
    std::string h;
    EXPECT_EQ(sh(kBin + " " + name + " --help", &h), 0) << name << ": " << h;
    ++n;
  }
  EXPECT_GE(n, 5);
}

}  // namespace
