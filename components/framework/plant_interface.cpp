#include "plant_interface.h"

namespace foresight {

PlantPorts::PlantPorts(std::string name, uint32_t robot_id, bool publish_truth)
    : Component(std::move(name), robot_id), truth_(publish_truth), cmd_(Join::kStep, true, 256) {
  if (truth_) declare(truth_w_);
  declare(raw_w_);
  declare(js_w_);
  declare(cmd_);
}

void PlantPorts::publish(PlantReading& r, uint64_t k, int64_t stamp_ns) {
  r.truth.seq = r.raw_wrench.seq = r.joint_state.seq = k;
  r.truth.stamp_ns = r.raw_wrench.stamp_ns = r.joint_state.stamp_ns = stamp_ns;
  if (truth_) truth_w_.write(r.truth);
  raw_w_.write(r.raw_wrench);
  js_w_.write(r.joint_state);
}

bool PlantPorts::command_for(uint64_t k, double tau_nm[2]) {
  if (cmd_.refused(k) && !cmd_.has(k)) return true;  // refused (counted): the last command is held
  if (!cmd_.has(k)) return false;
  cmd_.select(k, true);
  tau_nm[0] = cmd_.get()->tau_nm[0];
  tau_nm[1] = cmd_.get()->tau_nm[1];
  cmd_.release(k);
  return true;
}

bool PlantPorts::newest_command(uint64_t k, double tau_nm[2], bool* any, uint64_t* seq) {
  cmd_.select(k, false);  // step k's, else the newest before it (held)
  const foresight_msg_JointTorqueCommand* c = cmd_.get();
  *any = c != nullptr;
  if (!c) return false;
  tau_nm[0] = c->tau_nm[0];
  tau_nm[1] = c->tau_nm[1];
  if (seq) *seq = c->seq;
  const bool exact = c->seq == k;
  cmd_.release(k);
  return exact;
}

}  // namespace foresight
