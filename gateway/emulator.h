// The hardware emulator: the sim plant's physics (plant/plant.h) behind the wire protocol
// (gateway/PROTOCOL.md), with the hardware's quantization and injectable link faults.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <vector>

#include "config.pb.h"
#include "frame_mac.h"
#include "plant/plant.h"
#include "protocol.h"
#include "udp.h"

namespace foresight::gateway {

// What the emulator saw and did, for its log and for tests.
struct EmulatorCounters {
  uint64_t steps = 0;            // physics steps
  uint64_t commands = 0;         // valid command frames applied
  uint64_t bad_frames = 0;       // command frames not kOk (dropped)
  uint64_t stale_commands = 0;   // command frames with seq <= the last applied (dropped)
  uint64_t foreign = 0;          // datagrams from an address other than the gateway's (dropped)
  uint64_t bad_mac = 0;          // command frames whose HMAC tag does not match (dropped)
  uint64_t old_session = 0;      // authenticated frames of another session, or a reset replayed while the link is live (dropped)
  uint64_t watchdog_trips = 0;   // real time: periods without a command latched torque 0
  uint64_t lost = 0, delayed = 0, duplicated = 0, reordered = 0, corrupted = 0, frozen = 0, dead = 0;
};

// The robot side: the physics as counts (pure; the faults are in EmulatorLink).
class EmulatorRobot {
 public:
  explicit EmulatorRobot(const config::PlantConfig& plant);
  // Back to the initial state; the frame of step 0.
  StateFrame reset();
  // Applies one command for one control period; the frame of the new step.
  StateFrame step(const CommandFrame& c, bool watchdog_latched);
  const plant::PlantModel& model() const { return model_; }
  const plant::PlantData& data() const { return data_; }

 private:
  StateFrame frame(uint32_t status) const;
  plant::PlantModel model_;
  plant::PlantData data_;
  uint32_t seq_ = 0;
  double dac_lsb_nm_[2] = {1, 1};
};

// The emulator process's body: robot + UDP + faults, lockstep or on the wall clock. Command frames
// are taken from gateway_address only (or, without one, from the sender of the first valid reset).
class Emulator {
 public:
  // Binds listen_port; loads mac_key_file (a path as given: the emulator process resolves it).
  explicit Emulator(const config::EmulatorConfig& cfg);
  ~Emulator();
  Emulator(const Emulator&) = delete;
  Emulator& operator=(const Emulator&) = delete;
  uint16_t port() const { return sock_.port(); }
  // Serves until the run's steps are done (real time: and the link quiet for 0.25 s), the link is
  // idle for emulator_idle_limit_s (gateway_config.h), or *stop (may be null). Exit code.
  int run(const std::atomic<bool>* stop);
  const EmulatorCounters& counters() const { return n_; }
  const EmulatorRobot& robot() const { return robot_; }

 private:
  bool handle(const uint8_t* p, long n, CommandFrame* c);  // decodes, authenticates, checks session and seq, counts
  void send(StateFrame f);                                  // through the faults
  void flush_due();
  config::EmulatorConfig cfg_;
  EmulatorRobot robot_;
  UdpSocket sock_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u01_{0.0, 1.0};
  EmulatorCounters n_;
  uint64_t frames_ = 0;          // state frames produced
  uint32_t last_cmd_seq_ = 0;
  bool have_cmd_ = false;
  std::unique_ptr<FrameMac> mac_;  // set: every frame authenticated
  uint64_t session_ = 0;           // the session of the last reset taken
  bool size_reported_ = false;     // said that a frame of the other MAC mode's size came
  bool reset_open_ = true;         // authenticated: any reset is taken (not armed yet, or the robot's watchdog latched)
  StateFrame frozen_{};
  struct Pending {
    uint64_t due;
    std::vector<uint8_t> bytes;
  };
  std::deque<Pending> pending_;  // delayed and reordered frames
};

}  // namespace foresight::gateway
