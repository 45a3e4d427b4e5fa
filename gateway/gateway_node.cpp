// The gateway process: the hardware gateway (gateway/gateway.h) behind the plant seam, run by the
// plant driver exactly as the sim plant is (so a launch file swaps kind plant for kind gateway).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config.h"
#include "gateway.h"
#include "gateway/commands.h"
#include "gateway_config.h"
#include "plant_driver.h"
#include "realtime.h"

namespace foresight::cmd {

namespace {

// A path of the configuration, relative to the config file's folder (as calibration_file is).
std::string beside(const std::string& config_path, const std::string& file) {
  std::filesystem::path p(file);
  if (p.is_relative() && !config_path.empty()) p = std::filesystem::path(config_path).parent_path() / p;
  return p.string();
}

// Adds the watchdog's counts to the latency file the plant driver wrote ($FORESIGHT_LATENCY_FILE;
// components/core/realtime.h), where `run` takes them into measures.json. Nothing if it wrote none.
void add_watchdog_counts(const gateway::GatewayCounters& n) {
  const char* path = std::getenv(kLatencyFileEnv);
  if (!path || !*path) return;
  nlohmann::ordered_json j;
  {
    std::ifstream f(path);
    if (!f) return;
    j = nlohmann::ordered_json::parse(f, nullptr, false);
  }
  if (!j.is_object()) {
    std::fprintf(stderr, "gateway: %s is not a latency file; the watchdog's counts are not in it\n", path);
    return;
  }
  j["watchdog_held_periods"] = n.held_periods;
  j["watchdog_zeroed_periods"] = n.zeroed_periods;
  j["watchdog_longest_gap_periods"] = n.longest_gap_periods;
  std::ofstream f(path);
  f << j.dump(2) << "\n";
  if (!f) std::fprintf(stderr, "gateway: %s cannot be written\n", path);
}

}  // namespace

PlantParts make_gateway(const std::string& config_path, const std::string& name, const std::vector<std::string>& extra_wait) {
  auto cfg = load_config(config_path, default_gateway());
  if (!cfg.calibration_file().empty())
    *cfg.mutable_calibration() = load_config(beside(config_path, cfg.calibration_file()), gateway::default_calibration());
  if (!cfg.mac_key_file().empty()) cfg.set_mac_key_file(beside(config_path, cfg.mac_key_file()));
  const bool realtime = cfg.runtime().clock() == config::REALTIME;
  gateway::install_estop_signal();
  auto gw = std::make_unique<gateway::Gateway>(cfg, realtime);
  PlantParts p;
  p.runtime = cfg.runtime();
  p.dds = cfg.dds();
  p.options.name = name;
  p.options.wait_for.assign(cfg.wait_for().begin(), cfg.wait_for().end());
  p.options.wait_for.insert(p.options.wait_for.end(), extra_wait.begin(), extra_wait.end());
  gateway::Gateway* g = gw.get();
  p.after = [g] {
    add_watchdog_counts(g->counters());
    std::fprintf(stderr, "gateway: %s\ngateway: %s\n", g->health().message.c_str(), g->latency_summary().c_str());
  };
  p.plant = std::move(gw);
  return p;
}

int gateway(int argc, char** argv) {
  CLI::App app{"Hardware gateway: the robot over UDP (gateway/PROTOCOL.md) as the plant, with safety rules."};
  std::string config_path, name = "plant";
  app.add_option("--config", config_path, "GatewayConfig textproto (default: robot at 127.0.0.1:15000)");
  app.add_option("--name", name, "component name (Health key, log prefix); components end on 'plant'");
  std::vector<std::string> extra_wait;
  app.add_option("--wait-for", extra_wait, "also wait for these components to be ready before step 0");
  CLI11_PARSE(app, argc, argv);
  PlantParts p = make_gateway(config_path, name, extra_wait);
  const int rc = run_plant(*p.plant, p.runtime, p.dds, p.options);
  p.after();
  return rc;
}

}  // namespace foresight::cmd
