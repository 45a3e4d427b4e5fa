// The recording tools on a recording of two arms (issue 26): `measure`, `plot`, `view` and
// `optimality` take --robot R, and without it show every arm apart (measure, plot, view) or refuse
// the mixed recording naming --robot (optimality). The recording is made once for the suite: the run
// folder of `foresight run --arms 2 --configs-only` (0.5 s, lockstep) with arm 2's plant started
// elsewhere, so that the arms' data differ, started by `foresight launch`. One ctest entry.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "fixtures/shell.h"

namespace fs = std::filesystem;
using foresight::fixtures::sh;
using foresight::fixtures::slurp;

namespace {

const std::string kBin = FORESIGHT_BIN;
constexpr int kSteps = 500;  // 0.5 s at 1 kHz

bool have_program(const std::string& name) { return sh("command -v " + name + " >/dev/null 2>&1") == 0; }

size_t data_rows(const std::string& dat) {
  size_t n = 0;
  std::istringstream in(dat);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') ++n;
  return n;
}

}  // namespace

class TwoArmRecording : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("foresight_arms_tools_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    const fs::path run = *dir_ / "run";
    log_ = new std::string;
    std::string out;
    const std::string domain = std::to_string(150 + getpid() % 50);
    ok_ = sh(kBin + " run --arms 2 --controller stiffness --no-estimators --configs-only --domain " + domain +
                 " --plant-set 'runtime { duration_s: 0.5 }' --out " + run.string(),
             &out) == 0;
    *log_ += out;
    if (!ok_) return;
    // Arm 2 starts 1 cm off arm 1's start: its whole run (states, commands, measures) differs.
    const fs::path plant2 = run / "arm2" / "plant.textproto";
    std::string text = slurp(plant2);
    const std::regex start("^start_tip_m: .*$", std::regex::multiline);
    if (!std::regex_search(text, start)) {
      *log_ += plant2.string() + " has no start_tip_m line\n";
      ok_ = false;
      return;
    }
    text = std::regex_replace(text, start, "start_tip_m: [0.29, 0.1]");
    std::ofstream(plant2) << text;
    ok_ = sh(kBin + " launch " + (run / "launch.textproto").string(), &out) == 0 && fs::exists(run / "run.mcap");
    *log_ += out;
  }
  static void TearDownTestSuite() {
    if (!::testing::UnitTest::GetInstance()->current_test_suite()->Failed()) fs::remove_all(*dir_);
    delete dir_;
    delete log_;
  }
  void SetUp() override { ASSERT_TRUE(ok_) << *log_; }
  static std::string mcap() { return (*dir_ / "run" / "run.mcap").string(); }
  static fs::path* dir_;
  static std::string* log_;
  static bool ok_;
};
fs::path* TwoArmRecording::dir_ = nullptr;
std::string* TwoArmRecording::log_ = nullptr;
bool TwoArmRecording::ok_ = false;

TEST_F(TwoArmRecording, MeasureGivesEachArmsMeasuresApartAndOneArmsWithRobot) {
  std::string out, err;
  ASSERT_EQ(sh(kBin + " measure " + mcap() + " 2>/dev/null", &out), 0) << out;
  const auto all = nlohmann::json::parse(out);
  EXPECT_EQ(all.at("arm_count"), 2);
  ASSERT_EQ(all.at("arms").size(), 2u) << all.dump(2);
  for (int r = 1; r <= 2; ++r) {
    SCOPED_TRACE("robot " + std::to_string(r));
    nlohmann::json arm = all.at("arms").at(static_cast<size_t>(r - 1));
    EXPECT_EQ(arm.at("robot_id"), r);
    EXPECT_EQ(arm.at("lost_samples"), 0) << "a mixed arm counts the other arm's samples as lost or duplicate";
    EXPECT_FALSE(arm.at("free_rms_mm").is_null());
    arm.erase("robot_id");
    ASSERT_EQ(sh(kBin + " measure " + mcap() + " --robot " + std::to_string(r) + " 2>/dev/null", &out), 0) << out;
    EXPECT_EQ(arm, nlohmann::json::parse(out)) << "measure --robot " << r << " gives that arm's measures";
  }
  EXPECT_NE(all.at("arms").at(0).at("free_rms_mm"), all.at("arms").at(1).at("free_rms_mm"))
      << "the arms' data differ (another start), so must their measures";
  EXPECT_NE(sh(kBin + " measure " + mcap() + " --robot 3", &err), 0);
  EXPECT_NE(err.find("no samples of robot 3"), std::string::npos) << err;
  EXPECT_NE(err.find("robots 1, 2"), std::string::npos) << err;
}

