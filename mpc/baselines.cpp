#include "baselines.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

#include "stiffness.h"

namespace foresight::mpc {

SwitchingController::SwitchingController(const config::ControllerConfig& c, Law law)
    : law_(law),
      arm_(model_params(c)),
      tk_nm_{c.model().theta(3), c.model().theta(4)},
      limit_nm_(c.torque_limit_nm(0), c.torque_limit_nm(1)),
      period_s_(c.runtime().control_period_s()),
      wall_x_m_(c.model_environment().wall_x_m()),
      stiffness_n_m_(c.model_environment().stiffness_n_m()) {
  const auto& im = c.impedance();
  const auto& hy = c.hybrid();
  const bool imp = law == Law::kImpedance;
  kp_n_m_ = imp ? Vec2(im.kp_n_m(0), im.kp_n_m(1)) : Vec2(hy.kp_n_m(0), hy.kp_n_m(1));
  kd_n_s_m_ = imp ? Vec2(im.kd_n_s_m(0), im.kd_n_s_m(1)) : Vec2(hy.kd_n_s_m(0), hy.kd_n_s_m(1));
  mass_kg_ = im.mass_kg_size() == 2 ? Vec2(im.mass_kg(0), im.mass_kg(1)) : Vec2(2.0, 2.0);
  force_kp_ = imp ? im.force_kp() : hy.force_kp();
  force_ki_ = imp ? im.force_ki() : hy.force_ki();
}

const char* SwitchingController::name() const {
  switch (law_) {
    case Law::kImpedance: return "impedance";
    case Law::kHybrid: return "hybrid";
    default: return "reduced";
  }
}

void SwitchingController::reset() {
  contact_ = false;
  force_int_ = 0.0;
  clamped_ = 0;
}

void SwitchingController::set_parameters(const double theta[5]) {
  arm_.theta1_kgm2 = theta[0];
  arm_.theta2_kgm2 = theta[1];
  arm_.theta3_kgm2 = theta[2];
  tk_nm_[0] = theta[3];
  tk_nm_[1] = theta[4];
}

void SwitchingController::step(const ControllerInput& in, ControllerOutput* out) {
  const Vec2& q = in.q_rad;
  const Vec2& qd = in.qd_rad_s;
  const plant::ArmTerms<double> at = plant::arm_terms(arm_, q, qd);  // the arm's terms (plant/arm.h), once
  const Vec2 x = plant::tip_position(at);
  const Mat2 j = plant::jacobian(at);
  const Mat2 jinv = j.inverse();
  const Vec2 v = j * qd;
  const Mat2 m = plant::mass_matrix(at);
  const Vec2 jdqd = plant::jacobian_dot_qd(at);
  const RefSample r = reference_at(in, 0.0);
  const double f = in.force_valid ? in.force_n[0] : 0.0;
  // The switching law: the force estimator's trigger where it runs, else hysteresis on the force.
  const bool was = contact_;
  contact_ = in.in_contact || (in.force_valid && (contact_ ? f > 1.0 : f > 2.0));
  if (contact_ && !was) force_int_ = 0.0;
  if (contact_) force_int_ = std::clamp(force_int_ + period_s_ * (r.force_n - f), -2.0, 2.0);

  const Vec2 base = friction_compensation(tk_nm_[0], tk_nm_[1], qd, 0.01) + plant::coriolis(at);
  // Cartesian impedance acceleration toward the reference (eq 3.29 with Z = m s² + b s + k).
  const Vec2 a_pos = (kp_n_m_.cwiseProduct(r.pos_m - x) + kd_n_s_m_.cwiseProduct(r.vel_m_s - v)).cwiseQuotient(mass_kg_);
  // Force law along the wall normal (eq 3.30): PI on the force error, damping of the normal speed.
  const double f_cmd = r.force_n + force_kp_ * (r.force_n - f) + force_ki_ * force_int_;
  // Normal damping in contact: ζ = 0.7 on the model wall K with the Cartesian mass along x (the
  // free-motion gains alone leave the stiff contact nearly undamped).
  const Mat2 mx = jinv.transpose() * m * jinv;
  const double kd_n = std::max(kd_n_s_m_[0], 1.4 * std::sqrt(stiffness_n_m_ * mx(0, 0)));
  Vec2 tau;
  if (!contact_) {
    // Free motion, all three: computed torque on the impedance acceleration (eq 3.26 with f̂e = 0).
    tau = base + m * jinv * (a_pos - jdqd);
  } else if (law_ == Law::kImpedance) {
    // eq 3.26: a = (a_f, a_p), the measured contact force compensated (−Jᵀf̂e, force on the robot).
    Vec2 a = a_pos;
    a[0] = (force_kp_ * (r.force_n - f) + force_ki_ * force_int_ - kd_n * v[0]) / mx(0, 0);
    // f̂e: the force the wall should carry (f_d); feeding back the measured force itself through
    // −Jᵀf̂e destabilizes the stiff contact with the sensor's lag.
    tau = base + m * jinv * (a - jdqd) + j.transpose() * Vec2(r.force_n, 0.0);
  } else if (law_ == Law::kHybrid) {
    // Raibert-Craig: S = diag(0, 1) in contact: position in y (decoupled through M J⁻¹), force in x
    // (through Jᵀ), with normal damping.
    const Vec2 a(0.0, a_pos[1]);
    tau = base + m * jinv * (a - jdqd) + j.transpose() * Vec2(f_cmd - kd_n * v[0], 0.0);
  } else {
    // eq 3.38 for the wall x(q) = x_wall − R: Ω = ∂x/∂q (first row of J), C = J⁻¹ e_y spans the
    // motions along the wall; q_r = y. Normal damping added: the wall is not rigid.
    const Vec2 c = jinv.col(1);
    const double ydd = kp_n_m_[1] / mass_kg_[1] * (r.pos_m[1] - x[1]) + kd_n_s_m_[1] / mass_kg_[1] * (r.vel_m_s[1] - v[1]);
    const Vec2 omega = j.row(0).transpose();
    // eq 3.38 has a proportional force term only: λ_d + K_f(λ_d − λ).
    const double lam = r.force_n + force_kp_ * (r.force_n - f);
    tau = base + m * c * ydd - m * jinv * jdqd + omega * (lam - kd_n * v[0]);
  }
  if (!std::isfinite(tau[0]) || !std::isfinite(tau[1])) tau.setZero();
  if (clamp_torque(limit_nm_, &tau)) ++clamped_;
  out->tau_nm = tau;
  out->cost = 0.0;
  out->iterations = 0;
  out->lambda = contact_ ? 1.0 : 0.0;
  out->wall_x_m = wall_x_m_;
  out->clamped = clamped_;
}

}  // namespace foresight::mpc
