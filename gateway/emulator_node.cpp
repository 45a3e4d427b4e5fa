// The emulator process: the sim plant's physics behind the wire protocol, on the wall clock or in
// lockstep with the gateway's command frames; its fault counters on stderr at the end.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "config.h"
#include "emulator.h"
#include "gateway/commands.h"
#include "gateway_config.h"
#include "realtime.h"
#include "runtime.h"

namespace foresight::cmd {

int emulator(int argc, char** argv) {
  CLI::App app{"Hardware emulator: the plant model behind the gateway's UDP protocol, with injectable faults."};
  std::string config_path;
  app.add_option("--config", config_path, "EmulatorConfig textproto (default: the thesis plant on port 15000)");
  std::string name = "emulator";
  app.add_option("--name", name, "component name (log prefix)");
  bool lockstep = false;
  app.add_flag("--lockstep", lockstep, "one physics step per command frame");
  CLI11_PARSE(app, argc, argv);
  auto cfg = load_config(config_path, default_emulator());
  if (lockstep) cfg.set_lockstep(true);
  if (!cfg.mac_key_file().empty() && !config_path.empty() && std::filesystem::path(cfg.mac_key_file()).is_relative())
    cfg.set_mac_key_file((std::filesystem::path(config_path).parent_path() / cfg.mac_key_file()).string());
  install_stop_handlers();
  apply_realtime_from_env(name);  // the launch file's settings (components/core/realtime.h)
  gateway::Emulator emu(cfg);
  const int rc = emu.run(nullptr);
  const auto& n = emu.counters();
  std::fprintf(stderr,
               "emulator: %llu steps, %llu commands, %llu bad command frames, %llu stale commands, %llu foreign, "
               "%llu bad mac, %llu old session, %llu watchdog trips; "
               "injected: lost %llu, delayed %llu, duplicated %llu, reordered %llu, corrupted %llu, frozen %llu, dead %llu\n",
               (unsigned long long)n.steps, (unsigned long long)n.commands, (unsigned long long)n.bad_frames,
               (unsigned long long)n.stale_commands, (unsigned long long)n.foreign, (unsigned long long)n.bad_mac,
               (unsigned long long)n.old_session, (unsigned long long)n.watchdog_trips, (unsigned long long)n.lost,
               (unsigned long long)n.delayed, (unsigned long long)n.duplicated, (unsigned long long)n.reordered,
               (unsigned long long)n.corrupted, (unsigned long long)n.frozen, (unsigned long long)n.dead);
  return rc;
}

}  // namespace foresight::cmd
