// Switching baselines of ch. 3 (the law changes when the force trigger says contact):
// `impedance` (eq 3.26-3.30), `hybrid` (Raibert-Craig selection matrix) and `reduced` (reduced-order
// constrained control, eq 3.38, in contact; computed-torque position control in free motion).
#pragma once

#include "controller.h"

namespace foresight::mpc {

// Shared pieces of the switching baselines: gains, contact trigger, force integral.
class SwitchingController : public Controller {
 public:
  // Which law.
  enum class Law { kImpedance, kHybrid, kReduced };
  SwitchingController(const config::ControllerConfig& c, Law law);
  const char* name() const override;
  void reset() override;
  void step(const ControllerInput& in, ControllerOutput* out) override;
  void set_parameters(const double theta[5]) override;

 private:
  Law law_;
  plant::ArmParams arm_;
  double tk_nm_[2];
  Vec2 limit_nm_, kp_n_m_, kd_n_s_m_, mass_kg_;
  double force_kp_, force_ki_, period_s_, wall_x_m_, stiffness_n_m_;
  bool contact_ = false;       // the switching law's state
  double force_int_ = 0.0;     // ∫(f_d − f) dt while in contact, N·s
  uint64_t clamped_ = 0;
};

}  // namespace foresight::mpc
