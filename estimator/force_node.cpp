// The force estimator process: binds the force component (estimator/estimator_components.h) to
// topics through the driver. Thin: the estimator is estimator/force.h.
#include <CLI/CLI.hpp>

#include <cmath>

#include "estimator/commands.h"
#include "config.h"
#include "estimator/estimator_config.h"
#include "driver.h"
#include "estimator/estimator_components.h"

namespace foresight::cmd {

ComponentParts make_force(const std::string& config_path, const std::string& name) {
  const auto cfg = load_config(config_path, default_force_estimator());
  if (std::abs(cfg.sample_hz() * cfg.runtime().control_period_s() - 1.0) > 1e-9)
    throw ConfigError((config_path.empty() ? std::string("<default>") : config_path) +
                      ": field 'sample_hz' must be 1 / runtime.control_period_s (the estimator runs every step)");
  ComponentParts p;
  p.component = std::make_unique<estimator::ForceComponent>(name, cfg);
  p.runtime = cfg.runtime();
  p.dds = cfg.dds();
  return p;
}

int force(int argc, char** argv) {
  CLI::App app{"Force estimator process: raw wrench, reference and joint state in; filtered wrench with bias and "
               "contact decision out (seq-aligned)."};
  std::string config_path, name = "force";
  app.add_option("--config", config_path, "ForceEstimatorConfig textproto (default: docs/estimators.md)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  CLI11_PARSE(app, argc, argv);
  ComponentParts p = make_force(config_path, name);
  return run_component(*p.component, p.runtime, p.dds);
}

}  // namespace foresight::cmd
