// The hardware gateway behind the plant seam (components/framework/plant_interface.h): command frames out,
// state frames in (gateway/PROTOCOL.md), counts converted to SI with a calibration, and the safety
// rules between the stack and the robot. has_truth() is false: hardware cannot know its true state.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config.pb.h"
#include "frame_mac.h"
#include "gateway_config.h"
#include "plant/arm.h"
#include "plant/sensors.h"
#include "plant_interface.h"
#include "protocol.h"
#include "udp.h"
#include "watchdog.h"

namespace foresight::gateway {

// Every rule's and the link's counters (reported in Health's message and by the gateway process).
struct GatewayCounters {
  uint64_t state_frames = 0;      // accepted state frames
  uint64_t foreign = 0;           // dropped: a datagram from an address other than robot_address
  uint64_t bad_checksum = 0;      // dropped: CRC mismatch
  uint64_t bad_version = 0;       // dropped: unknown protocol version
  uint64_t bad_frame = 0;         // dropped: short, long, wrong type, malformed
  uint64_t bad_mac = 0;           // dropped: the HMAC tag does not match (mac_key_file set)
  uint64_t old_session = 0;       // dropped: a valid tag of another session than this link's (a replay)
  uint64_t out_of_order = 0;      // dropped: seq <= the newest accepted (stale, duplicated, reordered, replayed)
  uint64_t implausible = 0;       // dropped: a reading the arm cannot give (sensor fault; sensor_bounds)
  uint64_t missing = 0;           // steps with no new state frame (lost, delayed, dead link)
  uint64_t frozen = 0;            // frames of a frozen sensor: every count identical over frozen_fresh_samples fresh force samples
  uint64_t nonfinite = 0;         // commands with a NaN or Inf (torque 0; not held over)
  uint64_t torque_clamped = 0;    // commands limited to torque_limit_nm
  uint64_t rate_clamped = 0;      // commands limited by torque_rate_limit_nm_s
  uint64_t joint_limited = 0;     // commands cut because they drove a joint beyond its limit
  uint64_t workspace_limited = 0; // commands cut because they drove the tip further out of the workspace
  uint64_t wall_limited = 0;      // commands cut because they drove the tip deeper past max_penetration_m
  uint64_t held_periods = 0;      // periods without a valid command in which the last valid one was replayed
  uint64_t zeroed_periods = 0;    // periods without a valid command sent as torque 0, unlatched
  uint64_t longest_gap_periods = 0;  // the longest run of periods in a row without a valid command
  uint64_t watchdog_trips = 0;    // watchdog latched (latch_periods without a valid command, or watchdog_timeout_s)
  uint64_t estop = 0;             // steps with the emergency stop engaged
  uint64_t safe_commands = 0;     // commands sent as torque 0, disabled
  uint64_t resets = 0;            // explicit resets (reset_file, SIGUSR2) that cleared the latches
};

// The gateway: a PlantInterface talking to the robot over UDP.
class Gateway final : public PlantInterface {
 public:
  // Binds listen_port (0: ephemeral) and aims at robot_address, the only address state frames are
  // taken from; loads mac_key_file (a path as given: the gateway process resolves it). `realtime`:
  // reads wait at most a fraction of a period and the wall-clock watchdog is armed.
  Gateway(const config::GatewayConfig& cfg, bool realtime);
  ~Gateway() override;
  Gateway(const Gateway&) = delete;
  Gateway& operator=(const Gateway&) = delete;
  // Re-arms the link: sends reset frames (a new session) until the robot answers; clears the latches.
  void reset() override;
  void read(PlantReading* r) override;
  void write(const double tau_nm[2]) override;
  // No new command this period: the watchdog's period without a valid command (the last valid
  // command replayed for at most hold_periods, then torque 0; the driver's held tau is not used).
  void hold(const double tau_nm[2]) override;
  bool has_truth() const override { return false; }
  bool failed() const override { return link_dead_; }
  PlantHealth health() const override;
  // A watchdog or emergency-stop latch still set: the arm was held at zero torque to the end.
  std::string end_fault() const override;
  const GatewayCounters& counters() const { return n_; }
  // The UDP port the gateway listens on (listen_port, or the ephemeral one).
  uint16_t port() const { return sock_.port(); }
  bool watchdog_latched() const { return wd_.latched(); }
  // The watchdog's state (periods in a row without a valid command, its settings).
  const Watchdog& watchdog() const { return wd_; }
  // The bounds of a possible reading (from the configuration).
  const SensorBounds& sensor_bounds() const { return bounds_; }
  // The last command frame sent (what the robot was told).
  const CommandFrame& last_command() const { return last_cmd_; }
  // This link's session (authenticated link; a new one at each reset).
  uint64_t session() const { return session_; }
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
  // One datagram (a recv result n): decoded, authenticated, of this session, into *f; counts what
  // it drops. The seq is the caller's to check.
  bool take(const uint8_t* p, long n, StateFrame* f);
  // Whether the frame's reading is one the arm can give (sensor_bounds); counts and notes a fault.
  bool plausible(const StateFrame& f);
  void apply(const double tau_nm[2], bool fresh);  // write (fresh) or hold
  bool reset_requested();                          // the reset file appeared or SIGUSR2 came (consumed)
  void accept(const StateFrame& f, int64_t rx_ns);
  void send_command(const double tau_nm[2], bool enable, bool reset = false);
  bool estop_engaged();
  // The Cartesian rules (workspace, wall): returns bit 1 if the workspace cut tau, bit 2 the wall.
  int cartesian_limits(double tau_nm[2]) const;
  config::GatewayConfig cfg_;
  config::GatewayCalibration cal_;
  bool realtime_;
  double period_s_;
  UdpSocket sock_;
  std::unique_ptr<FrameMac> mac_;  // set: every frame authenticated
  uint64_t session_ = 0;
  plant::LowPass1 vel_filter_;
  GatewayCounters n_;
  SensorBounds bounds_;
  bool armed_ = false;
  StateFrame st_{};                // newest accepted state frame
  bool fresh_ = false;             // st_ not yet read
  int64_t st_rx_ns_ = 0;
  double q_rad_[2] = {0, 0}, qd_rad_s_[2] = {0, 0}, q_prev_rad_[2] = {0, 0}, force_n_[2] = {0, 0};
  bool force_fresh_ = false;
  uint32_t same_fresh_run_ = 0;    // fresh force samples since the counts last changed (frozen sensor)
  plant::ArmParams arm_;
  uint32_t missing_run_ = 0;       // consecutive steps without a new frame
  uint32_t fault_run_ = 0;         // consecutive impossible frames
  // The impossible reading that failed the link: what (1 position, 2 speed, 3 force), which joint or
  // axis, its value, the bound it broke and the run it ended (for the failure's message).
  int fault_kind_ = 0, fault_index_ = 0;
  double fault_value_ = 0, fault_bound_ = 0;
  uint32_t fault_failed_run_ = 0;
  bool link_dead_ = false;
  bool sensor_failed_ = false;     // the link failed on impossible readings (not on missing frames)
  size_t last_bad_size_ = 0;       // the size of the last datagram refused as short or long
  uint32_t cmd_seq_ = 0;
  CommandFrame last_cmd_{};
  double last_tau_nm_[2] = {0, 0}; // last torque sent (rate limit)
  double held_tau_nm_[2] = {0, 0}; // the last valid command (replayed while the watchdog holds)
  Watchdog wd_;
  int64_t last_valid_ns_ = 0;
  bool estop_latched_ = false;
  bool estop_said_ = false;  // its engagement was logged (once per latch)
  bool valid_since_reset_ = true;  // a valid command came since the last explicit reset (for its message)
  bool refused_reported_ = false;  // said once per latch that valid commands are refused until a reset
  bool zero_reported_ = false;     // said once per gap that the hold ran out
  uint64_t last_valid_read_ = 0;   // reads_ at the last valid command
  uint64_t held_at_valid_ = 0;     // the watchdog's held count at the last valid command
  uint64_t wd_latched_read_ = 0;   // reads_ when the watchdog last latched
  uint64_t reads_ = 0;
  std::vector<int64_t> latency_ns_;
};

// The calibration of the default robot (the emulator of the default plant): counts per rad from the
// encoders' counts per revolution, the force ADC's and the torque DAC's steps.
config::GatewayCalibration default_calibration();

// SIGUSR1 raises the emergency stop of the gateway process, SIGUSR2 resets its latches.
void install_estop_signal();

}  // namespace foresight::gateway
