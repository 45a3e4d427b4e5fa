// The Cartesian predictor of the EMPI family (§5.2.5-5.2.6, eq 5.58-5.61 corrected as in docs/design.md
// §4): ẍ = c + M_x⁻¹ f_tip(x, ẋ) + d̂ over the horizon, c constant (mean level), with the wall's
// restitution contact law and surface friction inside (the plant's, plant/contact.h). Fixed-size
// storage; no allocation.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#include "config.pb.h"
#include "plant/arm.h"
#include "plant/contact.h"
#include "plant/dual.h"

namespace foresight::mpc {

using plant::Mat2;
using plant::Vec2;

// Largest predictor horizon in steps (160 steps is the benchmark's top; room to spare).
inline constexpr int kMaxHorizonSteps = 400;

// The controller's belief about the wall x = x_wall_m (normal −x towards the arm), eq 5.14-5.22: the
// plant's own contact parameters (plant/contact.h), so that every predictor evaluates the plant's law.
using WallModel = plant::ContactParams;

// Wall model from an environment configuration (plant::contact_params).
WallModel wall_model(const config::EnvironmentConfig& e);

// The scalar of the Gauss-Newton rollout (two forward-mode derivatives, plant/dual.h).
using plant::Dual2;
using plant::value;

// Everything a rollout needs besides the decision: initial state, frozen M_x⁻¹, disturbance,
// reference and weights; filled once per control step.
struct PredictorProblem {
  int steps = 40;                 // horizon in predictor steps
  double step_s = 0.0005;         // predictor step, s
  Vec2 x0_m = Vec2::Zero();       // tip position now
  Vec2 v0_m_s = Vec2::Zero();     // tip velocity now
  Mat2 mx_inv = Mat2::Identity(); // M_x(q0)⁻¹ = J M⁻¹ Jᵀ, 1/kg
  Vec2 dist_m_s2 = Vec2::Zero();  // estimated constant disturbance acceleration
  WallModel wall;
  double surface_band_m_s = 0.002;  // surface friction is viscous below this tangential speed
  std::array<double, 5> q1{};     // Q1 diagonal on (x, y, ẋ, ẏ, f_n)
  // Reference at predictor step k = 1..steps (index k - 1).
  std::array<double, kMaxHorizonSteps> rx{}, ry{}, rvx{}, rvy{}, rf{};
  // Joint friction inside the predictor (the commanded compensation τ̂f against the Coulomb/stiction
  // law of eq 5.3, M and J frozen at q0): a joint at rest stays stuck while the torque on it stays
  // inside ±τs, so the search sees which motions the arm can make now.
  bool joint_friction = false;
  Mat2 j = Mat2::Identity(), jinv = Mat2::Identity(), m = Mat2::Identity(), minv = Mat2::Identity();
  Vec2 qd0_rad_s = Vec2::Zero();
  Vec2 tau_comp_nm = Vec2::Zero();      // τ̂f commanded (constant over the horizon)
  Vec2 kinetic_nm = Vec2::Zero(), static_nm = Vec2::Zero();
  double stick_band_rad_s = 0.002;      // |q̇| below this counts as at rest
  // While the tip is in contact: a predicted gap where the reference asks for force costs as the
  // force −K·gap (bounded at this many newtons) would, so that leaving the wall is not cheap (0: off).
  double gap_cost_n = 0.0;
  // Predictive impedance: M_x(q) re-evaluated along the prediction (q integrated from q0).
  bool reevaluate = false;
  plant::ArmParams arm;
  Vec2 q0_rad = Vec2::Zero();
};

// What a rollout found besides the cost.
struct RolloutInfo {
  bool contact = false;        // any positive normal load in the horizon
  Vec2 x_end_m = Vec2::Zero();
  Vec2 v_end_m_s = Vec2::Zero();
  double f_end_n = 0.0;        // normal load at the horizon's end
  Vec2 v_first_m_s = Vec2::Zero();  // velocity after `first_steps` steps
  bool stuck_all[2] = {false, false};  // joint stuck over the whole horizon (joint friction only)
  bool surface_stuck = false;  // in contact with the tangential speed inside the band all along
};

// Tracking cost Σ_k (y_k − r_k)ᵀ Q1 (y_k − r_k) of eq 5.35 for the constant command acceleration c
// (the Q2 term is added by the caller). `first_steps` selects where v_first is recorded.
double rollout_cost(const PredictorProblem& p, const Vec2& c, RolloutInfo* info, int first_steps = 0);

// Same with exact first derivatives: fills the Gauss-Newton normal matrix H = Σ ∂eᵀQ1∂e and the
// gradient half g = Σ ∂eᵀQ1 e with respect to c (frozen M_x only).
double rollout_gauss_newton(const PredictorProblem& p, const Vec2& c, Mat2* h, Vec2* g, RolloutInfo* info);

}  // namespace foresight::mpc
