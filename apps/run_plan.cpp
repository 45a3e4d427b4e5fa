#include "run_plan.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <tuple>

#include "component_kinds.h"
#include "config.h"
#include "estimator/estimator_config.h"
#include "gateway/gateway_config.h"
#include "launch_config.h"
#include "mpc/controller.h"
#include "mpc/controller_config.h"
#include "planner/planner_config.h"
#include "planner/trajectory.h"
#include "plant/plant_config.h"
#include "recorder_config.h"
#include "runtime.h"

namespace foresight {

namespace fs = std::filesystem;

void check_run_options(const RunOptions& o) {
  if (o.arms < 1 || o.arms > kMaxArms)
    throw std::invalid_argument("--arms must be in [1, " + std::to_string(kMaxArms) + "] (got " + std::to_string(o.arms) + ")");
  // The security folder's permissions grant the default partition only, which robot 1 alone uses.
  if (o.arms > 1 && !o.security_dir.empty())
    throw std::invalid_argument("--security with --arms " + std::to_string(o.arms) +
                                ": the permissions grant the default DDS partition only (robot 1's); one arm a secured run");
  const std::vector<std::string> kinds = mpc::controller_kind_names();
  if (std::find(kinds.begin(), kinds.end(), o.controller) == kinds.end()) {
    std::string names;
    for (const auto& k : kinds) names += (names.empty() ? "" : ", ") + k;
    throw std::invalid_argument("--controller " + o.controller + ": no such controller kind (one of " + names + ")");
  }
  if (o.plant_kind != "plant" && o.plant_kind != "gateway")
    throw std::invalid_argument("--plant must be plant or gateway (got '" + o.plant_kind + "')");
  if (o.compose != "none" && o.compose != "loop" && o.compose != "all")
    throw std::invalid_argument("--compose must be none, loop or all (got '" + o.compose + "')");
  if (o.compose != "none" && !o.security_dir.empty())
    throw std::invalid_argument("--compose " + o.compose + " with --security: DDS Security gives each component its own "
                                "identity, and a composed process has one (--compose none)");
}

namespace {
// Whether `kind` runs in the arm's composed process under `compose` (none, loop, all).
bool composed(const std::string& compose, const std::string& kind) {
  if (compose == "none") return false;
  if (kind == "plant" || kind == "gateway" || kind == "force" || kind == "controller") return true;
  return compose == "all" && (kind == "planner" || kind == "rls");
}

// The gateway of arm `robot` in front of the emulated robot: the plant's runtime and wait list, the
// run's DDS, UDP ports from the run's DDS domain (two per domain, 500 apart per arm, so that runs on
// other domains never share one), then the --plant-set fields that are the gateway's
// (`gateway_set`). Throws ConfigError with the field's place for ports the emulator cannot serve.
config::GatewayConfig gateway_config_for(const config::PlantConfig& p, const config::DdsConfig& dds, uint32_t robot,
                                         const std::string& gateway_set, uint32_t n_arms) {
  const uint32_t port = 20000 + 2 * dds.domain_id() + 500 * (robot - 1);
  config::GatewayConfig gw = default_gateway();
  *gw.mutable_runtime() = p.runtime();
  *gw.mutable_dds() = dds;
  gw.set_robot_address("127.0.0.1:" + std::to_string(port));
  gw.set_listen_port(port + 1);
  *gw.mutable_wait_for() = p.wait_for();
  ConfigSource src("--plant-set", gateway_set);
  if (gateway_set.find_first_not_of(" \t\n") == std::string::npos) {
    validate(gw, nullptr);
    return gw;
  }
  config::GatewayConfig given;  // what the text names, to know which ports it sets
  merge_text("--plant-set", gateway_set, &given);
  merge_text("--plant-set", gateway_set, &gw, &src);
  Checker c(gw, &src);
  const bool ports = given.listen_port() != 0 || !given.robot_address().empty();
  if (ports && n_arms > 1)
    c.fail(given.listen_port() != 0 ? "listen_port" : "robot_address",
           "sets one arm's port, but the run has " + std::to_string(n_arms) + " arms (each takes its own from the domain)");
  const std::string& a = gw.robot_address();
  if (a.rfind("127.0.0.1:", 0) != 0)
    c.fail("robot_address", "must be 127.0.0.1:PORT in a run: the emulated robot listens on loopback (got '" + a + "')");
  if (gw.listen_port() == 0)
    c.fail("listen_port", "must be a port in [1, 65535] in a run: the emulated robot sends to it (got 0)");
  if (a == "127.0.0.1:" + std::to_string(gw.listen_port()))
    c.fail("listen_port", "is robot_address's port too (" + a + "): the gateway and the robot need one each");
  c.throw_if_any();
  validate(gw, &src);
  return gw;
}

}  // namespace

RunPlan plan_run(const RunOptions& o, const config::Scenario& sc, const config::DdsConfig& dds) {
  check_run_options(o);
  RunPlan plan;
  plan.dds = dds;
  const uint32_t n_arms = o.arms;
  double duration = planner::planned_duration_s(default_planner(), sc);  // the guarded approach included

  // Plant: the scenario's environment, made "true" by the offsets under test.
  config::PlantConfig plant = plant_config_for(sc, PlantVariant{o.wall_offset_m, o.stiffness_scale});
  *plant.mutable_dds() = dds;
  if (o.realtime) plant.mutable_runtime()->set_clock(config::REALTIME);
  plant.mutable_runtime()->set_duration_s(duration);
  plant.clear_wait_for();
  // The run's own monitor is awaited through a command-line argument only (run_monitor.cpp), so that
  // `foresight launch DIR/launch.textproto` replays the run without it.
  for (const char* c : {"planner", "controller"}) plant.add_wait_for(c);
  plan.record = o.record && find_component_kind("recorder") != nullptr;
  if (plan.record) plant.add_wait_for("recorder");
  if (o.with_estimators) plant.add_wait_for("force");
  plan.with_rls = o.with_rls || o.with_estimators;  // both estimators run beside the loop
  if (plan.with_rls) plant.add_wait_for("rls");
  if (o.with_nlp) plant.add_wait_for("nlp");
  // With --plant gateway, a --plant-set field the gateway has and the plant has not (listen_port,
  // robot_address, the watchdog's, ...) is the gateway's; every other one the plant's.
  std::string plant_set = o.plant_overrides, gateway_set;
  if (o.plant_kind == "gateway")
    std::tie(plant_set, gateway_set) = split_fields(o.plant_overrides, [](const std::string& name) {
      return config::PlantConfig::descriptor()->FindFieldByName(name) ||
             !config::GatewayConfig::descriptor()->FindFieldByName(name);
    });
  ConfigSource plant_src("--plant-set", plant_set);
  if (!o.plant_overrides.empty()) merge_text("--plant-set", plant_set, &plant, &plant_src);
  validate(plant, o.plant_overrides.empty() ? nullptr : &plant_src);
  validate(sc, plant.arm(), nullptr);  // the arm a --plant-set gives must reach the scenario too
  duration = plant.runtime().duration_s();  // a --plant-set may change the run's length
  // Several arms start one after another (run_monitor.cpp), and each plant waits until all have.
  if (n_arms > 1) plant.mutable_runtime()->set_start_timeout_s(std::max(plant.runtime().start_timeout_s(), 10.0 * n_arms));
  // Every component knows the run's length: the RLS leaves the plant's final state out.
  auto same_run = [&](config::RuntimeConfig* rt) {
    rt->set_duration_s(duration);
    if (o.realtime) rt->set_clock(config::REALTIME);
  };

  config::PlannerConfig planner = default_planner();
  *planner.mutable_dds() = dds;
  planner.mutable_runtime()->set_duration_s(duration);
  if (o.realtime) planner.mutable_runtime()->set_clock(config::REALTIME);
  planner.clear_scenario();
  planner.set_scenario_file("scenario.textproto");
  ConfigSource planner_src("--planner-set", o.planner_overrides);
  if (!o.planner_overrides.empty()) merge_text("--planner-set", o.planner_overrides, &planner, &planner_src);
  validate(planner, o.planner_overrides.empty() ? nullptr : &planner_src);

  config::ControllerConfig ctrl = default_controller(o.controller);
  *ctrl.mutable_dds() = dds;
  if (o.realtime) ctrl.mutable_runtime()->set_clock(config::REALTIME);
  ctrl.mutable_runtime()->set_duration_s(duration);
  *ctrl.mutable_model_environment() = sc.environment();
  ctrl.set_use_filtered_force(o.with_estimators);
  ConfigSource ctrl_src("--controller-set", o.controller_overrides);
  if (!o.controller_overrides.empty()) merge_text("--controller-set", o.controller_overrides, &ctrl, &ctrl_src);
  validate(ctrl, o.controller_overrides.empty() ? nullptr : &ctrl_src);

  config::ForceEstimatorConfig fe = default_force_estimator();
  *fe.mutable_dds() = dds;
  same_run(fe.mutable_runtime());
  config::RlsConfig rls = default_rls();
  if (plan.with_rls) {
    ConfigSource rls_src("rls settings", o.rls_overrides);
    if (!o.rls_overrides.empty()) merge_text("rls settings", o.rls_overrides, &rls, &rls_src);
    validate(rls, o.rls_overrides.empty() ? nullptr : &rls_src);
    *rls.mutable_dds() = dds;
    same_run(rls.mutable_runtime());
  }

  config::LaunchFile& launch = plan.launch;
  launch = default_launch();
  *launch.mutable_dds() = dds;
  launch.set_timeout_s(std::max(120.0, 60.0 * duration) * n_arms);
  const bool gateway = o.plant_kind == "gateway";
  auto file = [&](const std::string& path, const std::string& text) { plan.files.emplace_back(path, text); };

  // One arm: every component's configuration for robot `robot` in its folder; one arm's run keeps
  // them beside launch.textproto, several have one folder each (armR/), and every component is
  // named ROLE@R in the launch file (arm_component_name) with ROLE its Health key.
  auto add_arm = [&](uint32_t robot) {
    const std::string rel = n_arms == 1 ? std::string() : "arm" + std::to_string(robot) + "/";
    plan.arm_dirs.push_back(rel);
    auto add = [&](const char* kind, const std::string& name, const char* role) {
      auto* c = launch.add_component();
      c->set_kind(kind);
      c->set_config(rel + name);
      if (n_arms > 1) c->set_name(arm_component_name(role, robot));
      if (composed(o.compose, kind)) c->set_process(n_arms > 1 ? arm_component_name("loop", robot) : std::string("loop"));
      if (o.realtime && o.realtime_settings) *c->mutable_realtime() = realtime_plan(kind);
    };
    auto mine = [&](auto cfg) {  // the arm's copy of a configuration
      cfg.mutable_runtime()->set_robot_id(robot);
      return cfg;
    };
    const config::PlantConfig p = mine(plant);
    if (gateway) {
      // The emulated robot runs the plant's physics behind the wire protocol; the gateway is the plant.
      config::GatewayConfig gw = gateway_config_for(p, dds, robot, gateway_set, n_arms);
      const std::string& robot_address = gw.robot_address();
      config::EmulatorConfig emu = default_emulator();
      *emu.mutable_plant() = p;
      emu.mutable_plant()->clear_wait_for();
      emu.set_listen_port(static_cast<uint32_t>(std::stoul(robot_address.substr(robot_address.rfind(':') + 1))));
      emu.set_lockstep(!o.realtime);
      emu.set_gateway_address("127.0.0.1:" + std::to_string(gw.listen_port()));  // idle_exit_s: the default (the slowest start)
      file(rel + "emulator.textproto", to_text(emu));
      file(rel + "gateway.textproto", to_text(gw));
      add("emulator", "emulator.textproto", "emulator");
      add("gateway", "gateway.textproto", "plant");
    } else {
      add("plant", "plant.textproto", "plant");
    }
    add("planner", "planner.textproto", "planner");
    add("controller", "controller.textproto", "controller");
    if (o.with_estimators) {
      file(rel + "force.textproto", to_text(mine(fe)));
      add("force", "force.textproto", "force");
    }
    if (plan.with_rls) {
      file(rel + "rls.textproto", to_text(mine(rls)));
      add("rls", "rls.textproto", "rls");
    }
    if (o.with_nlp) {
      // The NLP reads the controller's model and wall (its own nlp block), out of the loop.
      config::ControllerConfig nlp = mine(ctrl);
      nlp.set_use_filtered_force(true);
      file(rel + "nlp.textproto", to_text(nlp));
      add("nlp", "nlp.textproto", "nlp");
    }
    file(rel + "scenario.textproto", to_text(sc));
    file(rel + "plant.textproto", to_text(p));
    file(rel + "planner.textproto", to_text(mine(planner)));
    file(rel + "controller.textproto", to_text(mine(ctrl)));
  };
  for (uint32_t r = 1; r <= n_arms; ++r) add_arm(r);
  if (plan.record) {
    // One recorder for every arm: it records every topic and ends when every arm's plant has.
    config::RecorderConfig rec = default_recorder();
    *rec.mutable_dds() = dds;
    same_run(rec.mutable_runtime());  // its clock goes into the recording's metadata
    rec.set_out_file("run.mcap");
    file("recorder.textproto", to_text(rec));
    auto* c = launch.add_component();
    c->set_kind("recorder");
    c->set_config("recorder.textproto");
    if (o.realtime && o.realtime_settings) *c->mutable_realtime() = realtime_plan("recorder");
    // Paths from the launch file's folder ($(dirname), components/launcher/launcher.h): the run
    // folder can be moved and relaunched from anywhere.
    for (const char* f : {"launch", "plant", "planner", "controller", "scenario"}) {
      const std::string path = std::string(f) == "launch" ? "launch.textproto" : plan.arm_dirs[0] + f + ".textproto";
      c->add_args("--meta");
      c->add_args(std::string(f) + "=$(dirname)/" + path);
    }
    if (n_arms > 1) {
      std::string robots;
      for (uint32_t r = 1; r <= n_arms; ++r) robots += (r == 1 ? "" : ",") + std::to_string(r);
      c->add_args("--robots");
      c->add_args(robots);
    }
  }
  if (launch.component_size() + 1 > kMaxParticipantsPerHost)
    throw std::invalid_argument("--arms " + std::to_string(n_arms) + " makes " + std::to_string(launch.component_size() + 1) +
                                " processes on one DDS domain; at most " + std::to_string(kMaxParticipantsPerHost) +
                                " fit on one host (fewer arms, or --no-record / --no-estimators)");
  if (n_arms > 1) file("scenario.textproto", to_text(sc));
  file("launch.textproto", to_text(launch));

  plan.scenario = sc;
  plan.plant = plant;
  plan.duration_s = duration;
  plan.steps = static_cast<uint64_t>(std::llround(duration / plant.runtime().control_period_s()));
  plan.truth = !gateway;
  return plan;
}

}  // namespace foresight
