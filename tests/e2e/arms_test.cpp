// Many arms on one domain (issue 11): `foresight run --arms 3` runs three independent arms (robot ids
// 1..3), each its own plant, planner, force and RLS estimators and controller processes, on one DDS
// domain. In lockstep the arms are independent, so each arm's commands and measures must equal a
// single-arm run's of the same configuration bit for bit, and no arm may see another's samples.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;

using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;
// Through the impact just before 3 s: free motion, the impact and the first of the force hold.
const std::string kShort = " --plant-set 'runtime { duration_s: 3.2 }'";

fs::path tmpdir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("foresight_arms_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// measures.json without the compute-time percentiles (wall-clock figures, never repeatable).
nlohmann::json deterministic(nlohmann::json m) {
  m.erase("step_us_p50");
  m.erase("step_us_p99");
  return m;
}

// The rows of an exported topic CSV, by robot id, without the robot id column; the header apart.
std::map<std::string, std::vector<std::string>> rows_by_robot(const fs::path& csv) {
  std::istringstream in(slurp(csv));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("log_time_ns,robot_id,", 0), 0u) << csv << ": " << line;
  std::map<std::string, std::vector<std::string>> out;
  while (std::getline(in, line)) {
    const size_t a = line.find(','), b = line.find(',', a + 1);
    out[line.substr(a + 1, b - a - 1)].push_back(line.substr(0, a) + line.substr(b));
  }
  return out;
}

TEST(ManyArms, EachOfThreeArmsEqualsTheSingleArmRunAndSeesNoOtherArm) {
  const fs::path one = tmpdir("one"), three = tmpdir("three");
  std::string log1, log3;
  ASSERT_EQ(sh(kBin + " run --quiet --domain 48 --out " + one.string() + kShort, &log1), 0) << log1;
  ASSERT_EQ(sh(kBin + " run --quiet --arms 3 --domain 49 --out " + three.string() + kShort, &log3), 0) << log3;

  const auto single = nlohmann::json::parse(slurp(one / "measures.json"));
  ASSERT_TRUE(single.at("complete").get<bool>()) << single.dump(2);
  ASSERT_FALSE(single.at("impact_peak_n").is_null()) << "the short run must reach the wall: " << single.dump(2);
  const std::string commands = slurp(one / "commands.csv");
  ASSERT_GT(commands.size(), 3000u * 20);

  const auto all = nlohmann::json::parse(slurp(three / "measures.json"));
  ASSERT_TRUE(all.at("complete").get<bool>()) << all.dump(2);
  EXPECT_EQ(all.at("arm_count"), 3);
  EXPECT_EQ(all.at("lost_samples"), 0);
  ASSERT_EQ(all.at("arms").size(), 3u);
  for (int r = 1; r <= 3; ++r) {
    const fs::path arm = three / ("arm" + std::to_string(r));
    SCOPED_TRACE("arm " + std::to_string(r));
    EXPECT_EQ(slurp(arm / "commands.csv"), commands) << "arm " << r << "'s commands differ from the single arm's";
    const auto m = nlohmann::json::parse(slurp(arm / "measures.json"));
    EXPECT_EQ(deterministic(m), deterministic(single));
    nlohmann::json entry = all.at("arms").at(static_cast<size_t>(r - 1));
    EXPECT_EQ(entry.at("robot_id"), r);
    entry.erase("robot_id");
    EXPECT_EQ(deterministic(entry), deterministic(single));
    // Each arm's configuration is the single arm's but for its robot id.
    EXPECT_NE(slurp(arm / "plant.textproto").find("robot_id: " + std::to_string(r)), std::string::npos);
  }

  // No component was reached by another arm's samples (each reader drops them on arrival), and no
  // one-writer check took another arm's writers for a second writer.
  EXPECT_EQ(log3.find("samples of other robots"), std::string::npos) << log3;
  EXPECT_EQ(log3.find("writers for robot"), std::string::npos) << log3;

  // The recording holds every arm's topics, each arm's exactly the single arm's recording's.
  std::string out;
  ASSERT_EQ(sh(kBin + " export " + (one / "run.mcap").string() + " --csv " + (one / "csv").string(), &out), 0) << out;
  ASSERT_EQ(sh(kBin + " export " + (three / "run.mcap").string() + " --csv " + (three / "csv").string(), &out), 0) << out;
  for (const char* topic : {"joint_torque_command", "joint_state", "plant_truth", "filtered_wrench", "reference"}) {
    SCOPED_TRACE(topic);
    const auto a = rows_by_robot(one / "csv" / (std::string(topic) + ".csv"));
    const auto b = rows_by_robot(three / "csv" / (std::string(topic) + ".csv"));
    ASSERT_EQ(a.size(), 1u);
    ASSERT_EQ(b.size(), 3u);
    for (const char* r : {"1", "2", "3"}) {
      ASSERT_TRUE(b.count(r)) << "robot " << r << " is missing from the recording";
      EXPECT_EQ(b.at(r), a.at("1")) << "robot " << r << "'s " << topic << " differs from the single arm's";
    }
  }
  // `foresight measure --robot R` measures one arm of the recording: the single arm's recording's measures.
  std::string m1, m3;
  ASSERT_EQ(sh(kBin + " measure " + (one / "run.mcap").string(), &m1, false), 0) << m1;
  ASSERT_EQ(sh(kBin + " measure " + (three / "run.mcap").string() + " --robot 3", &m3, false), 0) << m3;
  EXPECT_EQ(deterministic(nlohmann::json::parse(m3)), deterministic(nlohmann::json::parse(m1)));
  ASSERT_EQ(sh(kBin + " info " + (three / "run.mcap").string(), &out), 0) << out;
  EXPECT_NE(out.find("recorder counted 0"), std::string::npos) << out;

  // launch.textproto names each arm's components ROLE@R and passes the launcher's checks.
  const std::string launch = slurp(three / "launch.textproto");
  for (const char* name : {"plant@1", "controller@2", "force@3", "rls@3", "planner@2"})
    EXPECT_NE(launch.find(std::string("\"") + name + "\""), std::string::npos) << name << " in\n" << launch;
  ASSERT_EQ(sh(kBin + " config --check " + (three / "launch.textproto").string() + " --kind launch", &out), 0) << out;
  fs::remove_all(one);
  fs::remove_all(three);
}

TEST(ManyArms, ABadArmCountIsRefusedBeforeAnythingStarts) {
  const fs::path d = tmpdir("bad");
  std::string log;
  EXPECT_NE(sh(kBin + " run --quiet --arms 0 --domain 48 --out " + d.string(), &log), 0) << log;
  EXPECT_NE(log.find("--arms"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d / "launch.textproto"));
  fs::remove_all(d);
}

}  // namespace
