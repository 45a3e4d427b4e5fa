// The plant seam (as ros2_control's SystemInterface): what the sim plant and the hardware gateway
// both implement, so that one plant driver (components/dds/plant_driver.h) owns the lockstep master and
// the real-time tick for either, and nothing else in the stack can tell them apart.
#pragma once

#include <cstdint>
#include <string>

#include "component.h"

namespace foresight {

// What a plant gives at one step. The driver sets robot_id, seq and stamp_ns.
struct PlantReading {
  foresight_msg_JointState joint_state{};  // measured joint angles and speeds
  foresight_msg_RawWrench raw_wrench{};    // force sensor as measured (offset, noise, quantization)
  foresight_msg_PlantTruth truth{};        // the exact state: only where has_truth()
};

// A plant's own counters for Health.
struct PlantHealth {
  uint64_t clamped = 0;   // commands limited (amplifier saturation, safety limits)
  uint64_t faults = 0;    // faults detected (a gateway's link, checksum, watchdog)
  bool failed = false;    // the plant cannot go on (state not finite, link dead)
  std::string message;    // why, when failed; or a summary
};

// A plant: the sim plant (plant/sim_plant.h) or the hardware gateway. Copy and move are deleted for
// implementations that own a device or a socket.
class PlantInterface {
 public:
  virtual ~PlantInterface() = default;
  // Back to the initial state (sim) or re-arms the link (gateway).
  virtual void reset() = 0;
  // The seam's configure/activate step, called once by the driver (the plant driver, the in-memory
  // loop) before step 0, once the components it waits for are ready: makes the plant ready to run
  // from its initial state, or throws std::runtime_error saying why it cannot (the run then fails
  // with that reason). By default reset(): the sim goes to its initial state; the gateway opens and
  // checks its link (reset frames until the robot answers, within runtime.start_timeout_s).
  virtual void activate() { reset(); }
  // The state of the current step.
  virtual void read(PlantReading* r) = 0;
  // Applies the command of the current step, N·m; the sim integrates one control period.
  virtual void write(const double tau_nm[2]) = 0;
  // Real time, a period in which no new command came: applies the held one again (the sim, as
  // write); a gateway counts the period toward its watchdog (no valid command).
  virtual void hold(const double tau_nm[2]) { write(tau_nm); }
  // Whether read() fills the truth (the sim does; hardware cannot).
  virtual bool has_truth() const = 0;
  // Whether the plant cannot go on (checked every step: no allocation, no formatting).
  virtual bool failed() const = 0;
  // Counters and a message (formatted: for Health at the end, or once it failed).
  virtual PlantHealth health() const = 0;
  // At the end of a run: why it cannot count as done although the plant went on (a gateway still
  // latched in its safe state); empty if nothing.
  virtual std::string end_fault() const { return ""; }
};

// The plant side of the loop's topics: publishes a reading as step k and finds the command that
// answers step k. Shared by the DDS plant driver and the in-memory loop.
class PlantPorts final : public Component {
 public:
  PlantPorts(std::string name, uint32_t robot_id, bool publish_truth);
  // Publishes r as step k at stamp_ns: truth first (evaluation never lacks a state a controller saw).
  void publish(PlantReading& r, uint64_t k, int64_t stamp_ns);
  // The command of step k (lockstep), into tau_nm; false if it has not come.
  bool command_for(uint64_t k, double tau_nm[2]);
  // Real time: the newest command of a step ≤ k into tau_nm (its step into *seq when given); true if
  // it is step k's.
  bool newest_command(uint64_t k, double tau_nm[2], bool* any, uint64_t* seq = nullptr);
  bool step(const StepInfo&) override { return false; }
  uint64_t rejected() const { return cmd_.rejected(); }

 private:
  bool truth_;
  Out<foresight_msg_PlantTruth> truth_w_;
  Out<foresight_msg_RawWrench> raw_w_;
  Out<foresight_msg_JointState> js_w_;
  In<foresight_msg_JointTorqueCommand> cmd_;
};

}  // namespace foresight
