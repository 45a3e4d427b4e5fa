// Test doubles of the component framework's seams (tests/components/): a PlantInterface that records
// what its driver asks of it, and a component that answers each step's state with a command naming it.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "component.h"
#include "config.pb.h"
#include "plant_interface.h"

namespace foresight::fakes {

// Steps of the plant driver's test runs (20 ms at 1 kHz).
inline constexpr uint64_t kSteps = 20;

// The runtime of the plant driver's test runs: robot 1, 1 ms periods, kSteps steps.
inline config::RuntimeConfig runtime(config::ClockMode clock) {
  config::RuntimeConfig r;
  r.set_robot_id(1);
  r.set_clock(clock);
  r.set_control_period_s(0.001);
  r.set_duration_s(0.001 * static_cast<double>(kSteps));
  r.set_start_timeout_s(20.0);
  r.set_step_timeout_s(10.0);
  return r;
}

// A plant that records what the driver asks of it; its joint angles at step k are (k, -k) mrad.
class FakePlant final : public PlantInterface {
 public:
  explicit FakePlant(bool truth) : truth_(truth) {}
  void reset() override { log.push_back("reset"); }
  void activate() override {
    log.push_back("activate");
    if (!activate_error.empty()) throw std::runtime_error(activate_error);
  }
  void read(PlantReading* r) override {
    log.push_back("read");
    r->joint_state.q_rad[0] = 1e-3 * static_cast<double>(reads);
    r->joint_state.q_rad[1] = -1e-3 * static_cast<double>(reads);
    r->truth.q_rad[0] = r->joint_state.q_rad[0];
    ++reads;
  }
  void write(const double tau_nm[2]) override {
    log.push_back("write");
    written.push_back({tau_nm[0], tau_nm[1]});
    if (fail_after > 0 && written.size() >= fail_after) failed_ = true;
  }
  void hold(const double tau_nm[2]) override {
    log.push_back("hold");
    held.push_back({tau_nm[0], tau_nm[1]});
  }
  bool has_truth() const override { return truth_; }
  bool failed() const override { return failed_; }
  PlantHealth health() const override {
    PlantHealth h;
    h.failed = failed_;
    h.message = failed_ ? "fake: the link died" : "fake: fine";
    return h;
  }
  std::string end_fault() const override { return end_fault_; }

  std::vector<std::string> log;
  std::vector<std::array<double, 2>> written, held;
  uint64_t reads = 0;
  std::string activate_error, end_fault_;
  size_t fail_after = 0;

 private:
  bool truth_;
  bool failed_ = false;
};

// Answers the state of step k with tau = 1000 · q (N·m): each command names the state it answers.
// With `throw_at`, its step of that step throws instead (a law that fails).
class Echo final : public Component {
 public:
  explicit Echo(uint64_t throw_at = UINT64_MAX) : Component("echo", 1), throw_at_(throw_at) {
    declare(js_);
    declare(cmd_w_);
  }
  bool step(const StepInfo& s) override {
    if (s.seq == throw_at_) throw std::runtime_error("the law diverged at step " + std::to_string(s.seq));
    foresight_msg_JointTorqueCommand c{};
    c.seq = s.seq;
    c.stamp_ns = s.stamp_ns;
    c.tau_nm[0] = 1000.0 * js_.get()->q_rad[0];
    c.tau_nm[1] = 1000.0 * js_.get()->q_rad[1];
    cmd_w_.write(c);
    return true;
  }

 private:
  uint64_t throw_at_;
  In<foresight_msg_JointState> js_;
  Out<foresight_msg_JointTorqueCommand> cmd_w_;
};

}  // namespace foresight::fakes
