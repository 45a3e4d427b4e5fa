// The full-horizon NLP beside the loop as a component: the newest joint state, reference and force
// in; an NlpSolution out every solve period (in the run's time). Out of the loop: never awaited,
// never commands the arm.
#pragma once

#include <vector>

#include "component.h"
#include "config.pb.h"
#include "mpc/nlp.h"

namespace foresight::mpc {

// Solves eq 5.34-5.36 from the newest state every solve_period_s of run time.
class NlpComponent final : public Component {
 public:
  NlpComponent(std::string name, const config::ControllerConfig& cfg, const NlpModel& model);
  bool step(const StepInfo& s) override;
  bool out_of_loop() const override { return true; }
  std::string summary() const override { return std::to_string(solves_) + " solves"; }
  uint64_t solves() const { return solves_; }

 private:
  NlpModel model_;
  NlpSolver solver_;
  int64_t period_ns_;
  std::vector<RefSample> ref_;
  std::vector<double> tau1_, tau2_, tip_x_, tip_y_, force_;
  foresight_msg_NlpSolution sol_{};
  uint64_t solves_ = 0;
  int64_t next_ns_ = INT64_MIN, prev_ns_ = 0;
  In<foresight_msg_JointState> js_;
  In<foresight_msg_Reference> ref_in_;
  In<foresight_msg_FilteredWrench> filt_;
  Out<foresight_msg_NlpSolution> sol_w_;
};

}  // namespace foresight::mpc
