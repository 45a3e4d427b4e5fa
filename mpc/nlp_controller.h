// The full-horizon NLP of eq 5.34-5.36 as an in-loop controller (kind "nlp"): each solve starts from
// the measured state, warm-started from the previous solution shifted by the time since, and the
// first torque is applied (receding horizon). Where a solve is slower than the control period it may
// re-solve only every `resolve_steps` control periods and play the solution's torque sequence in
// between (each τ_k held for one NLP step); the schedule is counted in control steps, never timed,
// so a run is deterministic. The wall's position and stiffness are re-estimated from the force
// estimator's onset and the measured force with the same estimator `empi` uses
// (mpc/wall_estimator.h), and a constant disturbance acceleration d̂ from the velocity innovation
// with `empi`'s observer law; every solve starts from both. step() allocates on the steps it solves (Ipopt's iterates, MUMPS'
// workspace, the result's vectors), not on the steps in between.
#pragma once

#include <cstdint>
#include <memory>

#include "controller.h"
#include "nlp.h"
#include "wall_estimator.h"

namespace foresight::mpc {

// Immutable settings of the NLP controller beside its NLP model.
struct NlpControllerParams {
  double period_s = 0.001;        // control period, s
  int resolve_steps = 2;          // control periods between solves (≥ 1)
  bool estimate_wall = true;      // re-estimate wall position and stiffness (WallEstimator)
  bool cap_reference = true;      // x_d ≤ x_wall − R + f_d / K (capped_reference, as empi)
  double preload_n = 1.0;         // a capped reference that runs into the wall asks at least this force, N
  double disturbance_gain = 0.0;  // the disturbance observer's gain (empi's law; 0: off)
  double disturbance_cap_m_s2 = 20.0;  // |d̂| bound per axis, m/s² (as empi)
};

// The NLP controller; not copyable (owns an Ipopt application).
class NlpController final : public Controller {
 public:
  // From a controller configuration (its nlp block, model, model_environment, torque limits).
  explicit NlpController(const config::ControllerConfig& c);
  // From an NLP model and settings directly.
  NlpController(const NlpModel& m, const NlpControllerParams& p, const WallEstimatorParams& w);
  NlpController(const NlpController&) = delete;
  NlpController& operator=(const NlpController&) = delete;

  const char* name() const override { return "nlp"; }
  void reset() override;
  void step(const ControllerInput& in, ControllerOutput* out) override;
  void set_parameters(const double theta[5]) override;

  // Solves run since reset(), how many of them failed (the previous plan kept playing) and how
  // many stopped at max_iterations.
  uint64_t solves() const { return solves_; }
  uint64_t failures() const { return failures_; }
  uint64_t max_iteration_solves() const { return max_iteration_solves_; }
  // Current wall belief (position of the plane, m; stiffness, N/m).
  const WallModel& wall() const { return wall_; }
  // Current disturbance estimate d̂ (a constant Cartesian acceleration the model lacks), m/s².
  const Vec2& disturbance_m_s2() const { return dist_m_s2_; }
  // The latest solution (its torque plan and prediction).
  const NlpResult& last_solution() const { return plan_; }

 private:
  void update_wall(const ControllerInput& in, const Vec2& x0, const Vec2& v0);

  NlpModel model0_;                // the configured model (reset() returns to it)
  NlpControllerParams params_;
  NlpSolver solver_;
  WallEstimator wall_est_;
  WallModel wall_;
  plant::ArmParams arm_;
  Vec2 kinetic_nm_;
  NlpProblem problem_;             // reused: sized once
  NlpResult plan_;
  bool have_plan_ = false;
  int since_solve_ = 0;            // control steps since the plan's solve
  Vec2 dist_m_s2_ = Vec2::Zero();  // disturbance estimate d̂, m/s²
  Vec2 v_pred_ = Vec2::Zero();     // tip velocity the model predicted for now at the last step, m/s
  bool have_pred_ = false;         // v_pred_ holds a prediction (false only before the first step)
  uint64_t solves_ = 0, failures_ = 0, max_iteration_solves_ = 0, clamped_ = 0;
};

// The "nlp" controller of a configuration (for the controller factory).
std::unique_ptr<Controller> make_nlp_controller(const config::ControllerConfig& c);

// Its settings from a configuration (nlp.resolve_steps, nlp.fixed_wall, nlp.uncapped_reference,
// nlp.disturbance_gain, empi.contact_preload_n, runtime.control_period_s); resolve_steps 0 means one
// NLP step of control periods.
NlpControllerParams nlp_controller_params(const config::ControllerConfig& c);


}  // namespace foresight::mpc
