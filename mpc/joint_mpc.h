// The joint-space MPC laws of ch. 5 over the partially linearized predictor (joint_predictor.h):
// `joint-sd` (search-direction MPC, eq 5.47-5.50: one scalar τ_mpc along s, Brent) and `bfgs`
// (mean-level MPC, Algorithm 5.2 with eq 5.44-5.46: two variables, BFGS with an approximate line
// search).
#pragma once

#include "controller.h"
#include "joint_predictor.h"

namespace foresight::mpc {

// Search-direction MPC in joint space (§5.2.4): τ = τ̂f + N̂ + τ_mpc s, s = Jᵀp/|Jᵀp|.
class JointSearchController final : public Controller {
 public:
  explicit JointSearchController(const config::ControllerConfig& c);
  const char* name() const override { return "joint-sd"; }
  void reset() override { clamped_ = 0; }
  void step(const ControllerInput& in, ControllerOutput* out) override;
  void set_parameters(const double theta[5]) override;

 private:
  plant::ArmParams arm_;
  double tk_nm_[2];
  Vec2 limit_nm_, q2_;
  double gamma_x_, gamma_v_, gamma_f_, tolerance_;
  uint32_t max_iterations_;
  JointProblem prob_;
  uint64_t clamped_ = 0;
};

// Mean-level BFGS MPC with partial linearization (Algorithm 5.2): τ = τ̂f + N̂ + τ_mpc, τ_mpc ∈ R².
class BfgsController final : public Controller {
 public:
  explicit BfgsController(const config::ControllerConfig& c);
  const char* name() const override { return "bfgs"; }
  void reset() override;
  void step(const ControllerInput& in, ControllerOutput* out) override;
  void set_parameters(const double theta[5]) override;

 private:
  double cost(const Vec2& u, const Vec2& tau0) const;
  plant::ArmParams arm_;
  double tk_nm_[2];
  Vec2 limit_nm_, q2_;
  double tolerance_;
  uint32_t max_iterations_;
  JointProblem prob_;
  Vec2 u_prev_ = Vec2::Zero();
  uint64_t clamped_ = 0;
};

}  // namespace foresight::mpc
