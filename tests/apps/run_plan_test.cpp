// `foresight run`'s plan (apps/run_plan.h): pure, so the same options give the same files; the plant
// is the scenario's (plant_config_for) made true by the offsets under test; each arm's components
// are named and configured for its robot; --plant gateway puts the emulated robot behind the
// gateway; --realtime gives the table's priorities; options that cannot run are refused.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "component_kinds.h"
#include "config.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"
#include "run_plan.h"

namespace foresight {
namespace {

config::DdsConfig domain(uint32_t id) {
  config::DdsConfig d;
  d.set_domain_id(id);
  return d;
}

RunOptions options() {
  RunOptions o;
  o.out_dir = "runs/plan";
  o.domain_id = 7;
  return o;
}

std::map<std::string, std::string> files_of(const RunPlan& p) { return {p.files.begin(), p.files.end()}; }

TEST(RunPlan, IsPureTheSameOptionsGiveTheSameFiles) {
  const RunPlan a = plan_run(options(), thesis_scenario(), domain(7));
  const RunPlan b = plan_run(options(), thesis_scenario(), domain(7));
  ASSERT_EQ(a.files.size(), b.files.size());
  for (size_t i = 0; i < a.files.size(); ++i) {
    EXPECT_EQ(a.files[i].first, b.files[i].first);
    EXPECT_EQ(a.files[i].second, b.files[i].second) << a.files[i].first;
  }
  const auto f = files_of(a);
  for (const char* name : {"launch.textproto", "plant.textproto", "planner.textproto", "controller.textproto",
                           "scenario.textproto", "force.textproto", "rls.textproto", "recorder.textproto"})
    EXPECT_TRUE(f.count(name)) << name;
  EXPECT_EQ(f.at("launch.textproto"), to_text(a.launch));
  EXPECT_EQ(a.steps, 8000u);  // the thesis scenario's 8 s at 1 ms
  EXPECT_TRUE(a.record);
  EXPECT_TRUE(a.with_rls);
  EXPECT_TRUE(a.truth);
}

TEST(RunPlan, ThePlantIsTheScenariosMadeTrueByTheOffsetsUnderTest) {
  RunOptions o = options();
  o.wall_offset_m = 0.001;
  o.stiffness_scale = 2.0;
  const config::Scenario sc = thesis_scenario();
  const RunPlan p = plan_run(o, sc, domain(7));
  const config::PlantConfig want = plant_config_for(sc, PlantVariant{0.001, 2.0});
  EXPECT_EQ(p.plant.environment().wall_x_m(), sc.environment().wall_x_m() + 0.001);
  EXPECT_EQ(p.plant.environment().stiffness_n_m(), 2.0 * sc.environment().stiffness_n_m());
  EXPECT_EQ(to_text(p.plant.environment()), to_text(want.environment()));
  EXPECT_EQ(to_text(p.plant.friction()), to_text(want.friction()));
  EXPECT_EQ(p.plant.start_tip_m(0), sc.start_m(0));
  // The controller believes the scenario's wall, not the true one.
  config::ControllerConfig ctrl;
  merge_text("controller.textproto", files_of(p).at("controller.textproto"), &ctrl);
  EXPECT_EQ(ctrl.model_environment().wall_x_m(), sc.environment().wall_x_m());
}

TEST(RunPlan, EachArmHasItsFolderItsRobotIdAndItsNamedComponents) {
  RunOptions o = options();
  o.arms = 3;
  const RunPlan p = plan_run(o, thesis_scenario(), domain(7));
  ASSERT_EQ(p.arm_dirs, (std::vector<std::string>{"arm1/", "arm2/", "arm3/"}));
  const auto f = files_of(p);
  std::set<std::string> names;
  for (const auto& c : p.launch.component()) names.insert(c.name());
  for (uint32_t r = 1; r <= 3; ++r) {
    config::PlantConfig plant;
    merge_text("plant", f.at("arm" + std::to_string(r) + "/plant.textproto"), &plant);
    EXPECT_EQ(plant.runtime().robot_id(), r);
    EXPECT_GE(plant.runtime().start_timeout_s(), 30.0);  // several arms start one after another
    for (const char* role : {"plant", "planner", "controller", "force", "rls"})
      EXPECT_TRUE(names.count(std::string(role) + "@" + std::to_string(r))) << role << "@" << r;
  }
  EXPECT_TRUE(f.count("scenario.textproto"));  // beside launch.textproto too
}

TEST(RunPlan, TheGatewayRunsTheEmulatedRobotAndRealTimeGivesTheTablesPriorities) {
  RunOptions o = options();
  o.plant_kind = "gateway";
  o.realtime = true;
  const RunPlan p = plan_run(o, thesis_scenario(), domain(7));
  EXPECT_FALSE(p.truth);
  std::map<std::string, config::ComponentLaunch> by_kind;
  for (const auto& c : p.launch.component()) by_kind[c.kind()] = c;
  ASSERT_TRUE(by_kind.count("emulator"));
  ASSERT_TRUE(by_kind.count("gateway"));
  EXPECT_FALSE(by_kind.count("plant"));
  for (const auto& [kind, c] : by_kind)
    EXPECT_EQ(c.realtime().fifo_priority(), realtime_plan(kind).fifo_priority()) << kind;
  config::GatewayConfig gw;
  config::EmulatorConfig emu;
  merge_text("gateway", files_of(p).at("gateway.textproto"), &gw);
  merge_text("emulator", files_of(p).at("emulator.textproto"), &emu);
  EXPECT_EQ(gw.robot_address(), "127.0.0.1:" + std::to_string(emu.listen_port()));
  EXPECT_EQ(gw.runtime().clock(), config::REALTIME);
  EXPECT_FALSE(emu.lockstep());
  o.realtime_settings = false;
  const RunPlan normal = plan_run(o, thesis_scenario(), domain(7));
  for (const auto& c : normal.launch.component()) EXPECT_EQ(c.realtime().fifo_priority(), 0u) << c.kind();
}

TEST(RunPlan, OptionsThatCannotRunAreRefusedSayingWhich) {
  RunOptions o = options();
  o.plant_kind = "robot";
  EXPECT_THROW(plan_run(o, thesis_scenario(), domain(7)), std::invalid_argument);
  o = options();
  o.arms = 2;
  o.security_dir = "/keys";
  EXPECT_THROW(check_run_options(o), std::invalid_argument);
  o = options();
  o.arms = 30;  // 30 arms of 5 processes and a recorder: more than fit on one host's domain
  try {
    plan_run(o, thesis_scenario(), domain(7));
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fit on one host"), std::string::npos) << e.what();
  }
  o = options();
  o.plant_overrides = "environment { stiffness_n_m: -1 }";
  try {
    plan_run(o, thesis_scenario(), domain(7));
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--plant-set:1:15: field 'environment.stiffness_n_m' must be in [1, 1e+09]"),
              std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace foresight
