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

// Variant of the EMPI-family law (see the file comment).
enum class EmpiMode { kThesis, kPredictiveImpedance, kImproved };

// Length of the ring of past force requests the force integral compares with (lag_steps < this).
inline constexpr int kEmpiLagRing = 64;

// Immutable settings of an EMPI-family controller, the model to EmpiState's data: the
// configuration's values as the law uses them (empi_params). Settings that only `empi` has are
// off (0) in `empi-thesis` and `pi`, whatever the configuration says.
struct EmpiParams {
  EmpiMode mode = EmpiMode::kImproved;
  plant::ArmParams arm;             // the arm model of the configuration (θ1-θ3, lengths)
  double tk_nm[2] = {0.0, 0.0};     // the joints' Coulomb friction of the configuration (θ4, θ5), N·m
  Vec2 limit_nm = Vec2::Zero();     // torque limit per joint, N·m
  WallModel wall;                   // the wall believed before any contact
  Vec2 q2 = Vec2::Zero();           // Q2 diagonal on τ (eq 5.38)
  double gamma_x = 0.0, gamma_v = 0.0, gamma_f = 0.0;  // weights of the search direction (eq 5.47)
  uint32_t max_iterations = 1;      // Brent / Gauss-Newton iterations per step
  double tolerance = 0.0;           // Brent's tolerance on λ, m/s²; the Gauss-Newton step's on c
  double period_s = 0.0;            // control period, s
  double friction_band_rad_s = 0.0; // the friction compensation blends linearly inside this speed, rad/s
  double predicted_band_rad_s = 0.0;// …that of the predictive friction compensation, rad/s
  double static_ratio = 0.0;        // τs / τk the joint-friction predictor assumes
  bool joint_friction = false;      // joint friction and stiction inside the predictor (eq 5.3)
  double disturbance_gain = 0.0;    // per-step gain of the velocity disturbance observer (0: off)
  double preload_n = 0.0;           // a capped reference into the wall asks at least this force, N
  double preload_depth_m = 0.0;     // …and at least K̂ × this depth, m
  double force_ki = 0.0;            // integral gain on the measured force error, 1/s (0: off)
  double gap_cost_n = 0.0;          // bound of the predicted-gap cost at χ = 1, N (0: off)
  double wall_reset_sigma_m = 0.0;  // the wall's uncertainty when a measured force moves it in, m
  double seek_speed_m_s = 0.0, seek_margin_m = 0.0, seek_ramp_m = 0.0;  // the guarded move (0 speed: off), m/s, m, m
  double approach_speed_m_s = 0.0, approach_margin_m = 0.0;  // the approach governor (0 speed: off), m/s, m
  double approach_decel_m_s2 = 0.0;                          // …its deceleration towards the touch, m/s²
  Vec2 dither_nm = Vec2::Zero();    // dither amplitude per joint, N·m (0: none)
  double dither_band_rad_s = 0.0;   // joint speed that halves the dither, rad/s (0: no fade)
  double torque_step_nm = 0.0;      // largest command change per step, N·m (0: none)
  double contact_force_n = 0.0;     // χ: measured force at which its target is 1, N
  double release_decay = 0.0;       // χ: decay per control period once the force is gone
  double rise_w = 0.0;              // force prefilter's natural frequency ω, rad/s (0: no prefilter)
  int lag_steps = 0;                // the force filter's lag in control periods
  WallEstimatorParams wall_estimator;  // the wall and stiffness estimator's settings
  // The predictor's settings (the rest of PredictorProblem is filled each step).
  int steps = 1;                    // horizon in predictor steps
  double step_s = 0.0;              // predictor step, s
  std::array<double, 5> q1{};       // Q1 diagonal on (x, y, ẋ, ẏ, f_n) (eq 5.35)
  double stick_band_rad_s = 0.0;    // |q̇| below this counts as at rest, rad/s
  double surface_band_m_s = 0.0;    // surface friction is viscous below this tangential speed, m/s
  bool reevaluate = false;          // M_x(q) re-evaluated along the prediction (`pi`)
  int period_steps = 1;             // predictor steps in one control period
};

// The settings of `mode`'s law from a configuration that passed validate(ControllerConfig): every
// value as the configuration gives it (no value stands for another). Pure.
EmpiParams empi_params(const config::ControllerConfig& c, EmpiMode mode);

// Everything an EMPI-family controller changes during a run, the data to EmpiParams' model;
// EmpiController::reset() puts it back to the start of a run.
struct EmpiState {
  explicit EmpiState(const WallEstimatorParams& w) : wall_est(w) {}
  PredictorProblem prob;        // the predictor's problem: wall belief, disturbance, state and reference now
  WallEstimator wall_est;
  double force_bias_n = 0.0;    // integral action on the measured force error, N
  double chi = 0.0;             // extent of contact χ ∈ [0, 1], from the measured force (continuous)
  double fd_filt_n = 0.0;       // prefiltered force request now, N
  double fd_rate_n_s = 0.0;     // …and its rate, N/s
  std::array<double, kEmpiLagRing> fd_hist{};  // prefiltered force request of the last periods, N
  int fd_head = 0;
  Vec2 p_prev = Vec2(1.0, 0.0); // the last search direction (eq 5.47)
  Vec2 c_prev = Vec2::Zero();   // the last command acceleration, m/s²
  Vec2 v_pred = Vec2::Zero();   // tip velocity predicted for now by the last step, m/s
  // Whether v_pred holds a prediction (false only before the first step after reset(): the first
  // innovation is not taken against a made-up one). Not a contact mode: it never changes again.
  bool have_pred = false;
  uint64_t clamped = 0;         // steps whose torque was cut to the box, cumulative
  double wall_found_m = 0.0;    // farthest wall estimate any measured force (> 1 N) has shown, m
  double dither_sign = 1.0;     // the dither's sign this step (flips every step)
  double gov_x_m = 0.0;         // the governed reference's normal position now, m (NaN: not yet)
  Vec2 tau_prev = Vec2::Zero(); // the last command, N·m
  bool have_tau_prev = false;   // false until the first step after reset()
  Vec2 box_lo_nm = Vec2::Zero(), box_hi_nm = Vec2::Zero();  // this step's torque box, N·m
};

// One of the EMPI-family controllers; the kind decides which (see the file comment).
class EmpiController final : public Controller {
 public:
  // Variant of the law.
  using Mode = EmpiMode;
  EmpiController(const config::ControllerConfig& c, Mode mode);
  const char* name() const override;
  void reset() override;
  void step(const ControllerInput& in, ControllerOutput* out) override;
  void set_parameters(const double theta[5]) override;

  // The settings in force.
  const EmpiParams& params() const { return p_; }
  // Current wall estimate (x of the wall plane), m.
  double wall_x_m() const { return s_.prob.wall.x_wall_m; }
  // Current contact stiffness estimate, N/m.
  double stiffness_n_m() const { return s_.prob.wall.stiffness_n_m; }
  // Extent of contact χ ∈ [0, 1] that weights the gap cost and the force integral.
  double contact_extent() const { return s_.chi; }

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

  const EmpiParams p_;
  // The model in use: the configuration's (p_.arm, p_.tk_nm) until set_parameters replaces it
  // with a live estimate; reset() keeps it (it comes from outside the run's state).
  plant::ArmParams arm_;
  double tk_nm_[2];
  EmpiState s_;
};

}  // namespace foresight::mpc
