// The hardware gateway's configuration beside it: the default GatewayConfig (the gateway itself is
// not built yet).
#pragma once

#include "config.h"
#include "config.pb.h"

namespace foresight {

// The full default of the gateway (robot at 127.0.0.1:15000, 50 ms watchdog, torque limits N·m).
config::GatewayConfig default_gateway();

}  // namespace foresight
