// The launcher's configuration beside it: default and checks of a launch file (LaunchFile).
#pragma once

#include "config.h"
#include "config.pb.h"

namespace foresight {

// The default launch file: no component, 600 s timeout.
config::LaunchFile default_launch();

// Checks a launch file (domain, timeout, 1 to 64 components each with a kind and a unique name,
// real-time priorities in [0, 98] and CPUs in [0, 1023]); throws ConfigError.
void validate(const config::LaunchFile& c, const ConfigSource* src);

}  // namespace foresight
