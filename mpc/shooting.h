// The thesis's variational formulation (§5.2.1, eq 5.39; §6.3.1, eq 6.15-6.26) solved by shooting
// (Algorithm 5.1), OUT of the loop: the state w = (q, q̇) and the costate λ are integrated forward
// together from w(t0) = w0 and a guess λ(t0) = λ0, the torque eliminated by the stationary
// condition τ = −½ Q2⁻¹ G(w)ᵀ λ (eq 6.25, no torque bounds: the thesis has none), and λ0 is
// corrected by Newton's method on the transversality condition λ(t0 + T_h) = 0 (eq 5.40, 6.26)
// with the Jacobian from n = 4 perturbed shots (step 4). The costate equation is unstable forward
// (thesis remark 5 of §4.3.1) and grows with the contact stiffness once an impact enters the horizon:
// the divergence tests of step 6 detect it and the solution reports it in its status. Pure: no
// DDS, no files, no clock; the result's vectors allocate.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "controller.h"
#include "nlp.h"

namespace foresight::mpc {

using Vec4 = Eigen::Matrix<double, 4, 1>;

// Immutable parameters of the shooting method. The arm, wall and smoothed contact law are those of
// the NLP (mpc/nlp.h); q1 (on x, y, ẋ, ẏ, f_n) and q2 (> 0) weigh the integral cost of eq 5.27.
struct ShootingModel {
  NlpModel nlp;                       // arm, wall, contact smoothing, weights (q1, q2 > 0); its joint friction off
  double compensation_band_rad_s = 0.01;  // the held compensation blends linearly inside this speed (friction_compensation)
  double horizon_s = 0.05;            // T_h (eq 6.27: 0.05 s)
  int steps = 50;                     // RK4 steps over the horizon
  uint32_t max_iterations = 20;       // Newton corrections of λ0
  double tolerance = 1e-6;            // converged when max_i |λ_i(t_f)| / scale_i < tolerance (step 3)
  double fd_step = 1e-6;              // relative perturbation of λ0 for the Jacobian (step 4)
  double growth_limit = 10.0;         // step 6: diverging if the residual grows by more than this in one correction
  double costate_limit = 1e12;        // step 6: diverging if |λ| or |w| leaves this range (numerical overflow)
  double min_rcond = 1e-13;           // singular Jacobian below this reciprocal condition number
};

// The thesis's tuning of §6.3.1 (eq 6.27: Q1 = diag(1e5, 1e5, 0.2, 0.2, 100), Q2 = 0.03 I,
// T_h = 0.05 s) on the NLP model of a configuration, with the thesis's joint friction: the kinetic
// compensation at the measured speed, held (empi.friction_band_rad_s), not the NLP's in-model law.
ShootingModel thesis_shooting_model(const config::ControllerConfig& c);

// One problem: the measured state and the reference at the RK4 grid t_k = k·T_h/steps, k = 0..steps.
struct ShootingProblem {
  Vec4 w0 = Vec4::Zero();               // (q1, q2, q̇1, q̇2)
  Vec2 tau_friction_nm = Vec2::Zero();  // compensated joint friction τ̂f(q̇0), held (the thesis's model)
  std::vector<double> rx, ry, rvx, rvy, rf;
};

// The problem of `in` (state and reference preview) for m.
ShootingProblem shooting_problem(const ShootingModel& m, const ControllerInput& in);

// How a shooting solve ended.
enum class ShootingStatus : uint8_t {
  kConverged = 0,      // |λ(t_f)| below the tolerance (step 3)
  kMaxIterations = 1,  // still above it after max_iterations corrections
  kDiverged = 2,       // step 6: the residual grew, or a shot overflowed (non-finite or beyond costate_limit)
  kSingular = 3,       // the shot's Jacobian ∂λ(t_f)/∂λ0 is numerically singular
};

// Name of a status ("converged", "max_iterations", "diverged", "singular").
const char* shooting_status_name(ShootingStatus s);

// What a shooting solve found. Only a converged solution carries a trajectory and a command; on any
// other status tau0_nm is zero and `reason` says what the divergence test saw, so that the caller
// switches to another control approach (step 6) instead of applying garbage.
struct ShootingResult {
  ShootingStatus status = ShootingStatus::kDiverged;
  std::string reason;
  uint32_t iterations = 0;             // Newton corrections made
  double residual = 0.0;               // max_i |λ_i(t_f)| / scale_i of the last shot
  std::vector<double> residual_history;  // the same after each shot of the main sequence
  Vec4 lambda0 = Vec4::Zero();         // λ(t0) of the last shot
  Vec2 tau0_nm = Vec2::Zero();         // step 8: the first command, from w0, λ0 and eq 6.25
  double cost = 0.0;                   // ∫ L dt of the last shot (eq 5.27)
  std::vector<Vec2> tip_m;             // predicted tip at t_k, k = 0..steps (converged only)
  std::vector<double> force_n;         // predicted normal force at t_k
  std::vector<Vec2> tau_nm;            // τ(t_k) from the stationary condition
  bool contact_predicted = false;      // some shot of this solve predicted a positive normal force
};

// Solves the TPBV problem of eq 5.39 by Algorithm 5.1 from the initial guess lambda0.
ShootingResult solve_shooting(const ShootingModel& m, const ShootingProblem& p, const Vec4& lambda0);

}  // namespace foresight::mpc
