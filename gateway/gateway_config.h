// The hardware gateway's and the emulator's configuration beside them: the default GatewayConfig
// and EmulatorConfig, their checks, and what is derived from them (the bounds of a possible state
// frame, the slowest start a gateway tolerates, the link's key).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config.h"
#include "config.pb.h"

namespace foresight {

// The full default of the gateway (robot at 127.0.0.1:15000; watchdog: the last valid command held
// for 5 periods, then torque 0, latched after 20 periods in a row and after 50 ms of wall time;
// torque limits N·m, 1e5 N·m/s rate limit, joint limits ±3.2 rad, the thesis arm, tip box
// x [0, 0.48] y [-0.35, 0.35] m and radius 0.48 m, at most 10 mm into the default wall, frozen sensor
// after 8 fresh force samples without a count changing; impossible readings beyond the joint limits
// by 2π rad (a full turn) or faster than the derived speed bound, 3 in a row fail the link; no frame MAC).
config::GatewayConfig default_gateway();

// Checks (ranges, NaN/inf refused, min below max, host:port, the watchdog's periods against each
// other and the wall-clock rule); throw ConfigError naming the file, line and field at fault.
void validate(const config::GatewayConfig& g, const ConfigSource* src);
void validate(const config::GatewayCalibration& c, const ConfigSource* src);
// The emulator's checks, an idle limit shorter than slowest_start_s(plant.runtime) among them.
void validate(const config::EmulatorConfig& e, const ConfigSource* src);

// The full default of the emulator (the default plant on port 15000, real time, no faults, the
// idle limit derived from the runtime, its watchdog 20 periods as the gateway's latch).
config::EmulatorConfig default_emulator();

// How long a gateway waits for the robot to answer its reset, s: max(1, runtime.start_timeout_s).
double reset_window_s(const config::RuntimeConfig& rt);
// The slowest start a gateway of this runtime tolerates before its link is armed, s: discovery
// (runtime.start_timeout_s, its wait for the other components) then the reset window. A robot
// (the emulator) that leaves sooner for want of a command can leave a slow start with no robot.
double slowest_start_s(const config::RuntimeConfig& rt);
// The emulator's idle limit, s: idle_exit_s, never below slowest_start_s(plant.runtime) (0: that).
double emulator_idle_limit_s(const config::EmulatorConfig& e);

// The bounds outside which a state frame's reading is physically impossible: a sensor fault
// (gateway/PROTOCOL.md, "Sensor faults"). Per joint; ±inf where the configuration sets none.
struct SensorBounds {
  double q_min_rad[2], q_max_rad[2];  // joint limits widened by sensor_margin_rad
  double qd_max_rad_s[2];             // fastest joint speed: max_joint_speed_rad_s, else derived
};
// From the configuration: with no max_joint_speed_rad_s, the speed the actuators' work over the
// joints' widened ranges could at most give the arm from rest (½ q̇ᵀ M q̇ ≤ Σ τ_lim,i · span_i, with
// the smallest eigenvalue of M(q) over q2: |q̇| ≤ sqrt(2 W / λ_min)), times 2; +inf without joint limits.
SensorBounds sensor_bounds(const config::GatewayConfig& g);

// The link's shared secret from a file of hex digits (whitespace ignored): at least 64 digits (32
// bytes), an even number, and the file readable by its owner only. Throws std::runtime_error
// naming the file and what is wrong (and how to make one).
std::vector<uint8_t> load_mac_key(const std::string& path);

}  // namespace foresight
