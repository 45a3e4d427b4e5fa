// The controller as a component: joint state, reference and force of step k in (and the live
// parameter estimate, whenever it comes); joint torque command and status of step k out.
#pragma once

#include <memory>
#include <vector>

#include "component.h"
#include "config.pb.h"
#include "mpc/controller.h"

namespace foresight::mpc {

// Runs the configured control law once per step.
class ControllerComponent final : public Component {
 public:
  ControllerComponent(std::string name, const config::ControllerConfig& cfg);
  bool step(const StepInfo& s) override;
  Controller& law() { return *ctrl_; }
  // What the law decided at the latest step.
  const ControllerOutput& last_output() const { return out_; }

 private:
  config::ControllerConfig cfg_;
  std::unique_ptr<Controller> ctrl_;
  bool filtered_;
  std::vector<RefSample> ref_;  // the reference of this step (or the latest, in real time)
  int ref_n_ = 0;
  double ref_period_s_ = 0.0;
  ControllerOutput out_;
  static constexpr int kMaxNonFiniteInARow = 10;  // non-finite commands in a row before the component fails
  int nonfinite_in_a_row_ = 0;
  foresight_msg_JointTorqueCommand cmd_{};
  foresight_msg_ControllerStatus st_{};
  In<foresight_msg_JointState> js_;
  In<foresight_msg_Reference> ref_in_;
  In<foresight_msg_RawWrench> raw_;
  In<foresight_msg_FilteredWrench> filt_;
  In<foresight_msg_ParameterEstimate> est_;
  Out<foresight_msg_JointTorqueCommand> cmd_w_;
  Out<foresight_msg_ControllerStatus> st_w_;
};

}  // namespace foresight::mpc
