// The controller process: binds the controller component (mpc/controller_component.h) to topics
// through the driver. Thin: the control laws are in mpc/, the loop in components/dds/driver.h.
#include <CLI/CLI.hpp>

#include <memory>

#include "mpc/commands.h"
#include "config.h"
#include "controller_config.h"
#include "controller_component.h"
#include "controller_files.h"
#include "driver.h"

namespace foresight::cmd {

ComponentParts make_controller(const std::string& config_path, const std::string& name, const std::string& kind) {
  config::ControllerConfig dflt = default_controller();
  if (!kind.empty()) dflt.set_kind(kind);
  auto cfg = mpc::load_controller_config(config_path, dflt);
  if (!kind.empty()) cfg.set_kind(kind);
  ComponentParts p;
  p.component = std::make_unique<mpc::ControllerComponent>(name, cfg);
  p.runtime = cfg.runtime();
  p.dds = cfg.dds();
  return p;
}

int controller(int argc, char** argv) {
  CLI::App app{"Controller process: joint state, reference and force in; joint torque command and status out."};
  std::string config_path, name = "controller", kind;
  app.add_option("--config", config_path, "ControllerConfig textproto (default: stiffness, thesis model)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  app.add_option("--kind", kind, "override the configuration's controller kind");
  CLI11_PARSE(app, argc, argv);
  ComponentParts p = make_controller(config_path, name, kind);
  return run_component(*p.component, p.runtime, p.dds);
}

}  // namespace foresight::cmd
