// The gateway process: the hardware gateway (gateway/gateway.h) behind the plant seam, run by the
// plant driver exactly as the sim plant is (so a launch file swaps kind plant for kind gateway).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "config.h"
#include "gateway.h"
#include "gateway/commands.h"
#include "gateway_config.h"
#include "plant_driver.h"

namespace foresight::cmd {

int gateway(int argc, char** argv) {
  CLI::App app{"Hardware gateway: the robot over UDP (gateway/PROTOCOL.md) as the plant, with safety rules."};
  std::string config_path, name = "plant";
  app.add_option("--config", config_path, "GatewayConfig textproto (default: robot at 127.0.0.1:15000)");
  app.add_option("--name", name, "component name (Health key, log prefix); components end on 'plant'");
  std::vector<std::string> extra_wait;
  app.add_option("--wait-for", extra_wait, "also wait for these components to be ready before step 0");
  CLI11_PARSE(app, argc, argv);

  auto cfg = load_config(config_path, default_gateway());
  if (!cfg.calibration_file().empty()) {
    std::filesystem::path p(cfg.calibration_file());
    if (p.is_relative() && !config_path.empty()) p = std::filesystem::path(config_path).parent_path() / p;
    *cfg.mutable_calibration() = load_config(p.string(), gateway::default_calibration());
  }
  const bool realtime = cfg.runtime().clock() == config::REALTIME;
  gateway::install_estop_signal();
  gateway::Gateway gw(cfg, realtime);
  PlantDriverOptions o;
  o.name = name;
  o.wait_for.assign(cfg.wait_for().begin(), cfg.wait_for().end());
  o.wait_for.insert(o.wait_for.end(), extra_wait.begin(), extra_wait.end());
  const int rc = run_plant(gw, cfg.runtime(), cfg.dds(), o);
  std::fprintf(stderr, "gateway: %s\ngateway: %s\n", gw.health().message.c_str(), gw.latency_summary().c_str());
  return rc;
}

}  // namespace foresight::cmd
