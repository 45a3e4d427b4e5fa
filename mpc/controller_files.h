// Loading a controller configuration from files: the configuration merged over its default, and
// the identified parameters (foresight identify's θ file) its model names. Used by the controller
// and nlp processes.
#pragma once

#include <string>

#include "config.pb.h"

namespace foresight::mpc {

// `path` (empty: none) merged over `dflt` and checked; model.parameter_file (relative to path's
// folder) replaces θ. Throws ConfigError naming the file at fault.
config::ControllerConfig load_controller_config(const std::string& path, config::ControllerConfig dflt);

}  // namespace foresight::mpc
