// The hardware gateway's and the emulator's configuration beside them: the default GatewayConfig
// and EmulatorConfig.
#pragma once

#include "config.h"
#include "config.pb.h"

namespace foresight {

// The full default of the gateway (robot at 127.0.0.1:15000, watchdog 2 periods and 50 ms of wall
// time, torque limits N·m, 1e5 N·m/s rate limit, joint limits ±3.2 rad).
config::GatewayConfig default_gateway();

// Checks; throw ConfigError naming the file, line and field at fault.
void validate(const config::GatewayConfig& g, const ConfigSource* src);
void validate(const config::GatewayCalibration& c, const ConfigSource* src);
void validate(const config::EmulatorConfig& e, const ConfigSource* src);

// The full default of the emulator (the default plant on port 15000, real time, no faults).
config::EmulatorConfig default_emulator();

}  // namespace foresight
