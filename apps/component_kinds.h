// The one table of component kinds: for each kind the program can run as a process, its entry point,
// its configuration (type, default, checks), its Health key, its real-time priority under
// `foresight run --realtime` and the topics it publishes and subscribes. `foresight`'s subcommands,
// `foresight config --print-default / --check`, run's real-time plan and the DDS Security
// permissions are all derived from it; only the program (apps/) knows every kind.
#pragma once

#include <google/protobuf/message.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config.h"
#include "config.pb.h"
#include "driver.h"
#include "plant_driver.h"
#include "security.h"

namespace foresight {

// A configuration kind: what `foresight config --print-default KIND` prints and `--check --kind KIND`
// checks ("plant", ..., and the two that are no component: "scenario", "launch").
struct ConfigKind {
  const char* name;
  // The full default.
  std::unique_ptr<google::protobuf::Message> (*make_default)();
  // Reads a file merged over the default and runs the kind's checks; throws ConfigError naming the
  // file, line and column at fault.
  void (*check)(const std::string& path);
};

// A component kind: a process `foresight <name> --config FILE --name NAME`.
struct ComponentKind {
  const char* name;         // subcommand and launch-file kind ("controller")
  const char* help;         // one line for `foresight --help`
  int (*main)(int argc, char** argv);  // entry point (argv[0] is the subcommand's name)
  const char* config_kind;  // its ConfigKind
  const char* health_key;   // its default name: Health key and DDS Security identity ("plant" for the gateway)
  bool has_health;          // publishes Health on the domain (the emulator talks UDP only)
  uint32_t fifo_priority;   // SCHED_FIFO priority under `run --realtime` (0: normal scheduler, out of the loop)
  std::vector<std::string> publish;    // topic short names it may write, over every configuration
  std::vector<std::string> subscribe;  // ... and read (Health, which every kind reads and writes, aside)
  // Composable kinds (`foresight group`, a launch file's `process`): its parts from its
  // configuration file and name; one of the two for a kind that can be composed, else null.
  ComponentParts (*make)(const std::string& config_path, const std::string& name) = nullptr;
  PlantParts (*make_plant)(const std::string& config_path, const std::string& name,
                           const std::vector<std::string>& extra_wait) = nullptr;
};

// Every component kind, in `foresight --help` order.
const std::vector<ComponentKind>& component_kinds();
// The kind of that name, or nullptr.
const ComponentKind* find_component_kind(const std::string& name);

// Every configuration kind: each component kind's (once), then "scenario" and "launch".
const std::vector<ConfigKind>& config_kind_table();
// Names accepted by default_for() / `foresight config --print-default`.
std::vector<std::string> config_kinds();
// The default message of a configuration kind (or of a component kind: its configuration's);
// throws ConfigError naming the known kinds on an unknown one.
std::unique_ptr<google::protobuf::Message> default_for(const std::string& kind);

// Reads `path` as a configuration of `kind` (a configuration or component kind), merged over its
// default, and runs that kind's checks (a planner's scenario file is read and checked against the arm
// too; a launch file's components' files too). Throws ConfigError naming the file.
void check_file(const std::string& kind, const std::string& path);

// Checks every component configuration a launch file names (relative to `launch_dir`) before any
// is started; throws ConfigError naming the file at fault (with the launch file's source `src`, a
// configuration that does not exist at the launch file's line naming it).
void check_launch(const config::LaunchFile& l, const std::string& launch_dir, const ConfigSource* src = nullptr);

// The real-time settings `foresight run --realtime` gives a component of `kind`: SCHED_FIFO at its
// table priority with memory locked, or the normal scheduler for a kind out of the loop (or no kind).
config::RealtimeSettings realtime_plan(const std::string& kind);

// The run's monitor (`foresight run`'s own participant): no component kind, but an identity of the
// domain that reads every topic.
inline constexpr const char* kMonitorIdentity = "monitor";

// The DDS Security grants derived from the table: one per Health key of the kinds that have Health
// (the union of their ports), and the monitor's (every topic).
std::vector<security::Grant> security_grants();

}  // namespace foresight
