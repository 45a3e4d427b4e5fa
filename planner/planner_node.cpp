// The planner process: binds the planner component to topics. Thin: the trajectory is
// planner/trajectory.h, the step planner/planner_component.h, the loop components/dds/driver.h.
#include <CLI/CLI.hpp>

#include "planner/commands.h"
#include "cli.h"
#include "config.h"
#include "planner_config.h"
#include "plant/plant_config.h"
#include "driver.h"
#include "planner_component.h"

namespace foresight::cmd {

ComponentParts make_planner(const std::string& config_path, const std::string& name) {
  config::PlannerConfig cfg = default_planner();
  std::unique_ptr<ConfigSource> src;
  if (!config_path.empty()) src = merge_file(config_path, &cfg);
  validate(cfg, src.get());
  const config::Scenario scenario = planner_scenario(cfg, config_path, src.get(), default_arm());
  ComponentParts p;
  p.component = std::make_unique<planner::PlannerComponent>(name, cfg, scenario);
  p.runtime = cfg.runtime();
  p.dds = cfg.dds();
  return p;
}

int planner(int argc, char** argv) {
  CLI::App app{"Reference trajectory process: publishes foresight/reference for every joint state step."};
  std::string config_path, name = "planner";
  app.add_option("--config", config_path, "PlannerConfig textproto (default: the thesis scenario)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  CLI11_PARSE(app, argc, argv);
  ComponentParts p = make_planner(config_path, name);
  return run_component(*p.component, p.runtime, p.dds);
}

}  // namespace foresight::cmd
