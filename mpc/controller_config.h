// The controllers' configuration beside them: the default ControllerConfig of each kind and its
// checks (the kind must be one of mpc::controller_kinds(), mpc/controller.h).
#pragma once

#include <string>

#include "config.h"
#include "config.pb.h"

namespace foresight {

// The full default of the controller process for `kind` (Table 6.2 model, thesis gains; the
// `empi`, `pi` and `empi-thesis` kinds adjust the EMPI section).
config::ControllerConfig default_controller(const std::string& kind = "stiffness");

// Checks a controller configuration; throws ConfigError with every problem found.
void validate(const config::ControllerConfig& c, const ConfigSource* src);

}  // namespace foresight
