// Refusing bad input before anything starts (issue 14): the checks `foresight run`, `launch` and
// `config --check` share (apps/component_kinds.h check_file, planner/planner_config.h load_scenario),
// and a fixed-seed randomized sweep of mutated files that are each accepted or refused naming the file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "config.h"
#include "component_kinds.h"
#include "launch_config.h"
#include "mpc/controller_config.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"

namespace foresight {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir() {
  const fs::path d = fs::temp_directory_path() / ("foresight_check_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = scratch_dir() / name;
  std::ofstream(p) << text;
  return p;
}

// The message of the ConfigError `f` throws; fails the test if it throws nothing or something else.
template <typename F>
std::string refusal(F f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a ConfigError: " << e.what();
    return "";
  }
  ADD_FAILURE() << "accepted";
  return "";
}

const char* kThesisSegments =
    "segment { t_end_s: 1 to_m: [0.30, 0.10] }\n"
    "segment { t_end_s: 2 to_m: [0.395, -0.05] contact_expected: true }\n"
    "segment { t_end_s: 3 force_n: 10 contact_expected: true }\n"
    "segment { t_end_s: 4 to_m: [0.30, 0.10] }\n";

TEST(ScenarioCheck, ThesisScenarioAndItsFileAreAccepted) {
  EXPECT_NO_THROW(validate(thesis_scenario(), default_arm(), nullptr));
  const fs::path p = write("ok.textproto", kThesisSegments);
  const config::Scenario s = load_scenario(p.string(), default_arm());
  EXPECT_EQ(s.segment_size(), 4);  // the file's segments only, none of the thesis's
  // The checked-in scenario file is accepted as it stands.
  EXPECT_NO_THROW(load_scenario(std::string(FORESIGHT_SOURCE_DIR) + "/planner/scenarios/thesis.textproto", default_arm()));
}

TEST(ScenarioCheck, WallInsideTheStartPoseIsRefusedAtItsLine) {
  const fs::path p = write("wall.textproto", std::string("environment { wall_x_m: 0.25 }\nstart_m: [0.30, 0.10]\n") +
                                                 "segment { t_end_s: 1 to_m: [0.20, 0.10] }\n");
  const std::string m = refusal([&] { load_scenario(p.string(), default_arm()); });
  EXPECT_NE(m.find(p.string() + ":2:"), std::string::npos) << m;
  EXPECT_NE(m.find("start inside the wall"), std::string::npos) << m;
}

TEST(ScenarioCheck, FreeSegmentInTheWallIsRefusedButTheThesisApproachIsNot) {
  const fs::path p = write("free.textproto", "segment { t_end_s: 1 to_m: [0.30, 0.10] }\n"
                                             "segment { t_end_s: 2 to_m: [0.395, 0.0] }\n");
  const std::string m = refusal([&] { load_scenario(p.string(), default_arm()); });
  EXPECT_NE(m.find(p.string() + ":2:"), std::string::npos) << m;
  EXPECT_NE(m.find("requests no force"), std::string::npos) << m;
  // Pressing deeper than kMaxPressDepthM past the contact point is refused too.
  const fs::path q = write("deep.textproto", "segment { t_end_s: 1 to_m: [0.45, 0.0] force_n: 10 contact_expected: true }\n");
  EXPECT_NE(refusal([&] { load_scenario(q.string(), default_arm()); }).find("past the contact point"), std::string::npos);
}

TEST(ScenarioCheck, NanTargetAndTargetOutOfReachAreRefused) {
  const fs::path nan = write("nan.textproto", "segment { t_end_s: 1 to_m: [nan, 0.1] }\n");
  const std::string a = refusal([&] { load_scenario(nan.string(), default_arm()); });
  EXPECT_NE(a.find(nan.string() + ":1:"), std::string::npos) << a;
  EXPECT_NE(a.find("finite"), std::string::npos) << a;
  const fs::path far = write("far.textproto", "segment { t_end_s: 1 to_m: [0.30, 0.10] }\n"
                                              "segment { t_end_s: 2 to_m: [-0.5, 0.9] }\n");
  const std::string b = refusal([&] { load_scenario(far.string(), default_arm()); });
  EXPECT_NE(b.find(far.string() + ":2:"), std::string::npos) << b;
  EXPECT_NE(b.find("beyond the arm's reach"), std::string::npos) << b;
  const fs::path back = write("back.textproto", "segment { t_end_s: 1 to_m: [0.30, 0.10] }\n"
                                                "segment { t_end_s: 1 to_m: [0.30, 0.0] }\n");
  EXPECT_NE(refusal([&] { load_scenario(back.string(), default_arm()); }).find("not after the previous end"),
            std::string::npos);
}

TEST(ScenarioCheck, EmptyFileFileWithoutSegmentsAndDirectoryAreRefusedNamingThem) {
  const fs::path empty = write("empty.textproto", "");
  EXPECT_NE(refusal([&] { load_scenario(empty.string(), default_arm()); }).find(empty.string()), std::string::npos);
  const fs::path none = write("none.textproto", "start_m: [0.3, 0.1]\n");
  const std::string m = refusal([&] { load_scenario(none.string(), default_arm()); });
  EXPECT_NE(m.find(none.string()), std::string::npos) << m;
  EXPECT_NE(m.find("segment"), std::string::npos) << m;
  const std::string d = refusal([&] { load_scenario(scratch_dir().string(), default_arm()); });
  EXPECT_NE(d.find("is a directory"), std::string::npos) << d;
  EXPECT_NE(refusal([&] { check_file("plant", scratch_dir().string()); }).find("is a directory"), std::string::npos);
  EXPECT_NE(refusal([&] { check_file("scenario", (scratch_dir() / "absent.textproto").string()); }).find("cannot be read"),
            std::string::npos);
}

TEST(ConfigCheck, NotFiniteIsSaidSoRatherThanOutOfRange) {
  const fs::path p = write("inf.textproto", "runtime {\n  duration_s: inf\n}\nenvironment { restitution: nan }\n");
  const std::string m = refusal([&] { check_file("plant", p.string()); });
  EXPECT_NE(m.find(p.string() + ":2:3: field 'runtime.duration_s' must be finite"), std::string::npos) << m;
  EXPECT_EQ(m.find("must be > 0"), std::string::npos) << m;
  EXPECT_NE(m.find("'environment.restitution' must be finite"), std::string::npos) << m;
}

TEST(ConfigCheck, StartOutOfReachAndMissingScenarioFileAreRefusedAtCheckTime) {
  const fs::path p = write("far_plant.textproto", "start_tip_m: [2.0, 0]\n");
  const std::string a = refusal([&] { check_file("plant", p.string()); });
  EXPECT_NE(a.find(p.string() + ":1:"), std::string::npos) << a;
  EXPECT_NE(a.find("reach"), std::string::npos) << a;
  const fs::path q = write("planner.textproto", "runtime { duration_s: 4 }\nscenario_file: \"no_such.textproto\"\n");
  const std::string b = refusal([&] { check_file("planner", q.string()); });
  EXPECT_NE(b.find(q.string() + ":2:"), std::string::npos) << b;
  EXPECT_NE(b.find("no_such.textproto: cannot be read"), std::string::npos) << b;
}

TEST(ConfigCheck, NanInfAndNegativeControllerGainsAndTolerancesAreRefused) {
  for (const char* text : {"stiffness { kp_n_m: [nan, 100] }", "stiffness { kd_n_s_m: [-1, 1] }",
                           "empi { tolerance: -1e-6 }", "empi { gamma_x: inf }", "bfgs { tolerance: nan }",
                           "impedance { force_ki: -2 }", "hybrid { force_kp: inf }", "model { theta: [0.8, 0.1, nan, 4, 0] }"}) {
    config::ControllerConfig k = default_controller("empi");
    ConfigSource src("--controller-set", text);
    merge_text(src.file(), src.text(), &k, &src);
    const std::string m = refusal([&] { validate(k, &src); });
    EXPECT_NE(m.find("--controller-set:1:"), std::string::npos) << text << ": " << m;
  }
}

TEST(ConfigCheck, GatewayAndEmulatorFilesAreCheckedLikeEveryOther) {
  // A NaN in a gateway file is refused at its line and column (config --check used to pass it).
  const fs::path g = write("gateway.textproto", "robot_address: \"127.0.0.1:15000\"\nwall_x_m: nan\n");
  const std::string a = refusal([&] { check_file("gateway", g.string()); });
  EXPECT_NE(a.find(g.string() + ":2:1: field 'wall_x_m' must be finite"), std::string::npos) << a;
  const fs::path port = write("gateway_port.textproto", "robot_address: \"127.0.0.1\"\n");
  EXPECT_NE(refusal([&] { check_file("gateway", port.string()); }).find(port.string() + ":1:1: field 'robot_address'"),
            std::string::npos);
  // The emulator's own fields, and its plant's.
  const fs::path e = write("emulator.textproto", "listen_port: 15000\nfaults {\n  lost: 1.5\n}\n");
  const std::string b = refusal([&] { check_file("emulator", e.string()); });
  EXPECT_NE(b.find(e.string() + ":3:3: field 'faults.lost'"), std::string::npos) << b;
  const fs::path ep = write("emulator_plant.textproto", "plant {\n  runtime {\n    duration_s: -1\n  }\n}\n");
  const std::string c = refusal([&] { check_file("emulator", ep.string()); });
  EXPECT_NE(c.find(ep.string()), std::string::npos) << c;
  EXPECT_NE(c.find("duration_s"), std::string::npos) << c;
  // And a launch file's gateway and emulator files before anything starts.
  const fs::path l = write("launch_gw.textproto", "component { kind: \"emulator\" config: \"emulator.textproto\" }\n"
                                                  "component { kind: \"gateway\" config: \"gateway.textproto\" }\n");
  const std::string d = refusal([&] { check_file("launch", l.string()); });
  EXPECT_NE(d.find(e.string() + ":3:3: field 'faults.lost'"), std::string::npos) << d;  // the first refused
}

TEST(LaunchCheck, DuplicateComponentNamesAreRefusedWithBothNumbers) {
  const fs::path p = write("launch.textproto", "component { kind: \"plant\" }\ncomponent { kind: \"controller\" }\n"
                                               "component { kind: \"gateway\" }\n");
  const std::string m = refusal([&] { check_file("launch", p.string()); });
  EXPECT_NE(m.find("numbers 0 and 2 are both named 'plant'"), std::string::npos) << m;
}

TEST(LaunchCheck, ComponentConfigurationsAreCheckedBeforeAnyStarts) {
  write("bad_ctrl.textproto", "stiffness { kp_n_m: [-5, 100] }\n");
  const fs::path p = write("launch2.textproto", "component { kind: \"controller\" config: \"bad_ctrl.textproto\" }\n");
  const std::string m = refusal([&] { check_file("launch", p.string()); });
  EXPECT_NE(m.find("bad_ctrl.textproto:1:"), std::string::npos) << m;
}

// ------------------------------------------------------------------------------- randomized sweep

// One random edit of a configuration text: a number replaced by a hostile one, a character
// deleted, duplicated or replaced, a line dropped or doubled, or the text cut short.
std::string mutate(const std::string& text, std::mt19937_64& rng) {
  static const std::vector<std::string> kNumbers = {"nan", "inf", "-inf", "-1", "0", "1e308", "-0.5", "2.0",
                                                    "0.395", "1e-300", "4294967296", "-2147483649", "0x10"};
  std::string t = text;
  auto pick = [&](size_t n) { return static_cast<size_t>(rng() % std::max<size_t>(n, 1)); };
  switch (rng() % 7) {
    case 0:
    case 1: {  // a number replaced
      std::vector<std::pair<size_t, size_t>> nums;
      for (size_t i = 0; i < t.size();) {
        if ((std::isdigit(static_cast<unsigned char>(t[i])) || t[i] == '-') && (i == 0 || !std::isalnum(static_cast<unsigned char>(t[i - 1])))) {
          size_t j = i + 1;
          while (j < t.size() && (std::isalnum(static_cast<unsigned char>(t[j])) || t[j] == '.' || t[j] == '-' || t[j] == '+')) ++j;
          nums.emplace_back(i, j - i);
          i = j;
        } else {
          ++i;
        }
      }
      if (nums.empty()) break;
      const auto [at, len] = nums[pick(nums.size())];
      t.replace(at, len, kNumbers[pick(kNumbers.size())]);
      break;
    }
    case 2: if (!t.empty()) t.erase(pick(t.size()), 1); break;
    case 3: if (!t.empty()) { const size_t i = pick(t.size()); t.insert(i, 1, t[i]); } break;
    case 4: if (!t.empty()) t[pick(t.size())] = "{}[]:,\"x0 \n#"[pick(12)]; break;
    case 5: {  // a line dropped or doubled
      std::vector<size_t> starts = {0};
      for (size_t i = 0; i + 1 < t.size(); ++i) if (t[i] == '\n') starts.push_back(i + 1);
      const size_t k = pick(starts.size());
      const size_t b = starts[k], e = k + 1 < starts.size() ? starts[k + 1] : t.size();
      const std::string line = t.substr(b, e - b);
      if (rng() % 2) t.erase(b, e - b); else t.insert(b, line);
      break;
    }
    default: t.resize(pick(t.size() + 1)); break;
  }
  return t;
}

TEST(RandomizedConfigFiles, EachMutantIsAcceptedOrRefusedNamingTheFile) {
  std::mt19937_64 rng(14);  // fixed seed: the same cases every run
  const std::vector<std::pair<std::string, std::string>> bases = {
      {"scenario", std::string("start_m: [0.30, 0.10]\nenvironment {\n  wall_x_m: 0.4\n  tip_radius_m: 0.01\n}\n") + kThesisSegments},
      {"plant", "runtime {\n  duration_s: 4\n  control_period_s: 0.001\n}\nstart_tip_m: [0.3, 0.1]\n"
                "environment {\n  stiffness_n_m: 5e4\n  restitution: 0.5\n}\nintegrator {\n  step_s: 0.0005\n}\n"},
      {"controller", "kind: \"empi\"\nstiffness {\n  kp_n_m: [2000, 2000]\n  kd_n_s_m: [60, 60]\n}\n"
                     "empi {\n  horizon_s: 0.05\n  step_s: 0.005\n  tolerance: 1e-6\n  gamma_x: 1\n}\ntorque_limit_nm: [90, 10]\n"},
      {"planner", "runtime {\n  duration_s: 4\n}\nhorizon_samples: 161\nsample_period_s: 0.0005\n"},
      {"launch", "timeout_s: 60\ncomponent {\n  kind: \"plant\"\n}\ncomponent {\n  kind: \"planner\"\n  name: \"p2\"\n}\n"}};
  int accepted = 0, refused = 0;
  const int kCases = 4000;
  for (int i = 0; i < kCases; ++i) {
    const auto& [kind, base] = bases[static_cast<size_t>(i) % bases.size()];
    std::string text = mutate(base, rng);
    if (rng() % 3 == 0) text = mutate(text, rng);  // sometimes two edits
    const fs::path p = write("mutant_" + kind + ".textproto", text);
    try {
      check_file(kind, p.string());
      ++accepted;
      if (kind == "scenario") {  // what is accepted is safe to run
        const config::Scenario s = load_scenario(p.string(), default_arm());
        ASSERT_GE(s.segment_size(), 1) << text;
        for (const auto& g : s.segment())
          for (double v : g.to_m()) ASSERT_TRUE(std::isfinite(v)) << text;
        ASSERT_LT(s.start_m(0) + s.environment().tip_radius_m(), s.environment().wall_x_m()) << text;
      }
    } catch (const ConfigError& e) {
      ++refused;
      ASSERT_NE(std::string(e.what()).find(p.string()), std::string::npos)
          << "case " << i << " (" << kind << "): the refusal does not name the file:\n" << e.what() << "\ntext:\n" << text;
    } catch (const std::exception& e) {
      FAIL() << "case " << i << " (" << kind << "): not a ConfigError: " << e.what() << "\ntext:\n" << text;
    }
  }
  // Both outcomes occur: the sweep exercises the checks, not only the parser.
  EXPECT_GT(accepted, kCases / 20);
  EXPECT_GT(refused, kCases / 5);
  fs::remove_all(scratch_dir());
}

}  // namespace
}  // namespace foresight
