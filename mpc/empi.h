// The extended model predictive impedance family (§5.2.4-5.2.6): `empi-thesis` (the literal law of
// docs/design.md §4), `pi` (predictive impedance, M_x(q) re-evaluated along the prediction) and `empi`
// (the improved law: errors on the predicted response, capped reference, wall re-estimation,
// disturbance observer, two search directions solved by projected Gauss-Newton).
#pragma once

#include <array>

#include "controller.h"
#include "predictor.h"
#include "wall_estimator.h"

namespace foresight::mpc {

// The wall estimator settings of a configuration (empi.stiffness_*, empi.wall_sigma_m,
// runtime.control_period_s) for the model's wall; empi and the NLP controller learn the wall alike.
WallEstimatorParams wall_estimator_params(const config::ControllerConfig& c, const WallModel& w);

// The reference the improved law tracks (docs/design.md §4): past the wall the position is capped at the
// depth the requested force needs, x_d ≤ x_wall − R + f/K (normal speed no longer into the wall),
// where a reference that runs into the wall asks at least `preload_n`; `force_bias_n` (integral
// action) shifts a positive force request.
RefSample capped_reference(const WallModel& w, RefSample r, double preload_n, double force_bias_n);

// Refuses a configuration whose law cannot work on the force it will be given: `empi` estimates
// the wall and its stiffness from the measured force and weights its gap cost and force integral
// by the extent of contact that force shows, so it needs the force estimator's output (bias
// removed, filtered): on the raw sensor (2 N of bias) it learns a wall where there is none. Throws
// std::invalid_argument saying so when `has_filtered_force` is false (controller_node: pass
// cfg.use_filtered_force()); every other kind passes.
void check_inputs(const config::ControllerConfig& c, bool has_filtered_force);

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
  // Extent of contact χ ∈ [0, 1] that weights the gap cost and the force integral.
  double contact_extent() const { return chi_; }

 private:
  double q2_cost(const Vec2& tau) const;
  // The reference over the horizon (governed, prefiltered, capped); `seek_speed_m_s` > 0: the
  // capped reference moves on into the unfound wall at that speed; `touch_m`: the believed touch
  // point the approach governor slows towards, m.
  void fill_reference(const ControllerInput& in, double seek_speed_m_s, double touch_m);
  // The approach governor's speed bound at normal position x, with the touch point at touch_m, m/s.
  double approach_bound(double x_m, double touch_m) const;
  // One step dt of the force request's prefilter towards fd (state f and its rate).
  void prefilter_step(double fd, double dt, double* f, double* rate) const;
  void update_wall(const ControllerInput& in, const Vec2& x0, const Vec2& v0);
  Vec2 search_direction(const ControllerInput& in, const Vec2& x0, const Vec2& v0);
  // Scalar search along p (Brent over the torque-limited interval); returns λ.
  double search_scalar(const Vec2& p, const Vec2& tau0, const Mat2& b, uint32_t* evals);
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
  double disturbance_gain_, friction_band_rad_s_, period_s_, preload_n_, preload_depth_m_;
  double force_ki_, predicted_band_rad_s_, static_ratio_;
  bool joint_friction_;
  double gap_cost_n_;
  double wall_reset_sigma_m_;  // the wall's uncertainty when a measured force moves it in, m
  double seek_speed_m_s_, seek_margin_m_, seek_ramp_m_;  // the guarded move (EmpiConfig), m/s, m, m
  double approach_speed_m_s_, approach_margin_m_, approach_decel_m_s2_;  // the approach governor
  Vec2 dither_nm_ = Vec2::Zero();  // dither amplitude per joint, Nm
  double dither_band_rad_s_;       // joint speed that halves the dither, rad/s (0: no fade)
  double torque_step_nm_;          // largest command change per step, N·m (0: none)
  double contact_force_n_, release_decay_;  // χ: force at which its target is 1, N; decay per step
  double rise_w_;                           // force prefilter's natural frequency ω, rad/s (0: none)
  int lag_steps_;                           // the force filter's lag in control periods
  WallEstimator wall_est_;
  double force_bias_n_ = 0.0;  // integral action on the measured force error, N
  double chi_ = 0.0;           // extent of contact χ ∈ [0, 1], from the measured force (continuous)
  double fd_filt_n_ = 0.0;     // prefiltered force request now, N
  double fd_rate_n_s_ = 0.0;   // …and its rate, N/s
  static constexpr int kLagRing = 64;
  std::array<double, kLagRing> fd_hist_{};  // prefiltered force request of the last periods
  int fd_head_ = 0;
  int period_steps_;

  PredictorProblem prob_;
  Vec2 p_prev_ = Vec2(1.0, 0.0);
  Vec2 c_prev_ = Vec2::Zero();
  Vec2 v_pred_ = Vec2::Zero();  // tip velocity predicted for now by the last step
  // Whether v_pred_ holds a prediction (false only before the first step after reset(): the first
  // innovation is not taken against a made-up one). Not a contact mode: it never changes again.
  bool have_pred_ = false;
  uint64_t clamped_ = 0;
  double wall_found_m_ = 0.0;  // farthest wall estimate any measured force (> 1 N) has shown, m
  double dither_sign_ = 1.0;   // the dither's sign this step (flips every step)
  double gov_x_m_ = 0.0;       // the governed reference's normal position now, m (NaN: not yet)
  Vec2 tau_prev_ = Vec2::Zero();  // the last command, N·m
  bool have_tau_prev_ = false;    // false until the first step after reset()
  Vec2 box_lo_nm_ = Vec2::Zero(), box_hi_nm_ = Vec2::Zero();  // this step's torque box, N·m
};

}  // namespace foresight::mpc
