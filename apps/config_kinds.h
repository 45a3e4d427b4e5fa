// The registry of every component's configuration kind (`foresight config --print-default KIND`):
// the program knows every component, so the registry is the program's, not the shared layer's.
#pragma once

#include <google/protobuf/message.h>

#include <memory>
#include <string>
#include <vector>

namespace foresight {

// Names accepted by default_for() / `foresight config --print-default`.
std::vector<std::string> config_kinds();
// The default message of a component kind ("plant", "planner", "controller", ...); throws
// ConfigError on an unknown one.
std::unique_ptr<google::protobuf::Message> default_for(const std::string& kind);

}  // namespace foresight
