// The extended model predictive impedance family (§5.2.4-5.2.6): `empi-thesis` (the literal law of
// DESIGN.md §4), `pi` (predictive impedance, M_x(q) re-evaluated along the prediction) and `empi`
// (the improved law: errors on the predicted response, capped reference, wall re-estimation,
// disturbance observer, two search directions solved by projected Gauss-Newton).
#pragma once

#include "controller.h"
#include "predictor.h"
#include "wall_estimator.h"

namespace foresight::mpc {

// The reference the improved law tracks (DESIGN.md §4): past the wall the position is capped at the
// depth the requested force needs, x_d ≤ x_wall − R + f/K (normal speed no longer into the wall),
// where a reference that runs into the wall asks at least `preload_n`; `force_bias_n` (integral
// action) shifts a positive force request.
RefSample capped_reference(const WallModel& w, RefSample r, double preload_n, double force_bias_n);

// One of the EMPI-family controllers; the kind decides which (see the file comment).
class EmpiController final : public Controller {
 public:
  // Variant of the law.
  enum class Mode { kThesis, kPredictiveImpedance, kImproved };
  EmpiController(const config::ControllerConfig& c, Mode mode);
  const char* name() const override;
  void reset() override;
  void step(const ControllerInput& in, ControllerOutput* out) override;
  void set_parameters(const double theta[5]) override;

  // Current wall estimate (x of the wall plane), m.
  double wall_x_m() const { return prob_.wall.x_wall_m; }
  // Current contact stiffness estimate, N/m.
  double stiffness_n_m() const { return prob_.wall.stiffness_n_m; }

 private:
  double q2_cost(const Vec2& tau) const;
  void fill_reference(const ControllerInput& in);
  void update_wall(const ControllerInput& in, const Vec2& x0, const Vec2& v0);
  Vec2 search_direction(const ControllerInput& in, const Vec2& x0, const Vec2& v0);
  // Scalar search along p (Brent over the torque-limited interval); returns λ.
  double search_scalar(const Vec2& p, const Vec2& tau0, const Mat2& b, bool closed_form_first, uint32_t* evals);
  // Two-direction search (projected Gauss-Newton in the torque box); returns c.
  Vec2 search_plane(const Vec2& tau0, const Mat2& b, const Mat2& binv, uint32_t* evals);

  Mode mode_;
  plant::ArmParams arm_;
  double tk_nm_[2];
  Vec2 limit_nm_;
  WallModel wall0_;
  Vec2 q2_;
  double gamma_x_, gamma_v_, gamma_f_;
  uint32_t max_iterations_;
  double tolerance_;
  uint32_t directions_;
  bool predicted_errors_, cap_reference_, estimate_wall_;
  double wall_gain_, disturbance_gain_, friction_band_rad_s_, period_s_, preload_n_, preload_depth_m_;
  bool predictive_friction_;
  double force_ki_, predicted_band_rad_s_, static_ratio_;
  bool joint_friction_, surface_search_;
  bool estimate_stiffness_;
  double gap_cost_n_;
  bool engaged_ = false;  // in contact since the last onset and the reference still on the wall
  WallEstimator wall_est_;
  double force_bias_n_ = 0.0;  // integral action on the measured force error, N
  int period_steps_;

  PredictorProblem prob_;
  Vec2 p_prev_ = Vec2(1.0, 0.0);
  Vec2 c_prev_ = Vec2::Zero();
  Vec2 v_pred_ = Vec2::Zero();
  bool have_pred_ = false;
  uint64_t clamped_ = 0;
};

}  // namespace foresight::mpc
