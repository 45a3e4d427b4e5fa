// The full-horizon NLP of eq 5.34-5.36, solved with Ipopt OUT of the loop: every joint torque
// τ_0..τ_{N-1} of the horizon is free, the torque limits are Ipopt variable bounds, the objective is
// eq 5.35 over the joint-space prediction (semi-implicit Euler, eq 5.31 with the velocity first) of
// the plant's own model (plant/arm.h, plant/contact.h, plant/friction.h: the arm, the wall's
// restitution law, surface friction, joint Coulomb friction with its Stribeck excess) with the
// controller's parameters, regularized where a smooth objective needs it (eq 2.26's smoothed onset,
// tanh for the signs of the friction laws; docs/controllers.md, "The NLP's model and the plant's"),
// so that the objective is C1 and its gradient (exact, by the adjoint of the discrete rollout)
// exists everywhere; a constant disturbance torque (the disturbance estimate) rides along.
// Pure: no DDS, no files, no clock. Unlike the in-loop controllers, a solve ALLOCATES: Ipopt builds
// its iterate vectors and KKT matrix and MUMPS its numeric workspace at every solve (re-optimizing
// one TNLP keeps only the algorithm objects and MUMPS' symbolic analysis), the gradient and the
// Gauss-Newton Hessian size their work arrays, and so do the result vectors. It is meant for the
// `foresight nlp` process beside the loop, and for the `nlp` controller (mpc/nlp_controller.h)
// on the steps it solves.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config.pb.h"
#include "controller.h"
#include "plant/friction.h"
#include "predictor.h"

