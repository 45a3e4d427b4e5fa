// The planner as a component: on the joint state of step k, the reference of step k with its future
// samples (the scenario's trajectory, or the identification excitation).
#pragma once

#include <vector>

#include "component.h"
#include "config.pb.h"
#include "planner/excitation.h"
#include "trajectory.h"

namespace foresight::planner {

// Reference trajectory component: JointState in (its stamp is the time), Reference out.
class PlannerComponent final : public Component {
 public:
  // `scenario` is the resolved scenario (cfg.scenario or its file).
  PlannerComponent(std::string name, const config::PlannerConfig& cfg, const config::Scenario& scenario);
  bool step(const StepInfo& s) override;

 private:
  config::PlannerConfig cfg_;
  Trajectory traj_;
  int n_;
  bool excite_;
  ExcitationModel exm_;
  ExcitationData exd_;
  std::vector<RefSample> samples_;
  std::vector<foresight_msg_ReferenceSample> wire_;
  foresight_msg_Reference ref_{};
  In<foresight_msg_JointState> js_;
  Out<foresight_msg_Reference> ref_w_;
};

}  // namespace foresight::planner
