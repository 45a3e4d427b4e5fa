#include "gateway_config.h"

namespace foresight {

config::GatewayConfig default_gateway() {
  config::GatewayConfig g;
  *g.mutable_runtime() = default_runtime();
  g.mutable_dds();
  g.set_robot_address("127.0.0.1:15000");
  g.set_listen_port(15001);
  g.set_watchdog_timeout_s(0.05);
  set2(g.mutable_torque_limit_nm(), 90.0, 10.0);
  return g;
}

}  // namespace foresight
