#include "stiffness.h"

#include <algorithm>
#include <cmath>

namespace foresight::mpc {

Vec2 friction_compensation(double tk1_nm, double tk2_nm, const Vec2& qd, double band_rad_s) {
  // Kinetic Coulomb level (eq 6.2), blended linearly inside the band so that the compensation does
  // not chatter around zero speed.
  auto f = [band_rad_s](double tk, double w) {
    if (band_rad_s <= 0) return tk * ((w > 0) - (w < 0));
    return tk * std::clamp(w / band_rad_s, -1.0, 1.0);
  };
  return {f(tk1_nm, qd[0]), f(tk2_nm, qd[1])};
}

StiffnessController::StiffnessController(const config::ControllerConfig& c)
    : arm_(model_params(c)),
      tk_nm_{c.model().theta(3), c.model().theta(4)},
      kp_n_m_(c.stiffness().kp_n_m(0), c.stiffness().kp_n_m(1)),
      kd_n_s_m_(c.stiffness().kd_n_s_m(0), c.stiffness().kd_n_s_m(1)),
      limit_nm_(c.torque_limit_nm(0), c.torque_limit_nm(1)),
      force_gain_m_n_(c.stiffness().force_gain()),
      wall_x_m_(c.model_environment().wall_x_m()) {}

void StiffnessController::set_parameters(const double theta[5]) {
  arm_.theta1_kgm2 = theta[0];
  arm_.theta2_kgm2 = theta[1];
  arm_.theta3_kgm2 = theta[2];
  tk_nm_[0] = theta[3];
  tk_nm_[1] = theta[4];
}

void StiffnessController::step(const ControllerInput& in, ControllerOutput* out) {
  const RefSample r = reference_at(in, 0.0);
  plant::ArmTerms<double> at;  // the arm's geometry (plant/arm.h), evaluated once
  plant::arm_geometry(arm_, in.q_rad[0], in.q_rad[1], &at);
  const Vec2 x = plant::tip_position(at);
  const plant::Mat2 j = plant::jacobian(at);
  const Vec2 xd = j * in.qd_rad_s;
  Vec2 x_des = r.pos_m;
  x_des[0] += force_gain_m_n_ * r.force_n;  // push past the wall to ask for a force
  const Vec2 f_virtual = kp_n_m_.cwiseProduct(x_des - x) + kd_n_s_m_.cwiseProduct(r.vel_m_s - xd);  // eq 3.17
  Vec2 tau = friction_compensation(tk_nm_[0], tk_nm_[1], in.qd_rad_s, 0.01) + j.transpose() * f_virtual;
  if (clamp_torque(limit_nm_, &tau)) ++clamped_;
  out->tau_nm = tau;
  out->cost = 0.5 * (x_des - x).squaredNorm();
  out->iterations = 0;
  out->lambda = 0.0;
  out->wall_x_m = wall_x_m_;
  out->clamped = clamped_;
}

}  // namespace foresight::mpc
