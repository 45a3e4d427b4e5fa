#include "nlp_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "empi.h"

namespace foresight::mpc {

NlpControllerParams nlp_controller_params(const config::ControllerConfig& c) {
  NlpControllerParams p;
  p.period_s = c.runtime().control_period_s();
  // resolve_steps 0: one NLP step of control periods.
  p.resolve_steps = c.nlp().resolve_steps() > 0 ? static_cast<int>(c.nlp().resolve_steps())
                                                : std::max(1, static_cast<int>(std::lround(c.nlp().step_s() / p.period_s)));
  p.estimate_wall = !c.nlp().fixed_wall();
  p.cap_reference = !c.nlp().uncapped_reference();
  p.preload_n = c.empi().contact_preload_n();
  p.disturbance_gain = std::max(0.0, c.nlp().disturbance_gain());
  return p;
}

NlpController::NlpController(const config::ControllerConfig& c)
    : NlpController(nlp_model(c), nlp_controller_params(c), wall_estimator_params(c, nlp_model(c).wall)) {}

NlpController::NlpController(const NlpModel& m, const NlpControllerParams& p, const WallEstimatorParams& w)
    : model0_(m), params_(p), solver_(m), wall_est_(w) {
  if (params_.resolve_steps < 1 || !(params_.period_s > 0))
    throw std::invalid_argument("NlpController: resolve_steps must be >= 1 and period_s > 0 (got " +
                                std::to_string(params_.resolve_steps) + ", " + std::to_string(params_.period_s) + ")");
  fill_nlp_problem(model0_, ControllerInput{}, 0.0, &problem_);
  reset();
}

void NlpController::reset() {
  solver_.reset();
  wall_ = model0_.wall;
  arm_ = model0_.arm;
  kinetic_nm_ = model0_.friction.kinetic_nm;
  dist_m_s2_.setZero();
  v_pred_.setZero();
  have_pred_ = false;
  wall_est_.reset(wall_.x_wall_m);
  solver_.update_model(arm_, kinetic_nm_, wall_);
  have_plan_ = false;
  since_solve_ = 0;
  solves_ = failures_ = max_iteration_solves_ = clamped_ = 0;
}

void NlpController::set_parameters(const double theta[5]) {
  arm_.theta1_kgm2 = theta[0];
  arm_.theta2_kgm2 = theta[1];
  arm_.theta3_kgm2 = theta[2];
  kinetic_nm_ = Vec2(theta[3], theta[4]);
  solver_.update_model(arm_, kinetic_nm_, wall_);
}

void NlpController::update_wall(const ControllerInput& in, const Vec2& x0, const Vec2& v0) {
  // As empi (mpc/empi.cpp, update_wall with estimate_stiffness): the onset places the wall (§6.4),
  // then (tip x, measured force) pairs refine position and stiffness together.
  if (!in.force_valid) return;
  const double fn = in.force_n[0];
  if (in.contact_event && in.in_contact) {
    wall_.x_wall_m = in.onset_tip_m[0] + wall_.radius_m;
    wall_est_.restart(wall_.x_wall_m);
  }
  if (wall_est_.update(x0[0], v0[0], fn, true)) {
    wall_.stiffness_n_m = wall_est_.stiffness_n_m();
    wall_.x_wall_m = wall_est_.wall_x_m();
  } else if (!in.in_contact && fn < 0.5 && x0[0] + wall_.radius_m > wall_.x_wall_m) {
    wall_.x_wall_m = x0[0] + wall_.radius_m;  // no force measured: the wall is at least where the ball is
    wall_est_.restart(wall_.x_wall_m);
  }
}

void NlpController::step(const ControllerInput& in, ControllerOutput* out) {
  const plant::ArmTerms<double> at = plant::arm_terms(arm_, in.q_rad, in.qd_rad_s);
  const Vec2 x0 = plant::tip_position(at);
  const Vec2 v0 = plant::tip_velocity(at);
  if (params_.estimate_wall) update_wall(in, x0, v0);
  if (params_.disturbance_gain > 0 && have_pred_) {
    // As empi: the velocity innovation over the last period → a constant disturbance acceleration.
    dist_m_s2_ += params_.disturbance_gain * (v0 - v_pred_) / params_.period_s;
    const double cap = params_.disturbance_cap_m_s2;
    dist_m_s2_ = dist_m_s2_.cwiseMax(Vec2(-cap, -cap)).cwiseMin(Vec2(cap, cap));
  }
  ++since_solve_;
  uint32_t iterations = 0;
  if (!have_plan_ || since_solve_ >= params_.resolve_steps) {
    solver_.update_model(arm_, kinetic_nm_, wall_);
    fill_nlp_problem(solver_.model(), in, 0.0, &problem_);
    set_disturbance(solver_.model(), dist_m_s2_, &problem_);
    if (params_.cap_reference) {
      for (size_t i = 0; i < problem_.rx.size(); ++i) {
        RefSample r;
        r.pos_m = Vec2(problem_.rx[i], problem_.ry[i]);
        r.vel_m_s = Vec2(problem_.rvx[i], problem_.rvy[i]);
        r.force_n = problem_.rf[i];
        r = capped_reference(wall_, r, std::max(params_.preload_n, 0.0), 0.0);
        problem_.rx[i] = r.pos_m[0];
        problem_.rvx[i] = r.vel_m_s[0];
        problem_.rf[i] = r.force_n;
      }
    }
    // Warm start shifted by the NLP steps since the last solve (counted, not timed).
    const int shift = have_plan_ ? static_cast<int>(std::lround(since_solve_ * params_.period_s /
                                                                 solver_.model().step_s))
                                 : 0;
    NlpResult r = solver_.solve(problem_, shift);
    ++solves_;
    iterations = r.iterations;
    if (r.status == NlpStatus::kMaxIterations) ++max_iteration_solves_;
    if (r.status == NlpStatus::kFailure) {
      ++failures_;  // keep playing the previous plan, if any
    } else {
      plan_ = std::move(r);
      have_plan_ = true;
      since_solve_ = 0;
    }
  }
  Vec2 tau = Vec2::Zero();
  if (have_plan_ && !plan_.tau_nm.empty()) {
    // τ_k holds over [k T, (k+1) T) after the solve (eq 5.30: zero-order hold at the NLP step).
    const double t = since_solve_ * params_.period_s;
    const int k = std::clamp(static_cast<int>(std::floor(t / solver_.model().step_s + 1e-9)), 0,
                             static_cast<int>(plan_.tau_nm.size()) - 1);
    tau = plan_.tau_nm[static_cast<size_t>(k)];
  }
  if (clamp_torque(solver_.model().limit_nm, &tau)) ++clamped_;
  if (params_.disturbance_gain > 0) {
    // The tip velocity the model predicts one control period ahead under this torque (one
    // semi-implicit Euler step from the measured state), for the next step's innovation.
    const NlpModel& m = solver_.model();
    const double w[4] = {in.q_rad[0], in.q_rad[1], in.qd_rad_s[0], in.qd_rad_s[1]};
    const double u[2] = {tau[0], tau[1]};
    double wd[4];
    nlp_dynamics(m, disturbance_torque(m, in.q_rad, dist_m_s2_), w, u, wd);
    const Vec2 qd1 = in.qd_rad_s + params_.period_s * Vec2(wd[2], wd[3]);
    const Vec2 q1 = in.q_rad + params_.period_s * qd1;
    v_pred_ = plant::tip_velocity(plant::arm_terms(m.arm, q1, qd1));
    have_pred_ = true;
  }
  out->tau_nm = tau;
  out->cost = have_plan_ ? plan_.cost : 0.0;
  out->iterations = iterations;
  out->lambda = 0.0;
  out->wall_x_m = wall_.x_wall_m;
  out->stiffness_n_m = wall_.stiffness_n_m;
  out->clamped = clamped_;
}

std::unique_ptr<Controller> make_nlp_controller(const config::ControllerConfig& c) {
  return std::make_unique<NlpController>(c);
}

}  // namespace foresight::mpc
