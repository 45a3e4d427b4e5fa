#include "joint_mpc.h"

#include <algorithm>
#include <cmath>

#include "bfgs_min.h"
#include "brent.h"
#include "stiffness.h"

namespace foresight::mpc {

namespace {
void set_theta(const double theta[5], plant::ArmParams* arm, double tk[2]) {
  arm->theta1_kgm2 = theta[0];
  arm->theta2_kgm2 = theta[1];
  arm->theta3_kgm2 = theta[2];
  tk[0] = theta[3];
  tk[1] = theta[4];
}

int horizon_steps(double horizon_s, double step_s) {
  return std::clamp(static_cast<int>(std::lround(horizon_s / step_s)), 1, kMaxHorizonSteps);
}
}  // namespace

// ------------------------------------------------------------------------------------ joint-sd

JointSearchController::JointSearchController(const config::ControllerConfig& c)
    : arm_(model_params(c)),
      tk_nm_{c.model().theta(3), c.model().theta(4)},
      limit_nm_(c.torque_limit_nm(0), c.torque_limit_nm(1)),
      q2_(c.empi().q2(0), c.empi().q2(1)),
      gamma_x_(c.empi().gamma_x()),
      gamma_v_(c.empi().gamma_v()),
      gamma_f_(c.empi().gamma_f()),
      tolerance_(c.empi().tolerance()),
      max_iterations_(c.empi().max_iterations()) {
  prob_.step_s = c.empi().step_s();
  prob_.steps = horizon_steps(c.empi().horizon_s(), prob_.step_s);
  for (int i = 0; i < 5; ++i) prob_.q1[i] = c.empi().q1(i);
  prob_.wall = wall_model(c.model_environment());
  prob_.arm = arm_;
}

void JointSearchController::set_parameters(const double theta[5]) {
  set_theta(theta, &arm_, tk_nm_);
  prob_.arm = arm_;
}

void JointSearchController::step(const ControllerInput& in, ControllerOutput* out) {
  const Vec2& q = in.q_rad;
  const Vec2& qd = in.qd_rad_s;
  plant::ArmTerms<double> at;  // the arm's geometry and N (plant/arm.h), evaluated once
  plant::arm_geometry(arm_, q[0], q[1], &at);
  plant::arm_coriolis(arm_, q[1], qd[0], qd[1], &at);
  const Vec2 x = plant::tip_position(at);
  const Mat2 j = plant::jacobian(at);
  const Vec2 v = j * qd;
  const RefSample r = reference_at(in, 0.0);
  const double f = in.force_valid ? in.force_n[0] : 0.0;
  // eq 5.47: Cartesian direction; eq 5.48 maps it to joint torque space (through Jᵀ, the map of a
  // Cartesian force to joint torques; the printed J_c p has the wrong units for a torque direction).
  Vec2 p = gamma_x_ * (r.pos_m - x) + gamma_v_ * (r.vel_m_s - v) + gamma_f_ * Vec2(r.force_n - f, 0.0);
  if (p.norm() < 1e-12) p = Vec2(1.0, 0.0);
  Vec2 s = j.transpose() * p;
  s /= s.norm();
  prob_.q0_rad = q;
  prob_.qd0_rad_s = qd;
  fill_joint_reference(in, &prob_);
  const Vec2 tau0 = friction_compensation(tk_nm_[0], tk_nm_[1], qd, 0.01) + plant::coriolis(at);  // eq 5.49
  double lo = -1e9, hi = 1e9;
  for (int i = 0; i < 2; ++i) {
    if (std::abs(s[i]) < 1e-12) continue;
    double a = (-limit_nm_[i] - tau0[i]) / s[i], b = (limit_nm_[i] - tau0[i]) / s[i];
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
  if (lo > hi) lo = hi = 0.5 * (lo + hi);
  const double n = prob_.steps;
  auto cost = [&](double t) {
    const Vec2 tau = tau0 + t * s;
    return joint_rollout_cost(prob_, t * s) + n * (q2_[0] * tau[0] * tau[0] + q2_[1] * tau[1] * tau[1]);
  };
  const ScalarMin m = brent_minimize(cost, lo, hi, tolerance_, max_iterations_);
  Vec2 tau = tau0 + m.x * s;
  if (clamp_torque(limit_nm_, &tau)) ++clamped_;
  out->tau_nm = tau;
  out->cost = m.f;
  out->iterations = m.evaluations;
  out->lambda = m.x;
  out->wall_x_m = prob_.wall.x_wall_m;
  out->clamped = clamped_;
}

// ------------------------------------------------------------------------------------ bfgs

BfgsController::BfgsController(const config::ControllerConfig& c)
    : arm_(model_params(c)),
      tk_nm_{c.model().theta(3), c.model().theta(4)},
      limit_nm_(c.torque_limit_nm(0), c.torque_limit_nm(1)),
      q2_(c.bfgs().q2_size() == 2 ? Vec2(c.bfgs().q2(0), c.bfgs().q2(1)) : Vec2::Zero()),
      tolerance_(c.bfgs().tolerance()),
      max_iterations_(c.bfgs().max_iterations()) {
  prob_.step_s = c.bfgs().step_s();
  prob_.steps = horizon_steps(c.bfgs().horizon_s(), prob_.step_s);
  for (int i = 0; i < 5; ++i) prob_.q1[i] = c.bfgs().q1(i);
  prob_.wall = wall_model(c.model_environment());
  prob_.arm = arm_;
}

void BfgsController::reset() {
  u_prev_.setZero();
  clamped_ = 0;
}

void BfgsController::set_parameters(const double theta[5]) {
  set_theta(theta, &arm_, tk_nm_);
  prob_.arm = arm_;
}

double BfgsController::cost(const Vec2& u, const Vec2& tau0) const {
  const Vec2 tau = tau0 + u;
  return joint_rollout_cost(prob_, u) + prob_.steps * (q2_[0] * tau[0] * tau[0] + q2_[1] * tau[1] * tau[1]);
}

void BfgsController::step(const ControllerInput& in, ControllerOutput* out) {
  const Vec2& q = in.q_rad;
  const Vec2& qd = in.qd_rad_s;
  prob_.q0_rad = q;
  prob_.qd0_rad_s = qd;
  fill_joint_reference(in, &prob_);
  // eq 5.44: friction and Coriolis compensated outside the optimization (G = 0).
  const Vec2 tau0 = friction_compensation(tk_nm_[0], tk_nm_[1], qd, 0.01) + plant::coriolis(arm_, q, qd);
  const Vec2 lo = -limit_nm_ - tau0, hi = limit_nm_ - tau0;
  // Algorithm 5.2 from last step's torque (warm start, step 1).
  const BfgsResult m = bfgs_minimize([&](const Vec2& u) { return cost(u, tau0); }, u_prev_, lo, hi,
                                     max_iterations_, tolerance_);
  const Vec2 u = m.x;
  const double fu = m.f;
  const uint32_t evals = m.evaluations;
  u_prev_ = u;
  Vec2 tau = tau0 + u;  // step 14
  if (clamp_torque(limit_nm_, &tau)) ++clamped_;
  out->tau_nm = tau;
  out->cost = fu;
  out->iterations = evals;
  out->lambda = 0.0;
  out->wall_x_m = prob_.wall.x_wall_m;
  out->clamped = clamped_;
}

}  // namespace foresight::mpc
