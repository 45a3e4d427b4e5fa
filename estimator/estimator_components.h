// The estimators as components: the force estimator (bias, filter, contact decision) and the RLS
// parameter estimator, each a pure step object over its topics.
#pragma once

#include <string>

#include "component.h"
#include "config.pb.h"
#include "estimator/force.h"
#include "estimator/rls.h"
#include "plant/arm.h"

namespace foresight::estimator {

// RawWrench k (drives), Reference k (contact expected?) and JointState k (tip position) in;
// FilteredWrench k out: de-biased, filtered force and the contact decision with the onset tip.
class ForceComponent final : public Component {
 public:
  ForceComponent(std::string name, const config::ForceEstimatorConfig& cfg);
  bool step(const StepInfo& s) override;
  std::string summary() const override;
  const ForceData& data() const { return data_; }

 private:
  ForceModel model_;
  ForceData data_;
  plant::ArmParams arm_;
  bool last_expected_ = false;
  Eigen::Vector2d last_tip_ = Eigen::Vector2d::Zero();
  foresight_msg_FilteredWrench out_{};
  In<foresight_msg_RawWrench> raw_;
  In<foresight_msg_Reference> ref_;
  In<foresight_msg_JointState> js_;
  Out<foresight_msg_FilteredWrench> out_w_;
};

// JointState k (drives), JointTorqueCommand k (and with skip_in_contact FilteredWrench k) in; one RLS
// step each; ParameterEstimate out every publish_period_s (transient-local: a late controller gets
// the latest), and at the start and the end; its summary ends with the estimate's status
// (rls_convergence: "converged" or "not converged: why").
class RlsComponent final : public Component {
 public:
  RlsComponent(std::string name, const config::RlsConfig& cfg);
  bool step(const StepInfo& s) override;
  std::string summary() const override;
  // The plant's final state is never integrated: its step is not used.
  uint64_t last_step() const override { return steps_; }
  // Publishes θ0 and P(0), for a controller that follows the estimate.
  void start() override;
  // Publishes the final estimate.
  void finish() override;
  const RlsData& data() const { return data_; }

 private:
  void publish(uint64_t seq, int64_t stamp_ns);
  RlsModel model_;
  RlsData data_;
  uint64_t publish_every_, after_contact_, steps_;
  bool use_contact_;
  uint64_t last_contact_ = 0;
  bool ever_contact_ = false;
  foresight_msg_ParameterEstimate est_{};
  In<foresight_msg_JointState> js_;
  In<foresight_msg_JointTorqueCommand> cmd_;
  In<foresight_msg_FilteredWrench> filt_;
  Out<foresight_msg_ParameterEstimate> est_w_;
  uint64_t last_done_ = 0;
  bool any_ = false;
};

}  // namespace foresight::estimator