TEST_F(TwoArmRecording, PlotDrawsEachArmIntoItsOwnFolderAndOneArmWithRobot) {
  if (!have_program("gnuplot")) GTEST_SKIP() << "gnuplot is not installed (Debian: gnuplot-nox)";
  const fs::path all = *dir_ / "plots", one = *dir_ / "plot2";
  std::string out;
  ASSERT_EQ(sh(kBin + " plot " + mcap() + " --out " + all.string(), &out), 0) << out;
  EXPECT_NE(out.find("2 arms"), std::string::npos) << out;
  for (const char* arm : {"arm1", "arm2"})
    for (const char* f : {"tracking_x.png", "tracking_y.png", "force.png", "torques.png", "compute_time.png"}) {
      ASSERT_TRUE(fs::exists(all / arm / f)) << arm << "/" << f;
      EXPECT_GT(fs::file_size(all / arm / f), 1000u) << arm << "/" << f;
    }
  EXPECT_FALSE(fs::exists(all / "series.dat")) << "no mixed figures beside the arms'";
  const std::string d1 = slurp(all / "arm1" / "series.dat"), d2 = slurp(all / "arm2" / "series.dat");
  EXPECT_EQ(data_rows(d1), static_cast<size_t>(kSteps + 1)) << "one row per plant step of the arm (0..500)";
  EXPECT_EQ(data_rows(d2), data_rows(d1));
  auto tips = [](const std::string& dat) {  // the x, y columns (compute times differ between arms anyway)
    std::string out;
    std::istringstream in(dat);
    for (std::string line; std::getline(in, line);) {
      std::istringstream l(line);
      std::string t, x, y;
      l >> t >> x >> y;
      out += x + " " + y + "\n";
    }
    return out;
  };
  EXPECT_NE(tips(d1), tips(d2)) << "each arm's own motion";
  EXPECT_NE(slurp(all / "arm2" / "plots.gp").find("set title \"Arm 2: "), std::string::npos);
  ASSERT_EQ(sh(kBin + " plot " + mcap() + " --robot 2 --out " + one.string(), &out), 0) << out;
  EXPECT_EQ(slurp(one / "series.dat"), d2) << "plot --robot 2 draws arm 2";
  EXPECT_NE(sh(kBin + " plot " + mcap() + " --robot 5 --out " + (*dir_ / "plot5").string(), &out), 0);
  EXPECT_NE(out.find("no samples of robot 5"), std::string::npos) << out;
}

TEST_F(TwoArmRecording, ViewWritesOnePagePerArmAndOneArmsPageWithRobot) {
  const fs::path all = *dir_ / "view", one = *dir_ / "view1";
  std::string out;
  ASSERT_EQ(sh(kBin + " view " + mcap() + " --out " + all.string(), &out), 0) << out;
  const std::string p1 = slurp(all / "arm1" / "index.html"), p2 = slurp(all / "arm2" / "index.html");
  ASSERT_FALSE(p1.empty()) << out;
  ASSERT_FALSE(p2.empty()) << out;
  EXPECT_FALSE(fs::exists(all / "index.html")) << "no mixed page beside the arms'";
  EXPECT_NE(p1, p2);
  EXPECT_NE(p2.find("<title>Foresight run, arm 2"), std::string::npos);
  ASSERT_EQ(sh(kBin + " view " + mcap() + " --robot 1 --out " + one.string(), &out), 0) << out;
  EXPECT_EQ(slurp(one / "index.html"), p1) << "view --robot 1 is arm 1's page";
}

TEST_F(TwoArmRecording, OptimalityRefusesTheMixedRecordingAndJudgesOneArmWithRobot) {
  std::string out;
  const std::string common = " --every 100 --no-plot --quiet";
  EXPECT_NE(sh(kBin + " optimality " + mcap() + common + " --out " + (*dir_ / "opt").string(), &out), 0) << out;
  EXPECT_NE(out.find("2 arms (robots 1, 2)"), std::string::npos) << out;
  EXPECT_NE(out.find("--robot"), std::string::npos) << out;
  ASSERT_EQ(sh(kBin + " optimality " + mcap() + common + " --robot 2 --out " + (*dir_ / "opt2").string(), &out), 0)
      << out;
  std::istringstream csv(slurp(*dir_ / "opt2" / "optimality.csv"));
  std::string line;
  std::getline(csv, line);
  size_t rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, static_cast<size_t>(kSteps / 100 + 1)) << "steps 0, 100, ..., 500 of arm 2, each once";
  EXPECT_NE(slurp(*dir_ / "opt2" / "optimality.md").find(", arm 2"), std::string::npos);
}
