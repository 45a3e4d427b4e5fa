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
  g.set_watchdog_arm_commands(50);
  *g.mutable_arm() = default_arm();
  // The thesis cell (docs/design.md §5): the tip stays in front of the base, short of full reach
  // (a singular arm), and at most 10 mm into the wall (the scenario's contact is ~0.2 mm at 10 N).
  set2(g.mutable_workspace_min_m(), 0.0, -0.35);
  set2(g.mutable_workspace_max_m(), 0.48, 0.35);
  g.set_workspace_radius_m(0.48);
  const config::EnvironmentConfig env = default_environment();
  g.set_wall_x_m(env.wall_x_m());
  g.set_tip_radius_m(env.tip_radius_m());
  g.set_max_penetration_m(0.01);
  g.set_frozen_fresh_samples(8);
  return g;
}

void validate(const config::GatewayConfig& g, const ConfigSource* src) {
  Checker c(g, src);
  check_runtime(c, "");
  c.count("torque_limit_nm", 2, 2).positive("torque_limit_nm").non_negative("torque_rate_limit_nm_s")
      .count("joint_min_rad", 0, 2).count("joint_max_rad", 0, 2).positive("reply_timeout_s")
      .non_negative("watchdog_timeout_s").in_range("listen_port", 0, 65535).in_range("watchdog_periods", 0, 1000)
      .count("workspace_min_m", 0, 2).count("workspace_max_m", 0, 2).non_negative("workspace_radius_m")
      .non_negative("tip_radius_m").non_negative("max_penetration_m").finite("wall_x_m")
      .finite("workspace_min_m").finite("workspace_max_m").finite("joint_min_rad").finite("joint_max_rad");
  if (g.has_arm()) check_arm(c, "arm");
  if (g.joint_min_rad_size() == 2 && g.joint_max_rad_size() == 2)
    for (int i = 0; i < 2; ++i)
      if (!(g.joint_min_rad(i) < g.joint_max_rad(i)))
        c.fail("joint_max_rad", "[" + std::to_string(i) + "] must be above joint_min_rad[" + std::to_string(i) + "]");
  if (g.workspace_min_m_size() != g.workspace_max_m_size())
    c.fail("workspace_max_m", "and workspace_min_m must both be empty or both have 2 values");
  else if (g.workspace_min_m_size() == 2)
    for (int i = 0; i < 2; ++i)
      if (!(g.workspace_min_m(i) < g.workspace_max_m(i)))
        c.fail("workspace_max_m", std::string("[") + (i ? "y" : "x") + "] must be above workspace_min_m's");
  const std::string& a = g.robot_address();
  const size_t colon = a.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == a.size() ||
      a.find_first_not_of("0123456789", colon + 1) != std::string::npos || std::stoul(a.substr(colon + 1)) > 65535)
    c.fail("robot_address", "must be host:port with a port in [0, 65535] (got '" + a + "')");
  if (g.calibration().counts_per_rad_size() > 0) validate(g.calibration(), src);  // throws with its own lines
  c.all_finite().throw_if_any();
}

void validate(const config::GatewayCalibration& g, const ConfigSource* src) {
  Checker c(g, src);
  c.count("counts_per_rad", 2, 2).positive("counts_per_rad").count("force_n_per_count", 2, 2)
      .count("torque_nm_per_count", 2, 2).positive("torque_nm_per_count").in_range("torque_max_count", 1, 127)
      .count("encoder_offset_counts", 0, 2).count("force_offset_n", 0, 2).non_negative("velocity_filter_hz");
  c.all_finite().throw_if_any();
}

void validate(const config::EmulatorConfig& e, const ConfigSource* src) {
  validate(e.plant(), src);
  Checker c(e, src);
  c.in_range("faults.lost", 0.0, 1.0).in_range("faults.delayed", 0.0, 1.0).in_range("faults.duplicated", 0.0, 1.0)
      .in_range("faults.reordered", 0.0, 1.0).in_range("faults.corrupted", 0.0, 1.0).non_negative("idle_exit_s")
      .in_range("listen_port", 0, 65535);
  c.all_finite().throw_if_any();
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
