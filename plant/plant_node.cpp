// The sim plant process: the sim plant (plant/sim_plant.h) behind the plant seam, run by the plant
// driver (components/dds/plant_driver.h), which owns the lockstep master and the real-time tick.
// Thin: the physics is plant/plant.h.
#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

#include "plant/commands.h"
#include "config.h"
#include "plant_config.h"
#include "plant_driver.h"
#include "sim_plant.h"

namespace foresight::cmd {

PlantParts make_plant(const std::string& config_path, const std::string& name, const std::vector<std::string>& extra_wait) {
  auto cfg = load_config(config_path, default_plant());
  for (const auto& w : extra_wait) cfg.add_wait_for(w);
  PlantParts p;
  p.plant = std::make_unique<plant::SimPlant>(cfg);
  p.runtime = cfg.runtime();
  p.dds = cfg.dds();
  p.options.name = name;
  p.options.wait_for.assign(cfg.wait_for().begin(), cfg.wait_for().end());
  return p;
}

int plant(int argc, char** argv) {
  CLI::App app{"Sim plant process: arm, joint friction, wall contact, sensors and actuators."};
  std::string config_path, name = "plant";
  app.add_option("--config", config_path, "PlantConfig textproto (default: the thesis set-up)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  std::vector<std::string> extra_wait;
  app.add_option("--wait-for", extra_wait, "also wait for these components to be ready before step 0");
  CLI11_PARSE(app, argc, argv);
  PlantParts p = make_plant(config_path, name, extra_wait);
  return run_plant(*p.plant, p.runtime, p.dds, p.options);
}

}  // namespace foresight::cmd
