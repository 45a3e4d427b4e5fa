// The hardware gateway's and the emulator's configuration beside them: the default GatewayConfig
// and EmulatorConfig.
#pragma once

#include "config.h"
#include "config.pb.h"

namespace foresight {

// The full default of the gateway (robot at 127.0.0.1:15000, watchdog 2 periods and 50 ms of wall
// time, torque limits N·m, 1e5 N·m/s rate limit, joint limits ±3.2 rad, the thesis arm, tip box
// x [0, 0.48] y [-0.35, 0.35] m and radius 0.48 m, at most 10 mm into the default wall, frozen sensor
// after 8 fresh force samples without a count changing).
config::GatewayConfig default_gateway();

// Checks (ranges, NaN/inf refused, min below max, host:port); throw ConfigError naming the file,
// line and field at fault.
void validate(const config::GatewayConfig& g, const ConfigSource* src);
void validate(const config::GatewayCalibration& c, const ConfigSource* src);
void validate(const config::EmulatorConfig& e, const ConfigSource* src);

// The full default of the emulator (the default plant on port 15000, real time, no faults).
config::EmulatorConfig default_emulator();

}  // namespace foresight
