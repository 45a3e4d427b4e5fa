// `foresight optimality` (apps/optimality_cmd.cpp) on a real recording: a short lockstep thesis run
// of `empi` (free motion, the impact, the start of the force hold; every component its own process,
// the recorder among them) is made once for the suite; the command must write its files, give
// finite percentiles in the phases the run went through, never find the NLP's optimum worse than
// the controller's held command, and refuse a recording without the controller's commands, naming
// the file and the topic. Registered as one ctest entry so that the run is made once.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fixtures/shell.h"

namespace fs = std::filesystem;
using foresight::fixtures::sh;
using foresight::fixtures::slurp;

namespace {

const std::string kBin = FORESIGHT_BIN;

// Splits a line at `sep`, trimming spaces.
std::vector<std::string> cells(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, sep)) {
    const size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
    out.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
  }
  return out;
}

}  // namespace

class Optimality : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("foresight_optimality_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    // 3.4 s of the thesis scenario: free motion, the impact just before 3 s, the force rising.
    run_rc_ = sh(kBin + " run --scenario thesis --controller empi --estimators --quiet --plant-set 'runtime { duration_s: 3.4 }'"
                        " --out " + (*dir_ / "run").string() + " > " + (*dir_ / "run.log").string() + " 2>&1");
  }
  static void TearDownTestSuite() {
    if (!::testing::UnitTest::GetInstance()->current_test_suite()->Failed()) fs::remove_all(*dir_);
    delete dir_;
  }
  void SetUp() override {
    ASSERT_EQ(run_rc_, 0) << slurp(*dir_ / "run.log");
    ASSERT_TRUE(fs::exists(*dir_ / "run" / "run.mcap"));
  }
  static fs::path* dir_;
  static int run_rc_;
};

fs::path* Optimality::dir_ = nullptr;
int Optimality::run_rc_ = -1;

TEST_F(Optimality, HelpExitsZero) {
  std::string out;
  EXPECT_EQ(sh(kBin + " optimality --help", &out), 0) << out;
  EXPECT_NE(out.find("--every"), std::string::npos) << out;
}

TEST_F(Optimality, WritesTheGapPerPhaseAndTheOptimumIsNeverWorse) {
  const fs::path out = *dir_ / "opt";
  std::string log;
  const bool gnuplot = sh("command -v gnuplot >/dev/null 2>&1") == 0;
  ASSERT_EQ(sh(kBin + " optimality " + (*dir_ / "run" / "run.mcap").string() + " --every 40 --quiet --out " + out.string() +
                   (gnuplot ? "" : " --no-plot"),
               &log),
            0)
      << log;
  ASSERT_TRUE(fs::exists(out / "optimality.csv"));
  ASSERT_TRUE(fs::exists(out / "optimality.md"));
  if (gnuplot) {
    EXPECT_GT(fs::file_size(out / "optimality.png"), 1000u);
  }
  EXPECT_NE(log.find("state from joint_state"), std::string::npos) << log;

  // The time series: every 40th step of 3.4 s, each judged; the optimum never costs more.
  std::stringstream csv(slurp(out / "optimality.csv"));
  std::string line;
  std::getline(csv, line);
  const auto header = cells(line, ',');
  ASSERT_GE(header.size(), 9u);
  EXPECT_EQ(header[0], "t_s");
  EXPECT_EQ(header[5], "ratio");
  std::map<std::string, int> phases;
  int rows = 0, solved = 0;
  while (std::getline(csv, line)) {
    const auto c = cells(line, ',');
    ASSERT_EQ(c.size(), header.size()) << line;
    ++rows;
    ++phases[c[2]];
    const double controller = std::stod(c[3]), optimum = std::stod(c[4]), ratio = std::stod(c[5]),
                 diff = std::stod(c[6]);
    ASSERT_TRUE(std::isfinite(controller) && std::isfinite(optimum)) << line;
    EXPECT_LE(optimum, controller * (1 + 1e-12)) << line;
    EXPECT_GE(ratio, 1.0 - 1e-9) << line;
    EXPECT_GE(diff, 0.0) << line;
    EXPECT_NEAR(controller - optimum, diff, 1e-9 * (1 + controller)) << line;
    if (c[7] != "failure") ++solved;
  }
  EXPECT_GE(rows, 80);  // steps 0, 40, ..., 3400
  EXPECT_GE(solved, rows * 9 / 10);
  EXPECT_GT(phases["free"], 50);
  EXPECT_GT(phases["impact"] + phases["hold"], 0) << "the run reaches the wall before 3.4 s";

  // The table: finite percentiles for every phase that has solved steps, p50 ≤ p90 ≤ max, ratio ≥ 1.
  std::stringstream md(slurp(out / "optimality.md"));
  int phase_rows = 0;
  while (std::getline(md, line)) {
    if (line.rfind("| ", 0) != 0) continue;
    const auto c = cells(line.substr(1), '|');
    if (c.size() < 10 || !phases.count(c[0])) continue;
    ++phase_rows;
    EXPECT_EQ(std::stoi(c[1]), phases[c[0]]) << line;
    const double p50 = std::stod(c[4]), p90 = std::stod(c[5]), mx = std::stod(c[6]);
    const double d50 = std::stod(c[7]), d90 = std::stod(c[8]), dmax = std::stod(c[9]);
    for (double v : {p50, p90, mx, d50, d90, dmax}) EXPECT_TRUE(std::isfinite(v)) << line;
    EXPECT_GE(p50, 1.0 - 1e-9) << line;
    EXPECT_LE(p50, p90 * (1 + 1e-2)) << line;  // printed to 3 significant digits
    EXPECT_LE(p90, mx * (1 + 1e-2)) << line;
    EXPECT_GT(mx, 1.0) << line;  // the held command is not optimal over the whole horizon
    EXPECT_LE(d50, d90 * (1 + 1e-2)) << line;
    EXPECT_LE(d90, dmax * (1 + 1e-2)) << line;
  }
  EXPECT_EQ(phase_rows, static_cast<int>(phases.size()));
}

TEST_F(Optimality, RefusesARecordingWithoutTheCommands) {
  const fs::path cut = *dir_ / "no_commands.mcap";
  std::string log;
  ASSERT_EQ(sh(kBin + " recover " + (*dir_ / "run" / "run.mcap").string() + " --out " + cut.string() +
                   " --topics joint_state,reference,filtered_wrench,controller_status",
               &log),
            0)
      << log;
  const int rc = sh(kBin + " optimality " + cut.string() + " --every 40 --quiet --no-plot --out " +
                        (*dir_ / "opt_cut").string(),
                    &log);
  EXPECT_NE(rc, 0) << log;
  EXPECT_NE(log.find(cut.string()), std::string::npos) << log;
  EXPECT_NE(log.find("joint_torque_command"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(*dir_ / "opt_cut" / "optimality.csv"));
}
