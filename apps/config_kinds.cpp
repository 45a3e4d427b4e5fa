#include "config_kinds.h"

#include <algorithm>

#include "cli.h"

#include "config.h"
#include "estimator/estimator_config.h"
#include "gateway/gateway_config.h"
#include "launch_config.h"
#include "mpc/controller_config.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"
#include "recorder_config.h"

namespace foresight {

namespace pb = google::protobuf;

std::vector<std::string> config_kinds() {
  return {"plant", "planner", "controller", "force", "rls", "recorder", "gateway", "emulator", "scenario", "launch"};
}

std::unique_ptr<pb::Message> default_for(const std::string& kind) {
  if (kind == "plant") return std::make_unique<config::PlantConfig>(default_plant());
  if (kind == "planner") return std::make_unique<config::PlannerConfig>(default_planner());
  if (kind == "controller") return std::make_unique<config::ControllerConfig>(default_controller());
  if (kind == "force") return std::make_unique<config::ForceEstimatorConfig>(default_force_estimator());
  if (kind == "rls") return std::make_unique<config::RlsConfig>(default_rls());
  if (kind == "recorder") return std::make_unique<config::RecorderConfig>(default_recorder());
  if (kind == "gateway") return std::make_unique<config::GatewayConfig>(default_gateway());
  if (kind == "emulator") return std::make_unique<config::EmulatorConfig>(default_emulator());
  if (kind == "scenario") return std::make_unique<config::Scenario>(thesis_scenario());
  if (kind == "launch") return std::make_unique<config::LaunchFile>(default_launch());
  std::string all;
  for (const auto& k : config_kinds()) all += " " + k;
  throw ConfigError("unknown configuration kind '" + kind + "' (known:" + all + ")");
}

void check_file(const std::string& kind, const std::string& path) {
  if (kind == "scenario") {
    load_scenario(path, default_arm());
    return;
  }
  auto m = default_for(kind == "nlp" ? "controller" : kind);
  auto src = merge_file(path, m.get());
  if (auto* p = dynamic_cast<config::PlantConfig*>(m.get())) validate(*p, src.get());
  if (auto* p = dynamic_cast<config::PlannerConfig*>(m.get())) {
    validate(*p, src.get());
    planner_scenario(*p, path, src.get(), default_arm());
  }
  if (auto* p = dynamic_cast<config::ControllerConfig*>(m.get())) validate(*p, src.get());
  if (auto* p = dynamic_cast<config::ForceEstimatorConfig*>(m.get())) validate(*p, src.get());
  if (auto* p = dynamic_cast<config::RlsConfig*>(m.get())) validate(*p, src.get());
  if (auto* p = dynamic_cast<config::RecorderConfig*>(m.get())) validate(*p, src.get());
  if (auto* p = dynamic_cast<config::LaunchFile*>(m.get())) {
    validate(*p, src.get());
    check_launch(*p, config_dir(path));
  }
}

void check_launch(const config::LaunchFile& l, const std::string& launch_dir) {
  const auto kinds = config_kinds();
  for (const auto& c : l.component()) {
    if (c.config().empty()) continue;
    const std::string k = c.kind() == "nlp" ? "controller" : c.kind();
    if (std::find(kinds.begin(), kinds.end(), k) == kinds.end() || k == "launch") continue;
    check_file(c.kind(), resolve_path(launch_dir, c.config()));
  }
}

}  // namespace foresight
