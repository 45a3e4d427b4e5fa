#include "gateway_config.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "plant/arm.h"
#include "plant/plant_config.h"

namespace foresight {

namespace {

// Whether a is "host:port" with a port in [0, 65535].
bool host_port(const std::string& a) {
  const size_t colon = a.rfind(':');
  return !(colon == std::string::npos || colon == 0 || colon + 1 == a.size() || colon + 6 < a.size() ||
           a.find_first_not_of("0123456789", colon + 1) != std::string::npos || std::stoul(a.substr(colon + 1)) > 65535);
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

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
  g.set_hold_periods(5);
  g.set_latch_periods(20);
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
  g.set_sensor_margin_rad(2.0 * std::numbers::pi);  // a full turn past a soft limit
  g.set_sensor_fault_frames(3);
  return g;
}

void validate(const config::GatewayConfig& g, const ConfigSource* src) {
  Checker c(g, src);
  check_runtime(c, "");
  c.count("torque_limit_nm", 2, 2).positive("torque_limit_nm").non_negative("torque_rate_limit_nm_s")
      .count("joint_min_rad", 0, 2).count("joint_max_rad", 0, 2).positive("reply_timeout_s")
      .non_negative("watchdog_timeout_s").in_range("listen_port", 0, 65535).in_range("latch_periods", 1, 1000)
      .in_range("hold_periods", 0, 999).in_range("sensor_margin_rad", 0.0, 4.0 * std::numbers::pi)
      .count("max_joint_speed_rad_s", 0, 2).positive("max_joint_speed_rad_s").in_range("sensor_fault_frames", 1, 1000)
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
  if (!host_port(g.robot_address()))
    c.fail("robot_address", "must be host:port with a port in [0, 65535] (got '" + g.robot_address() + "')");
  // The watchdog: the hold ends before the latch, and the wall-clock rule does not latch inside the
  // periods the period rule rides through.
  const double period_s = g.runtime().control_period_s();
  if (g.hold_periods() >= g.latch_periods() && g.latch_periods() > 0)
    c.fail("hold_periods", "must be below latch_periods (" + std::to_string(g.latch_periods()) + "): the held command stops "
           "before the watchdog latches (got " + std::to_string(g.hold_periods()) + ")");
  if (period_s > 0 && g.hold_periods() * period_s > 0.1 + 1e-12)
    c.fail("hold_periods", "holds the last command for " + num(g.hold_periods() * period_s) + " s at runtime.control_period_s " +
           num(period_s) + " s: at most 0.1 s of a replayed command (got " + std::to_string(g.hold_periods()) + ")");
  if (period_s > 0 && g.watchdog_timeout_s() > 0 && g.watchdog_timeout_s() < g.latch_periods() * period_s - 1e-12)
    c.fail("watchdog_timeout_s", "must be 0 (off) or at least latch_periods x runtime.control_period_s = " +
           num(g.latch_periods() * period_s) + " s, else it latches inside the periods the watchdog rides through (got " +
           num(g.watchdog_timeout_s()) + ")");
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
  validate(e.plant(), nested_source(src, e, "plant").get());
  Checker c(e, src);
  c.in_range("faults.lost", 0.0, 1.0).in_range("faults.delayed", 0.0, 1.0).in_range("faults.duplicated", 0.0, 1.0)
      .in_range("faults.reordered", 0.0, 1.0).in_range("faults.corrupted", 0.0, 1.0).non_negative("idle_exit_s")
      .in_range("listen_port", 0, 65535).in_range("watchdog_periods", 0, 1000);
  const double slowest = slowest_start_s(e.plant().runtime());
  if (e.idle_exit_s() > 0 && e.idle_exit_s() < slowest)
    c.fail("idle_exit_s", "is shorter than the slowest start a gateway of this runtime tolerates, " + num(slowest) +
           " s (runtime.start_timeout_s " + num(e.plant().runtime().start_timeout_s()) + " s of discovery, then " +
           num(reset_window_s(e.plant().runtime())) + " s for the reset's answer): the emulator would leave before a slow "
           "start's reset comes; 0 takes that bound (got " + num(e.idle_exit_s()) + ")");
  if (!e.gateway_address().empty() && !host_port(e.gateway_address()))
    c.fail("gateway_address", "must be empty or host:port with a port in [0, 65535] (got '" + e.gateway_address() + "')");
  c.all_finite().throw_if_any();
}

config::EmulatorConfig default_emulator() {
  config::EmulatorConfig e;
  *e.mutable_plant() = default_plant();
  e.set_listen_port(15000);
  e.set_lockstep(false);
  e.mutable_faults();
  e.set_seed(1);
  e.set_idle_exit_s(0.0);  // slowest_start_s of its runtime
  e.set_watchdog_periods(20);
  return e;
}

double reset_window_s(const config::RuntimeConfig& rt) { return std::max(1.0, rt.start_timeout_s()); }

double slowest_start_s(const config::RuntimeConfig& rt) { return std::max(0.0, rt.start_timeout_s()) + reset_window_s(rt); }

double emulator_idle_limit_s(const config::EmulatorConfig& e) {
  return std::max(e.idle_exit_s(), slowest_start_s(e.plant().runtime()));
}

SensorBounds sensor_bounds(const config::GatewayConfig& g) {
  SensorBounds b;
  const bool limits = g.joint_min_rad_size() == 2 && g.joint_max_rad_size() == 2;
  const double m = g.sensor_margin_rad();
  double work_j = 0.0;  // what the actuators can do over the widened ranges, J
  for (int i = 0; i < 2; ++i) {
    b.q_min_rad[i] = limits ? g.joint_min_rad(i) - m : -INFINITY;
    b.q_max_rad[i] = limits ? g.joint_max_rad(i) + m : INFINITY;
    const double tau = g.torque_limit_nm_size() == 2 ? std::abs(g.torque_limit_nm(i)) : INFINITY;
    work_j += tau * (b.q_max_rad[i] - b.q_min_rad[i]);
  }
  // The smallest eigenvalue of M(q) over the elbow angle (M does not depend on q1), kg·m².
  const plant::ArmParams arm = plant::arm_params(g.has_arm() ? g.arm() : default_arm());
  double lambda_min = INFINITY;
  for (int k = 0; k < 720; ++k) {
    const double q2 = 2.0 * std::numbers::pi * k / 720.0;
    const Eigen::SelfAdjointEigenSolver<plant::Mat2> es(plant::mass_matrix(arm, plant::Vec2(0.0, q2)), Eigen::EigenvaluesOnly);
    lambda_min = std::min(lambda_min, es.eigenvalues()[0]);
  }
  const double derived = std::isfinite(work_j) && lambda_min > 0 ? 2.0 * std::sqrt(2.0 * work_j / lambda_min) : INFINITY;
  for (int i = 0; i < 2; ++i)
    b.qd_max_rad_s[i] = g.max_joint_speed_rad_s_size() == 2 ? g.max_joint_speed_rad_s(i) : derived;
  return b;
}

std::vector<uint8_t> load_mac_key(const std::string& path) {
  auto fail = [&](const std::string& why) {
    throw std::runtime_error("mac_key_file '" + path + "': " + why +
                             " (make one with: openssl rand -hex 32 > FILE; chmod 600 FILE)");
  };
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) fail("cannot be read");
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%03o", static_cast<unsigned>(st.st_mode & 0777));
    fail(std::string("is readable or writable by others than its owner (mode ") + mode + "): a shared secret must not be");
  }
  std::ifstream f(path);
  if (!f) fail("cannot be read");
  std::string hex;
  for (char ch; f.get(ch);) {
    if (std::isspace(static_cast<unsigned char>(ch))) continue;
    if (!std::isxdigit(static_cast<unsigned char>(ch))) fail(std::string("holds '") + ch + "', not a hex digit");
    hex += ch;
  }
  if (hex.size() % 2 != 0) fail("holds an odd number of hex digits (" + std::to_string(hex.size()) + ")");
  if (hex.size() < 64) fail("holds " + std::to_string(hex.size()) + " hex digits: a key needs at least 64 (32 bytes)");
  std::vector<uint8_t> key(hex.size() / 2);
  for (size_t i = 0; i < key.size(); ++i) key[i] = static_cast<uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
  return key;
}

}  // namespace foresight
