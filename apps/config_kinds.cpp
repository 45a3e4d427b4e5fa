#include "config_kinds.h"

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

}  // namespace foresight
