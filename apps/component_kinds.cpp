#include "component_kinds.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "cli.h"
#include "config.h"
#include "estimator/commands.h"
#include "estimator/estimator_config.h"
#include "gateway/commands.h"
#include "gateway/gateway_config.h"
#include "launch_config.h"
#include "mpc/commands.h"
#include "mpc/controller_config.h"
#include "planner/commands.h"
#include "planner/planner_config.h"
#include "plant/commands.h"
#include "plant/plant_config.h"
#include "recorder_config.h"
#include "recording/commands.h"
#include "topic_list.h"

namespace foresight {

namespace pb = google::protobuf;

namespace {

// Every topic but Health (which every grant has), by short name.
std::vector<std::string> every_topic() {
  std::vector<std::string> t;
#define FORESIGHT_TOPIC_SHORT(Type, Short, Prof) \
  if (std::string(Short) != "health") t.push_back(Short);
  FORESIGHT_TOPICS(FORESIGHT_TOPIC_SHORT)
#undef FORESIGHT_TOPIC_SHORT
  return t;
}

// A configuration kind whose checks are validate(M, source) after the merge.
template <typename M, M (*Default)()>
ConfigKind plain(const char* name) {
  return {name, [] { return std::unique_ptr<pb::Message>(std::make_unique<M>(Default())); },
          [](const std::string& path) {
            M m = Default();
            const auto src = merge_file(path, &m);
            validate(m, src.get());
          }};
}

// The controller process's default (stiffness), and the NLP process's: a controller configuration
// whose nlp block, model and wall it reads, by default the empi configuration's (mpc/nlp_node.cpp).
config::ControllerConfig default_controller_kind() { return default_controller(); }
config::ControllerConfig default_nlp_kind() { return default_controller("empi"); }

// What config::Scenario files are checked against: the default arm (a run's --plant-set may change
// it, and run checks the scenario again against that).
void check_scenario(const std::string& path) { load_scenario(path, default_arm()); }

void check_planner(const std::string& path) {
  config::PlannerConfig p = default_planner();
  const auto src = merge_file(path, &p);
  validate(p, src.get());
  planner_scenario(p, path, src.get(), default_arm());
}

void check_launch_file(const std::string& path) {
  config::LaunchFile l = default_launch();
  const auto src = merge_file(path, &l);
  validate(l, src.get());
  check_launch(l, config_dir(path), src.get());
}

}  // namespace

const std::vector<ComponentKind>& component_kinds() {
  // The loop's real-time priorities: the robot's clock (the emulator) first, then the plant seam,
  // then what the step-k join waits for; every priority is below the kernel's threaded interrupts
  // (50). Out of the loop (rls, nlp, recorder): the normal scheduler.
  static const std::vector<ComponentKind> kinds = {
      {"plant", "the sim plant process (arm, friction, contact, sensors, actuators)", cmd::plant, "plant", "plant",
       true, 40, {"joint_state", "raw_wrench", "plant_truth"}, {"joint_torque_command"}, nullptr, cmd::make_plant},
      {"gateway", "the hardware gateway process: the robot over UDP as the plant, with safety rules", cmd::gateway,
       "gateway", "plant", true, 40, {"joint_state", "raw_wrench"}, {"joint_torque_command"}, nullptr, cmd::make_gateway},
      {"emulator", "the hardware emulator: the plant model behind the gateway's UDP protocol, with faults",
       cmd::emulator, "emulator", "emulator", false, 45, {}, {}, nullptr, nullptr},
      {"planner", "the reference trajectory process (scenario segments)", cmd::planner, "planner", "planner", true,
       34, {"reference"}, {"joint_state"}, cmd::make_planner},
      {"controller", "the controller process (stiffness, EMPI, ...)", cmd::controller, "controller", "controller",
       true, 38, {"joint_torque_command", "controller_status"},
       {"joint_state", "reference", "raw_wrench", "filtered_wrench", "parameter_estimate"},
       [](const std::string& c, const std::string& n) { return cmd::make_controller(c, n); }},
      {"nlp", "the full-horizon NLP process (eq 5.34-5.36, Ipopt), out of the loop: NlpSolution", cmd::nlp, "nlp",
       "nlp", true, 0, {"nlp_solution"}, {"joint_state", "reference", "filtered_wrench"}, nullptr, nullptr},
      {"force", "the force estimator process (bias, Butterworth + notches, contact detection)", cmd::force, "force",
       "force", true, 36, {"filtered_wrench"}, {"raw_wrench", "reference", "joint_state"}, cmd::make_force},
      {"rls", "the RLS parameter estimator process (θ1..θ5 of eq 6.12, transient-local)", cmd::rls, "rls", "rls",
       true, 0, {"parameter_estimate"}, {"joint_state", "joint_torque_command", "filtered_wrench"}, cmd::make_rls},
      {"recorder", "the recorder process: every topic to an MCAP file", cmd::recorder, "recorder", "recorder", true, 0,
       {}, every_topic(), nullptr, nullptr},
  };
  return kinds;
}

const ComponentKind* find_component_kind(const std::string& name) {
  for (const auto& k : component_kinds())
    if (name == k.name) return &k;
  return nullptr;
}

const std::vector<ConfigKind>& config_kind_table() {
  static const std::vector<ConfigKind> table = {
      plain<config::PlantConfig, default_plant>("plant"),
      {"planner", [] { return std::unique_ptr<pb::Message>(std::make_unique<config::PlannerConfig>(default_planner())); },
       check_planner},
      plain<config::ControllerConfig, default_controller_kind>("controller"),
      plain<config::ControllerConfig, default_nlp_kind>("nlp"),
      plain<config::ForceEstimatorConfig, default_force_estimator>("force"),
      plain<config::RlsConfig, default_rls>("rls"),
      plain<config::RecorderConfig, default_recorder>("recorder"),
      plain<config::GatewayConfig, default_gateway>("gateway"),
      plain<config::EmulatorConfig, default_emulator>("emulator"),
      {"scenario", [] { return std::unique_ptr<pb::Message>(std::make_unique<config::Scenario>(thesis_scenario())); },
       check_scenario},
      {"launch", [] { return std::unique_ptr<pb::Message>(std::make_unique<config::LaunchFile>(default_launch())); },
       check_launch_file},
  };
  return table;
}

std::vector<std::string> config_kinds() {
  std::vector<std::string> names;
  for (const auto& k : config_kind_table()) names.push_back(k.name);
  return names;
}

namespace {
// The configuration kind of a configuration or component kind's name; throws ConfigError naming
// the known ones.
const ConfigKind& config_kind_of(const std::string& kind) {
  const ComponentKind* c = find_component_kind(kind);
  const std::string name = c ? c->config_kind : kind;
  for (const auto& k : config_kind_table())
    if (name == k.name) return k;
  std::string all;
  for (const auto& k : config_kinds()) all += " " + k;
  throw ConfigError("unknown configuration kind '" + kind + "' (known:" + all + ")");
}
}  // namespace

std::unique_ptr<pb::Message> default_for(const std::string& kind) { return config_kind_of(kind).make_default(); }

void check_file(const std::string& kind, const std::string& path) { config_kind_of(kind).check(path); }

void check_launch(const config::LaunchFile& l, const std::string& launch_dir, const ConfigSource* src) {
  // A composed process (`process`): composable kinds only, and exactly one plant or gateway to drive it.
  auto at = [&](int i) {
    return (src ? src->where(l, "component", i) : std::string("launch file")) + ": component " + std::to_string(i) + " ('" +
           component_name(l.component(i)) + "', " + l.component(i).kind() + ")";
  };
  std::map<std::string, int> plants, first;
  for (int i = 0; i < l.component_size(); ++i) {
    const auto& c = l.component(i);
    if (c.process().empty()) continue;
    const ComponentKind* k = find_component_kind(c.kind());
    if (k == nullptr || (k->make == nullptr && k->make_plant == nullptr))
      throw ConfigError(at(i) + " runs in process '" + c.process() + "', but a " + c.kind() +
                        " cannot be composed (plant, gateway, planner, force, controller and rls can)");
    if (!l.dds().security_dir().empty())
      throw ConfigError(at(i) + " runs composed in process '" + c.process() +
                        "', but DDS Security gives each component an identity and a process has one: no `process` in a secured launch");
    plants[c.process()] += k->make_plant != nullptr ? 1 : 0;
    first.emplace(c.process(), i);
  }
  for (const auto& [process, n] : plants)
    if (n != 1)
      throw ConfigError(at(first[process]) + ": its process '" + process + "' holds " + std::to_string(n) +
                        " plants or gateways; a composed process is driven by exactly one");
  for (int i = 0; i < l.component_size(); ++i) {
    const auto& c = l.component(i);
    // A kind the table does not know is the launcher's to refuse (it cannot start it); a launch file
    // is no component.
    if (c.config().empty() || !find_component_kind(c.kind())) continue;
    const std::string path = resolve_path(launch_dir, c.config());
    std::error_code ec;
    if (src && !std::filesystem::is_regular_file(path, ec))  // said at the launch file's line naming it
      throw ConfigError(src->where(l, "component", i) + ": component " + std::to_string(i) + " ('" + component_name(c) +
                        "') config '" + c.config() + "': " + path +
                        (std::filesystem::exists(path, ec) ? " is not a file" : " does not exist"));
    check_file(c.kind(), path);
  }
}

config::RealtimeSettings realtime_plan(const std::string& kind) {
  config::RealtimeSettings s;
  const ComponentKind* k = find_component_kind(kind);
  if (!k || k->fifo_priority == 0) return s;  // out of the loop: the normal scheduler, any CPU
  s.set_fifo_priority(k->fifo_priority);
  s.set_mlockall(true);
  return s;
}

std::vector<security::Grant> security_grants() {
  std::vector<security::Grant> grants;
  for (const auto& k : component_kinds()) {
    if (!k.has_health) continue;  // no participant on the domain
    auto it = std::find_if(grants.begin(), grants.end(), [&](const auto& g) { return g.identity == k.health_key; });
    if (it == grants.end()) it = grants.insert(grants.end(), security::Grant{k.health_key, {}, {}});
    // The union over the kinds of one Health key (the sim plant and the gateway are both "plant").
    for (const auto& t : k.publish)
      if (std::find(it->publish.begin(), it->publish.end(), t) == it->publish.end()) it->publish.push_back(t);
    for (const auto& t : k.subscribe)
      if (std::find(it->subscribe.begin(), it->subscribe.end(), t) == it->subscribe.end()) it->subscribe.push_back(t);
  }
  grants.push_back({kMonitorIdentity, {}, every_topic()});
  return grants;
}

}  // namespace foresight
