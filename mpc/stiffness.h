// Stiffness control (Salisbury; eq 3.17): τ = τ̂f + Jᵀ(Ks(x_d − x) − Cs ẋ). G = 0 on this arm.
#pragma once

#include "controller.h"

namespace foresight::mpc {

// Joint friction compensation τ̂f for the model levels θ4, θ5 (kinetic Coulomb, eq 6.2).
Vec2 friction_compensation(double tk1_nm, double tk2_nm, const Vec2& qd_rad_s, double band_rad_s);

// Stiffness controller of eq 3.17; with force_gain > 0 the force reference shifts x_d into the wall.
class StiffnessController final : public Controller {
 public:
  explicit StiffnessController(const config::ControllerConfig& c);
  const char* name() const override { return "stiffness"; }
  void reset() override {}
  void step(const ControllerInput& in, ControllerOutput* out) override;
  void set_parameters(const double theta[5]) override;

 private:
  plant::ArmParams arm_;
  double tk_nm_[2];
  Vec2 kp_n_m_, kd_n_s_m_, limit_nm_;
  double force_gain_m_n_;
  double wall_x_m_;
  uint64_t clamped_ = 0;
};

}  // namespace foresight::mpc
