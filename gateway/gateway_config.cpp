#include "gateway_config.h"

#include "plant/plant_config.h"

namespace foresight {

config::GatewayConfig default_gateway() {
  config::GatewayConfig g;
  *g.mutable_runtime() = default_runtime();
  g.mutable_dds();
  g.set_robot_address("127.0.0.1:15000");
  g.set_listen_port(15001);
  g.set_watchdog_timeout_s(0.05);
  set2(g.mutable_torque_limit_nm(), 90.0, 10.0);
  g.set_torque_rate_limit_nm_s(1e5);
  set2(g.mutable_joint_min_rad(), -3.2, -3.2);
  set2(g.mutable_joint_max_rad(), 3.2, 3.2);
  g.set_reply_timeout_s(0.02);
  g.set_dead_link_frames(50);
  g.set_watchdog_periods(2);
  return g;
}

void validate(const config::GatewayConfig& g, const ConfigSource* src) {
  Checker c(g, src);
  check_runtime(c, "");
  c.count("torque_limit_nm", 2, 2).positive("torque_limit_nm").non_negative("torque_rate_limit_nm_s")
      .count("joint_min_rad", 0, 2).count("joint_max_rad", 0, 2).positive("reply_timeout_s")
      .non_negative("watchdog_timeout_s");
  c.throw_if_any();
}

void validate(const config::GatewayCalibration& g, const ConfigSource* src) {
  Checker c(g, src);
  c.count("counts_per_rad", 2, 2).positive("counts_per_rad").count("force_n_per_count", 2, 2)
      .count("torque_nm_per_count", 2, 2).positive("torque_nm_per_count").in_range("torque_max_count", 1, 127);
  c.throw_if_any();
}

void validate(const config::EmulatorConfig& e, const ConfigSource* src) {
  validate(e.plant(), src);
  Checker c(e, src);
  c.in_range("faults.lost", 0.0, 1.0).in_range("faults.delayed", 0.0, 1.0).in_range("faults.duplicated", 0.0, 1.0)
      .in_range("faults.reordered", 0.0, 1.0).in_range("faults.corrupted", 0.0, 1.0).non_negative("idle_exit_s");
  c.throw_if_any();
}

config::EmulatorConfig default_emulator() {
  config::EmulatorConfig e;
  *e.mutable_plant() = default_plant();
  e.set_listen_port(15000);
  e.set_lockstep(false);
  e.mutable_faults();
  e.set_seed(1);
  e.set_idle_exit_s(5.0);
  e.set_watchdog_periods(20);
  return e;
}

}  // namespace foresight
