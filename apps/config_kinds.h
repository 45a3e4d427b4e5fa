// The registry of every component's configuration kind (`foresight config --print-default KIND`):
// the program knows every component, so the registry is the program's, not the shared layer's.
#pragma once

#include <google/protobuf/message.h>

#include <memory>
#include <string>
#include <vector>

#include "config.pb.h"

namespace foresight {

// Names accepted by default_for() / `foresight config --print-default`.
std::vector<std::string> config_kinds();
// The default message of a component kind ("plant", "planner", "controller", ...); throws
// ConfigError on an unknown one.
std::unique_ptr<google::protobuf::Message> default_for(const std::string& kind);

// Reads `path` as a configuration of `kind` (a component kind: "nlp" reads a controller's), merged
// over its default, and runs that kind's checks; a planner's scenario file is read and checked
// against the arm too. Throws ConfigError naming the file.
void check_file(const std::string& kind, const std::string& path);

// Checks every component configuration a launch file names (relative to `launch_dir`) before any
// is started; throws ConfigError naming the file at fault.
void check_launch(const config::LaunchFile& l, const std::string& launch_dir);

}  // namespace foresight