namespace foresight::mpc {

// How Ipopt gets the objective's Hessian: its limited-memory quasi-Newton (L-BFGS) update, or the
// Gauss-Newton matrix of eq 5.35's residuals (exact first derivatives, dense 2N × 2N).
enum class NlpHessian : uint8_t { kLimitedMemory = 0, kGaussNewton = 1 };

// Immutable parameters of the NLP: model, wall, limits, weights, horizon and solver settings.
struct NlpModel {
  plant::ArmParams arm;                 // identified θ1..θ3 and the link lengths (model_params)
  // Joint friction (the plant's law, plant/friction.h): τk = θ4, θ5, τs = static_friction_ratio·τk
  // as the Stribeck excess at rest (v_s = friction.stribeck_speed_rad_s), sgn q̇ as tanh(q̇ / band).
  plant::JointFrictionParams friction;
  double static_friction_ratio = 1.1;   // τs / τk (kept when the θ are replaced), ≥ 1
  double friction_band_rad_s = 0.02;    // joint friction's regularization width, rad/s
  bool joint_friction = true;           // the friction in the dynamics (false: none; a caller holds its own)
  WallModel wall;                       // the controller's belief about the wall
  double smooth_width_m = 5.0e-5;       // eq 2.26 ε: penetration over which the stiffness builds up, m
  double smooth_exponent = 2.0;         // eq 2.26 δ
  double surface_band_m_s = 0.005;      // surface friction μ·P·tanh(v_t / band): band, m/s
  Vec2 limit_nm = Vec2(90.0, 10.0);     // |τ_i| ≤ limit_i, N·m
  std::array<double, 5> q1{};           // Q1 diagonal on (x, y, ẋ, ẏ, f_n), eq 5.35
  Vec2 q2 = Vec2::Zero();               // Q2 diagonal on τ, 1/(N·m)²
  int steps = 20;                       // h_p, predictor steps of the horizon
  double step_s = 0.002;                // T of eq 5.30-5.31, s
  uint32_t max_iterations = 100;        // Ipopt max_iter
  double tolerance = 1e-6;              // Ipopt tol
  int print_level = 0;                  // Ipopt print_level (0: silent)
  NlpHessian hessian = NlpHessian::kGaussNewton;  // L-BFGS stalls on this stiff problem (see nlp_test)
  double warm_mu_init = 1e-6;           // Ipopt mu_init of a warm start (with the previous multipliers)
};

// The NLP model a controller configuration describes (its `nlp` block, model θ, model_environment,
// torque_limit_nm); throws std::invalid_argument on a horizon or step that is not positive or an
// unknown nlp.hessian.
NlpModel nlp_model(const config::ControllerConfig& c);

// One problem instance: the measured state and the reference at predictor steps k = 1..N.
struct NlpProblem {
  Vec2 q0_rad = Vec2::Zero();
  Vec2 qd0_rad_s = Vec2::Zero();
  // Constant joint torque over the horizon beside the model's: the disturbance estimate's
  // M(q0) J(q0)⁻¹ d̂ (set_disturbance), N·m.
  Vec2 tau_held_nm = Vec2::Zero();
  // Reference at step k = 1..N (index k - 1): position m, velocity m/s, normal force N.
  std::vector<double> rx, ry, rvx, rvy, rf;
};

// The problem of `in` (state, reference samples k·step_s ahead, shifted by ref_offset_s when the
// reference is older than the state), sized for m.steps.
NlpProblem nlp_problem(const NlpModel& m, const ControllerInput& in, double ref_offset_s = 0.0);
// The same, into *p (its vectors keep their storage once sized: no allocation after the first).
void fill_nlp_problem(const NlpModel& m, const ControllerInput& in, double ref_offset_s, NlpProblem* p);
// Sets p->tau_held_nm to the joint torque of a constant Cartesian disturbance acceleration
// dist_m_s2 (m/s², the estimate `empi` keeps): M(q0) J(q0)⁻¹ d̂, frozen at p->q0_rad as empi
// freezes M_x (0 at a kinematic singularity).
void set_disturbance(const NlpModel& m, const Vec2& dist_m_s2, NlpProblem* p);
// That torque at the joint angles q_rad, N·m.
Vec2 disturbance_torque(const NlpModel& m, const Vec2& q_rad, const Vec2& dist_m_s2);

// Predicted outputs y_k = (x, y, ẋ, ẏ, f_n), k = 1..N, of one rollout.
struct NlpTrajectory {
  std::vector<Vec2> tip_m, tip_vel_m_s;
  std::vector<double> force_n;
  std::vector<Vec2> q_rad, qd_rad_s;  // predicted joint state w_k, k = 1..N
};

// Objective of eq 5.35 for the torque sequence tau (2N values, τ_k = tau[2k..2k+1]); if grad is not
// null, fills its exact gradient (2N values, adjoint of the discrete rollout); if traj is not null,
// fills the predicted outputs.
double nlp_objective(const NlpModel& m, const NlpProblem& p, const double* tau, double* grad,
                     NlpTrajectory* traj = nullptr);

// Gauss-Newton approximation of the objective's Hessian at tau: 2 Σ_k ∂y_kᵀ Q1 ∂y_k + 2 Q2 (2N × 2N).
void nlp_gauss_newton(const NlpModel& m, const NlpProblem& p, const double* tau, Eigen::MatrixXd* h);

// The model in continuous time (the acceleration behind eq 5.31's step): ẇ = f(w, τ) for the joint
// state w = (q1, q2, q̇1, q̇2), M q̈ = τ + τ_held − τ_f(q̇) − N + Jᵀ f_tip, with the constant torque
// tau_held_nm (NlpProblem::tau_held_nm); if not null, ∂f/∂w (4 × 4) and ∂f/∂τ (4 × 2, the G(w) of
// eq 6.17), row-major. Exact (forward mode).
void nlp_dynamics(const NlpModel& m, const Vec2& tau_held_nm, const double w[4], const double tau[2], double wdot[4],
                  double* dfdw = nullptr, double* dfdtau = nullptr);

// Outputs y = (x, y, ẋ, ẏ, f_n) of eq 5.25 at the joint state w; if not null, ∂y/∂w (5 × 4,
// row-major, the matrix of eq 6.20 with the smoothed contact law).
void nlp_outputs(const NlpModel& m, const double w[4], double y[5], double* dydw = nullptr);

// How a solve ended.
enum class NlpStatus : uint8_t { kSuccess = 0, kMaxIterations = 1, kFailure = 2 };

// Name of a status ("success", "max_iterations", "failure").
const char* nlp_status_name(NlpStatus s);

// What a solve found.
struct NlpResult {
  std::vector<Vec2> tau_nm;             // τ_k, k = 0..N-1
  NlpTrajectory predicted;              // y_k of the optimal sequence, k = 1..N
  double cost = 0.0;                    // eq 5.35 at the optimum
  uint32_t iterations = 0;              // Ipopt iterations
  NlpStatus status = NlpStatus::kFailure;
  int ipopt_code = 0;                   // Ipopt's ApplicationReturnStatus / SolverReturn value
  std::string ipopt_status;             // its name (e.g. "Solve_Succeeded", "Maximum_Iterations_Exceeded")
};

// Verdict of Ipopt's own derivative checker on the objective's gradient.
struct NlpDerivativeCheck {
  int errors = -1;   // entries whose relative error exceeds the tolerance (-1: Ipopt gave no verdict)
  std::string log;   // what the checker printed
};

// Runs Ipopt's derivative checker (derivative_test first-order: one-sided differences of the
// objective, relative step 1e-8, against nlp_objective's adjoint gradient) at the torque sequence tau
// (2N values), with derivative_test_tol = relative_tolerance; no optimization step is taken.
NlpDerivativeCheck nlp_derivative_check(const NlpModel& m, const NlpProblem& p, const std::vector<double>& tau,
                                        double relative_tolerance = 1e-4);

// Ipopt application and warm start (the mutable data beside an NlpModel). Not copyable.
class NlpSolver {
 public:
  explicit NlpSolver(const NlpModel& m);
  ~NlpSolver();
  NlpSolver(const NlpSolver&) = delete;
  NlpSolver& operator=(const NlpSolver&) = delete;

  // Solves from the warm start (the previous solution shifted by `shift_steps` steps, the last
  // torque repeated; zero torque on the first solve or after reset()).
  NlpResult solve(const NlpProblem& p, int shift_steps = 1);
  // Solves from the given initial sequence (2N values, clipped into the bounds).
  NlpResult solve_from(const NlpProblem& p, const std::vector<double>& tau0);
  // Forgets the warm start.
  void reset();
  // Replaces the estimates a controller re-learns (model θ, joint Coulomb levels τk, the static
  // levels following at static_friction_ratio, wall) for the next solves; horizon, bounds and
  // weights stay.
  void update_model(const plant::ArmParams& arm, const Vec2& kinetic_nm, const WallModel& wall);
  const NlpModel& model() const { return model_; }

 private:
  NlpResult run(const NlpProblem& p, const std::vector<double>& tau0, bool warm);

  struct Impl;
  NlpModel model_;
  std::unique_ptr<Impl> impl_;
  std::vector<double> warm_;
};

}  // namespace foresight::mpc
