// The hardware gateway behind the plant seam (components/plant_interface.h): command frames out,
// state frames in (gateway/PROTOCOL.md), counts converted to SI with a calibration, and the safety
// rules between the stack and the robot. has_truth() is false: hardware cannot know its true state.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "config.pb.h"
#include "plant/arm.h"
#include "plant/sensors.h"
#include "plant_interface.h"
#include "protocol.h"
#include "udp.h"

namespace foresight::gateway {

// Every rule's and the link's counters (reported in Health's message and by the gateway process).
struct GatewayCounters {
  uint64_t state_frames = 0;      // accepted state frames
  uint64_t bad_checksum = 0;      // dropped: CRC mismatch
  uint64_t bad_version = 0;       // dropped: unknown protocol version
  uint64_t bad_frame = 0;         // dropped: short, long, wrong type, malformed
  uint64_t out_of_order = 0;      // dropped: seq <= the newest accepted (stale, duplicated, reordered)
  uint64_t missing = 0;           // steps with no new state frame (lost, delayed, dead link)
  uint64_t frozen = 0;            // frames of a frozen sensor: every count identical over frozen_fresh_samples fresh force samples
  uint64_t nonfinite = 0;         // commands with a NaN or Inf (replaced by 0)
  uint64_t torque_clamped = 0;    // commands limited to torque_limit_nm
  uint64_t rate_clamped = 0;      // commands limited by torque_rate_limit_nm_s
  uint64_t joint_limited = 0;     // commands cut because they drove a joint beyond its limit
  uint64_t workspace_limited = 0; // commands cut because they drove the tip further out of the workspace
  uint64_t wall_limited = 0;      // commands cut because they drove the tip deeper past max_penetration_m
  uint64_t watchdog_trips = 0;    // watchdog latched (no valid command for watchdog_periods)
  uint64_t estop = 0;             // steps with the emergency stop engaged
  uint64_t safe_commands = 0;     // commands sent as torque 0, disabled
  uint64_t resets = 0;            // explicit resets (reset_file, SIGUSR2) that cleared the latches
};

// The gateway: a PlantInterface talking to the robot over UDP.
class Gateway final : public PlantInterface {
 public:
  // Binds listen_port (0: ephemeral) and aims at robot_address. `realtime`: reads wait at most a
  // fraction of a period and the wall-clock watchdog is armed.
  Gateway(const config::GatewayConfig& cfg, bool realtime);
  Gateway(const Gateway&) = delete;
  Gateway& operator=(const Gateway&) = delete;
  // Re-arms the link: sends reset frames until the robot answers; clears the latches.
  void reset() override;
  void read(PlantReading* r) override;
  void write(const double tau_nm[2]) override;
  // No new command this period: the held one again, counted toward the watchdog; torque 0 after a
  // reset until a new valid command comes.
  void hold(const double tau_nm[2]) override;
  bool has_truth() const override { return false; }
  bool failed() const override { return link_dead_; }
  PlantHealth health() const override;
  // A watchdog or emergency-stop latch still set: the arm was held at zero torque to the end.
  std::string end_fault() const override;
  const GatewayCounters& counters() const { return n_; }
  bool watchdog_latched() const { return wd_latched_; }
  // The last command frame sent (what the robot was told).
  const CommandFrame& last_command() const { return last_cmd_; }
  // State frame receipt → command frame sent, ns, one per answered frame.
  const std::vector<int64_t>& latencies_ns() const { return latency_ns_; }
  // "p50 … p99 … max …" of latencies_ns(), µs.
  std::string latency_summary() const;
  // Engages the emergency stop (as the estop file or SIGUSR1 do); cleared only by a reset.
  void emergency_stop() { estop_latched_ = true; }
  // The explicit reset (as the reset file or SIGUSR2 do): clears the watchdog and emergency-stop
  // latches; torque flows again from the next valid command.
  void clear_latches();

 private:
  bool receive(int64_t timeout_ns);  // takes every waiting frame; true if a new one was accepted
  void apply(const double tau_nm[2], bool fresh);  // write (fresh) or hold
  bool reset_requested();                          // the reset file appeared or SIGUSR2 came (consumed)
  void accept(const StateFrame& f, int64_t rx_ns);
  void send_command(const double tau_nm[2], bool enable);
  bool estop_engaged();
  // The Cartesian rules (workspace, wall): returns bit 1 if the workspace cut tau, bit 2 the wall.
  int cartesian_limits(double tau_nm[2]) const;
  config::GatewayConfig cfg_;
  config::GatewayCalibration cal_;
  bool realtime_;
  double period_s_;
  UdpSocket sock_;
  plant::LowPass1 vel_filter_;
  GatewayCounters n_;
  bool armed_ = false;
  StateFrame st_{};                // newest accepted state frame
  bool fresh_ = false;             // st_ not yet read
  int64_t st_rx_ns_ = 0;
  double q_rad_[2] = {0, 0}, qd_rad_s_[2] = {0, 0}, q_prev_rad_[2] = {0, 0}, force_n_[2] = {0, 0};
  bool force_fresh_ = false;
  uint32_t same_fresh_run_ = 0;    // fresh force samples since the counts last changed (frozen sensor)
  plant::ArmParams arm_;
  uint32_t missing_run_ = 0;       // consecutive steps without a new frame
  bool link_dead_ = false;
  uint32_t cmd_seq_ = 0;
  CommandFrame last_cmd_{};
  double last_tau_nm_[2] = {0, 0}; // last torque sent (rate limit)
  uint32_t reads_since_valid_ = 0; // watchdog, in periods
  int64_t last_valid_ns_ = 0;
  bool wd_latched_ = false;
  bool estop_latched_ = false;
  bool valid_since_reset_ = true;  // a valid command came since the last explicit reset (else hold sends 0)
  bool refused_reported_ = false;  // said once per latch that valid commands are refused until a reset
  uint64_t last_valid_read_ = 0;   // reads_ at the last valid command
  uint64_t wd_latched_read_ = 0;   // reads_ when the watchdog last latched
  uint64_t valid_commands_ = 0;    // valid commands so far (the period watchdog arms after watchdog_arm_commands)
  uint64_t reads_ = 0;
  std::vector<int64_t> latency_ns_;
};

// The calibration of the default robot (the emulator of the default plant): counts per rad from the
// encoders' counts per revolution, the force ADC's and the torque DAC's steps.
config::GatewayCalibration default_calibration();

// SIGUSR1 raises the emergency stop of the gateway process, SIGUSR2 resets its latches.
void install_estop_signal();

}  // namespace foresight::gateway
