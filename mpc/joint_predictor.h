// Joint-space predictor of the partially linearized dynamics (eq 5.44-5.46, 5.50):
// q̈ = M(q)⁻¹(Jᵀ(q) f_tip(q, q̇) + τ_mpc), with the wall's contact law and surface friction, M and J
// re-evaluated along the prediction; outputs y = (x, y, ẋ, ẏ, f_n). No allocation.
#pragma once

#include "controller.h"
#include "predictor.h"

namespace foresight::mpc {

// Everything a joint-space rollout needs besides τ_mpc.
struct JointProblem {
  int steps = 80;                 // horizon in predictor steps
  double step_s = 0.0005;         // predictor step, s
  plant::ArmParams arm;
  Vec2 q0_rad = Vec2::Zero(), qd0_rad_s = Vec2::Zero();
  WallModel wall;
  double friction_band_m_s = 0.005;  // surface friction blends linearly inside this tangential speed
  std::array<double, 5> q1{};
  std::array<double, kMaxHorizonSteps> rx{}, ry{}, rvx{}, rvy{}, rf{};
  bool freeze = false;            // M(q0), J(q0) over the horizon (eq 5.50's local solution)
};

// Tracking cost Σ (y_k − r_k)ᵀ Q1 (y_k − r_k) for τ_mpc held over the horizon (mean level).
double joint_rollout_cost(const JointProblem& p, const Vec2& tau_mpc_nm, bool* contact = nullptr);

// Fills the reference arrays from the controller input (k = 1..steps at k·step_s ahead).
void fill_joint_reference(const ControllerInput& in, JointProblem* p);

}  // namespace foresight::mpc
