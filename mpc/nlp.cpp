#include "nlp.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpJournalist.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "plant/arm.h"
#include "plant/contact.h"
#include "plant/dual.h"

namespace foresight::mpc {

namespace {

// Scalar with N forward-mode derivatives (plant/dual.h): the local Jacobians of one predictor step
// with respect to (q, q̇, τ) and of one output with respect to (q, q̇).
template <int N>
using Dn = plant::Dual<N>;
using plant::value;

// What one evaluation of the model reads besides the state: the model, the wall its contact law
// sees (the belief with eq 2.26's smoothed onset, the regularization a C1 objective needs) and the
// constant joint torque held over the horizon.
struct Ctx {
  const NlpModel& m;
  plant::ContactParams wall;
  Vec2 tau_held_nm;
};

Ctx context(const NlpModel& m, const Vec2& tau_held_nm) {
  Ctx c{m, m.wall, tau_held_nm};
  if (m.smooth_width_m > 0) {
    c.wall.law = config::SMOOTH;
    c.wall.smooth_width_m = m.smooth_width_m;
    c.wall.smooth_exponent = m.smooth_exponent;
  }
  return c;
}

// Outputs y = (x, y, ẋ, ẏ, f_n) of eq 5.25 for the joint state w = (q1, q2, q̇1, q̇2): the arm's
// geometry (plant/arm.h) and the wall's normal load (plant/contact.h).
template <typename S>
void outputs(const Ctx& c, const S* w, S* y) {
  plant::ArmTerms<S> t;
  plant::arm_geometry(c.m.arm, w[0], w[1], &t);
  plant::arm_velocity(w[2], w[3], &t);
  y[0] = t.tip[0];
  y[1] = t.tip[1];
  y[2] = t.tip_vel[0];
  y[3] = t.tip_vel[1];
  y[4] = plant::tip_normal_load(c.wall, t.tip[0], t.tip_vel[0]);
}

// Joint acceleration of the model: M(q) q̈ = τ + τ_held − τ_f(q̇) − N(q, q̇) + Jᵀ f_tip, τ_f the
// joint friction regularized (plant::smooth_joint_friction), f_tip = (−P, F_t) the wall's reaction
// on the tip (the restitution law's normal load, and the Coulomb surface friction regularized
// against the sliding speed), every term from the plant's model (plant/arm.h, contact.h, friction.h).
template <typename S>
void accel(const Ctx& c, const S* w, const S* u, S* a) {
  const NlpModel& m = c.m;
  plant::ArmTerms<S> t;
  plant::arm_geometry(m.arm, w[0], w[1], &t);
  plant::arm_inertia(m.arm, w[1], &t);
  plant::arm_coriolis(m.arm, w[1], w[2], w[3], &t);
  plant::arm_velocity(w[2], w[3], &t);
  const S pn = plant::tip_normal_load(c.wall, t.tip[0], t.tip_vel[0]);
  const S fx = -pn;
  const S fy = plant::smooth_surface_friction(c.wall, pn, t.tip_vel[1], m.surface_band_m_s);
  S tf[2] = {S(0.0), S(0.0)};
  if (m.joint_friction)
    for (int i = 0; i < 2; ++i) tf[i] = plant::smooth_joint_friction(m.friction, i, w[2 + i], m.friction_band_rad_s);
  const S r[2] = {u[0] + c.tau_held_nm[0] - tf[0] - t.N[0] + (t.J[0][0] * fx + t.J[1][0] * fy),
                  u[1] + c.tau_held_nm[1] - tf[1] - t.N[1] + (t.J[0][1] * fx + t.J[1][1] * fy)};
  plant::solve_inertia(t, r, a);
}

// One predictor step (eq 5.31, semi-implicit: q̇ first, then q with the new q̇).
template <typename S>
void step(const Ctx& c, const S* w, const S* u, S* out) {
  S a[2];
  accel(c, w, u, a);
  const double dt = c.m.step_s;
  out[2] = w[2] + dt * a[0];
  out[3] = w[3] + dt * a[1];
  out[0] = w[0] + dt * out[2];
  out[1] = w[1] + dt * out[3];
}

// ℓ_k = (y_k − r_k)ᵀ Q1 (y_k − r_k), reference index i = k − 1.
template <typename S>
S stage_cost(const Ctx& ctx, const NlpProblem& p, int i, const S* w) {
  const NlpModel& m = ctx.m;
  S y[5];
  outputs(ctx, w, y);
  const double r[5] = {p.rx[i], p.ry[i], p.rvx[i], p.rvy[i], p.rf[i]};
  S c(0.0);
  for (int a = 0; a < 5; ++a) {
    if (m.q1[a] == 0.0) continue;
    const S e = y[a] - r[a];
    c = c + m.q1[a] * (e * e);
  }
  return c;
}

}  // namespace

void nlp_dynamics(const NlpModel& m, const Vec2& tau_held_nm, const double w[4], const double tau[2], double wdot[4],
                  double* dfdw, double* dfdtau) {
  Dn<6> wd[4], ud[2], a[2];
  for (int i = 0; i < 4; ++i) wd[i] = Dn<6>::var(w[i], i);
  for (int i = 0; i < 2; ++i) ud[i] = Dn<6>::var(tau[i], 4 + i);
  accel(context(m, tau_held_nm), wd, ud, a);
  const Dn<6> f[4] = {wd[2], wd[3], a[0], a[1]};
  for (int r = 0; r < 4; ++r) {
    wdot[r] = f[r].v;
    for (int c = 0; c < 4; ++c)
      if (dfdw) dfdw[4 * r + c] = f[r].d[static_cast<size_t>(c)];
    for (int c = 0; c < 2; ++c)
      if (dfdtau) dfdtau[2 * r + c] = f[r].d[static_cast<size_t>(4 + c)];
  }
}

void nlp_outputs(const NlpModel& m, const double w[4], double y[5], double* dydw) {
  Dn<4> wd[4], yd[5];
  for (int i = 0; i < 4; ++i) wd[i] = Dn<4>::var(w[i], i);
  outputs(context(m, Vec2::Zero()), wd, yd);
  for (int r = 0; r < 5; ++r) {
    y[r] = yd[r].v;
    for (int c = 0; c < 4; ++c)
      if (dydw) dydw[4 * r + c] = yd[r].d[static_cast<size_t>(c)];
  }
}

NlpModel nlp_model(const config::ControllerConfig& c) {
  NlpModel m;
  const auto& n = c.nlp();
  if (!(n.horizon_s() > 0) || !(n.step_s() > 0))
    throw std::invalid_argument("nlp.horizon_s and nlp.step_s must be > 0 (got " + std::to_string(n.horizon_s()) +
                                ", " + std::to_string(n.step_s()) + ")");
  if (c.model().theta_size() != 5) throw std::invalid_argument("model.theta needs 5 values");
  if (c.torque_limit_nm_size() != 2) throw std::invalid_argument("torque_limit_nm needs 2 values");
  m.arm = model_params(c);
  m.static_friction_ratio = n.static_friction_ratio();
  if (m.static_friction_ratio < 1.0)
    throw std::invalid_argument("nlp.static_friction_ratio must be >= 1 (got " + std::to_string(m.static_friction_ratio) + ")");
  m.friction.model = config::STRIBECK;
  m.friction.kinetic_nm = Vec2(c.model().theta(3), c.model().theta(4));
  m.friction.static_nm = m.static_friction_ratio * m.friction.kinetic_nm;
  m.friction.stribeck_speed_rad_s = n.stribeck_speed_rad_s();
  m.friction_band_rad_s = n.friction_band_rad_s();
  m.surface_band_m_s = n.surface_band_m_s();
  if (!(m.friction_band_rad_s > 0) || !(m.surface_band_m_s > 0) || !(m.friction.stribeck_speed_rad_s > 0) || !(n.smooth_width_m() > 0))
    throw std::invalid_argument("nlp.friction_band_rad_s, surface_band_m_s, stribeck_speed_rad_s and smooth_width_m must be > 0");
  m.wall = wall_model(c.model_environment());
  const auto& e = c.model_environment();
  m.smooth_width_m = n.smooth_width_m();
  m.smooth_exponent = e.smooth_exponent();
  m.limit_nm = Vec2(c.torque_limit_nm(0), c.torque_limit_nm(1));
  for (int i = 0; i < 5 && i < n.q1_size(); ++i) m.q1[static_cast<size_t>(i)] = n.q1(i);
  if (n.q2_size() == 2) m.q2 = Vec2(n.q2(0), n.q2(1));
  m.step_s = n.step_s();
  m.steps = std::max(1, static_cast<int>(std::lround(n.horizon_s() / n.step_s())));
  m.max_iterations = n.max_iterations();
  m.warm_mu_init = n.warm_mu_init();
  if (n.hessian().empty() || n.hessian() == "gauss-newton") m.hessian = NlpHessian::kGaussNewton;
  else if (n.hessian() == "limited-memory") m.hessian = NlpHessian::kLimitedMemory;
  else throw std::invalid_argument("nlp.hessian must be gauss-newton or limited-memory (got '" + n.hessian() + "')");
  return m;
}

void fill_nlp_problem(const NlpModel& m, const ControllerInput& in, double ref_offset_s, NlpProblem* p) {
  p->q0_rad = in.q_rad;
  p->qd0_rad_s = in.qd_rad_s;
  p->tau_held_nm.setZero();
  const size_t n = static_cast<size_t>(m.steps);
  for (auto* v : {&p->rx, &p->ry, &p->rvx, &p->rvy, &p->rf}) v->resize(n);
  for (size_t i = 0; i < n; ++i) {
    const RefSample r = reference_at(in, ref_offset_s + static_cast<double>(i + 1) * m.step_s);
    p->rx[i] = r.pos_m[0];
    p->ry[i] = r.pos_m[1];
    p->rvx[i] = r.vel_m_s[0];
    p->rvy[i] = r.vel_m_s[1];
    p->rf[i] = r.force_n;
  }
}

Vec2 disturbance_torque(const NlpModel& m, const Vec2& q, const Vec2& dist_m_s2) {
  const plant::ArmTerms<double> t = plant::arm_kinematics(m.arm, q);
  const Mat2 j = plant::jacobian(t);
  if (std::abs(j.determinant()) < 1e-9) return Vec2::Zero();
  return plant::mass_matrix(t) * j.inverse() * dist_m_s2;
}

void set_disturbance(const NlpModel& m, const Vec2& dist_m_s2, NlpProblem* p) {
  p->tau_held_nm = disturbance_torque(m, p->q0_rad, dist_m_s2);
}

NlpProblem nlp_problem(const NlpModel& m, const ControllerInput& in, double ref_offset_s) {
  NlpProblem p;
  fill_nlp_problem(m, in, ref_offset_s, &p);
  return p;
}

double nlp_objective(const NlpModel& m, const NlpProblem& p, const double* tau, double* grad, NlpTrajectory* traj) {
  const int n = m.steps;
  const Ctx ctx = context(m, p.tau_held_nm);
  if (traj) {
    traj->tip_m.assign(static_cast<size_t>(n), Vec2::Zero());
    traj->tip_vel_m_s.assign(static_cast<size_t>(n), Vec2::Zero());
    traj->force_n.assign(static_cast<size_t>(n), 0.0);
    traj->q_rad.assign(static_cast<size_t>(n), Vec2::Zero());
    traj->qd_rad_s.assign(static_cast<size_t>(n), Vec2::Zero());
  }
  double cost = 0.0;
  for (int k = 0; k < n; ++k) cost += m.q2[0] * tau[2 * k] * tau[2 * k] + m.q2[1] * tau[2 * k + 1] * tau[2 * k + 1];
  double w[4] = {p.q0_rad[0], p.q0_rad[1], p.qd0_rad_s[0], p.qd0_rad_s[1]};
  // The predicted tip, its speed and normal force after step k (state w), when asked for.
  auto record = [&](int k, const double* wk) {
    if (!traj) return;
    double y[5];
    outputs(ctx, wk, y);
    traj->tip_m[static_cast<size_t>(k)] = Vec2(y[0], y[1]);
    traj->tip_vel_m_s[static_cast<size_t>(k)] = Vec2(y[2], y[3]);
    traj->force_n[static_cast<size_t>(k)] = y[4];
    traj->q_rad[static_cast<size_t>(k)] = Vec2(wk[0], wk[1]);
    traj->qd_rad_s[static_cast<size_t>(k)] = Vec2(wk[2], wk[3]);
  };
  if (!grad) {
    for (int k = 0; k < n; ++k) {
      double nw[4];
      step(ctx, w, tau + 2 * k, nw);
      std::copy_n(nw, 4, w);
      cost += stage_cost(ctx, p, k, w);
      record(k, w);
    }
    return cost;
  }
  // Forward pass with the step Jacobians A_k = ∂w_{k+1}/∂w_k, B_k = ∂w_{k+1}/∂τ_k and the stage
  // gradients ∇ℓ_{k+1}; then the adjoint λ_k = ∇ℓ_k + A_kᵀ λ_{k+1}, ∂Φ/∂τ_k = B_kᵀ λ_{k+1} + 2 Q2 τ_k.
  std::vector<std::array<double, 24>> ab(static_cast<size_t>(n));  // [A | B] rows, 4 × 6
  std::vector<std::array<double, 4>> gl(static_cast<size_t>(n));   // ∇ℓ_{k+1}
  for (int k = 0; k < n; ++k) {
    Dn<6> wd[4], ud[2], nw[4];
    for (int a = 0; a < 4; ++a) wd[a] = Dn<6>::var(w[a], a);
    for (int a = 0; a < 2; ++a) ud[a] = Dn<6>::var(tau[2 * k + a], 4 + a);
    step(ctx, wd, ud, nw);
    auto& abk = ab[static_cast<size_t>(k)];
    for (int r = 0; r < 4; ++r) {
      w[r] = nw[r].v;
      for (int c = 0; c < 6; ++c) abk[static_cast<size_t>(6 * r + c)] = nw[r].d[static_cast<size_t>(c)];
    }
    Dn<4> w4[4];
    for (int a = 0; a < 4; ++a) w4[a] = Dn<4>::var(w[a], a);
    const Dn<4> l = stage_cost(ctx, p, k, w4);
    cost += l.v;
    gl[static_cast<size_t>(k)] = l.d;
    record(k, w);
  }
  std::array<double, 4> lam{};  // λ_{k+1}
  for (int k = n - 1; k >= 0; --k) {
    const auto& g = gl[static_cast<size_t>(k)];
    for (int a = 0; a < 4; ++a) lam[static_cast<size_t>(a)] += g[static_cast<size_t>(a)];  // λ_{k+1} complete
    const auto& abk = ab[static_cast<size_t>(k)];
    for (int c = 0; c < 2; ++c) {
      double s = 0.0;
      for (int r = 0; r < 4; ++r) s += abk[static_cast<size_t>(6 * r + 4 + c)] * lam[static_cast<size_t>(r)];
      grad[2 * k + c] = s + 2.0 * m.q2[c] * tau[2 * k + c];
    }
    std::array<double, 4> prev{};  // A_kᵀ λ_{k+1}
    for (int c = 0; c < 4; ++c) {
      double s = 0.0;
      for (int r = 0; r < 4; ++r) s += abk[static_cast<size_t>(6 * r + c)] * lam[static_cast<size_t>(r)];
      prev[static_cast<size_t>(c)] = s;
    }
    lam = prev;
  }
  return cost;
}

void nlp_gauss_newton(const NlpModel& m, const NlpProblem& p, const double* tau, Eigen::MatrixXd* h) {
  const int n = m.steps, nv = 2 * n;
  const Ctx ctx = context(m, p.tau_held_nm);
  // H = 2 Σ_k (∂y_k/∂T)ᵀ Q1 (∂y_k/∂T) + 2 Q2 (eq 5.35's residuals), in O(N²) rather than as a sum of
  // dense products. With the step Jacobians A_k = ∂w_{k+1}/∂w_k, B_k = ∂w_{k+1}/∂τ_k, the output
  // Jacobian C_k = ∂y_k/∂w_k and Q̃_k = 2 C_kᵀ Q1 C_k: the forward sensitivities S_{k+1} = A_k S_k +
  // B_k e_k (S_{k+1}[:, i] = ∂w_{k+1}/∂τ_i), the backward sums P_N = Q̃_N, P_k = Q̃_k + A_kᵀ P_{k+1} A_k
  // (the weight w_k's later outputs put on it), and then for i ≤ j
  //   H_ji = Σ_{k > j} (∂w_k/∂τ_j)ᵀ Q̃_k ∂w_k/∂τ_i = B_jᵀ P_{j+1} S_{j+1}[:, i].
  std::vector<Eigen::Matrix4d> a(static_cast<size_t>(n)), qt(static_cast<size_t>(n + 1));
  std::vector<Eigen::Matrix<double, 4, 2>> b(static_cast<size_t>(n));
  std::vector<Eigen::MatrixXd> sens(static_cast<size_t>(n));  // S_{k+1}, its first 2k + 2 columns
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(4, nv);
  double w[4] = {p.q0_rad[0], p.q0_rad[1], p.qd0_rad_s[0], p.qd0_rad_s[1]};
  for (int k = 0; k < n; ++k) {
    Dn<6> wd[4], ud[2], nw[4];
    for (int c = 0; c < 4; ++c) wd[c] = Dn<6>::var(w[c], c);
    for (int c = 0; c < 2; ++c) ud[c] = Dn<6>::var(tau[2 * k + c], 4 + c);
    step(ctx, wd, ud, nw);
    auto& ak = a[static_cast<size_t>(k)];
    auto& bk = b[static_cast<size_t>(k)];
    for (int r = 0; r < 4; ++r) {
      w[r] = nw[r].v;
      for (int c = 0; c < 4; ++c) ak(r, c) = nw[r].d[static_cast<size_t>(c)];
      for (int c = 0; c < 2; ++c) bk(r, c) = nw[r].d[static_cast<size_t>(4 + c)];
    }
    const int used = 2 * k + 2;  // T's later torques do not reach w_{k+1} yet
    s.leftCols(used) = (ak * s.leftCols(used)).eval();
    s.middleCols(2 * k, 2) += bk;
    sens[static_cast<size_t>(k)] = s.leftCols(used);
    Dn<4> w4[4], y[5];
    for (int c = 0; c < 4; ++c) w4[c] = Dn<4>::var(w[c], c);
    outputs(ctx, w4, y);
    Eigen::Matrix<double, 5, 4> cy;
    for (int r = 0; r < 5; ++r)
      for (int c = 0; c < 4; ++c) cy(r, c) = y[r].d[static_cast<size_t>(c)];
    Eigen::Matrix<double, 5, 1> q2w;
    for (int r = 0; r < 5; ++r) q2w[r] = 2.0 * m.q1[static_cast<size_t>(r)];
    qt[static_cast<size_t>(k + 1)] = cy.transpose() * q2w.asDiagonal() * cy;
  }
  h->setZero(nv, nv);
  Eigen::Matrix4d pk = qt[static_cast<size_t>(n)];  // P_{j+1}, from j = N − 1 down
  for (int j = n - 1; j >= 0; --j) {
    const Eigen::Matrix<double, 2, 4> bp = b[static_cast<size_t>(j)].transpose() * pk;
    const auto& sj = sens[static_cast<size_t>(j)];  // S_{j+1}: columns of τ_0..τ_j
    h->block(2 * j, 0, 2, 2 * j + 2).noalias() = bp * sj;
    if (j > 0) pk = qt[static_cast<size_t>(j)] + a[static_cast<size_t>(j)].transpose() * pk * a[static_cast<size_t>(j)];
  }
  h->triangularView<Eigen::StrictlyUpper>() = h->transpose();
  for (int k = 0; k < n; ++k) {
    (*h)(2 * k, 2 * k) += 2.0 * m.q2[0];
    (*h)(2 * k + 1, 2 * k + 1) += 2.0 * m.q2[1];
  }
}

const char* nlp_status_name(NlpStatus s) {
  switch (s) {
    case NlpStatus::kSuccess: return "success";
    case NlpStatus::kMaxIterations: return "max_iterations";
    case NlpStatus::kFailure: return "failure";
  }
  return "failure";
}

namespace {

const char* ipopt_status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown";
}

// The NLP as Ipopt sees it: n = 2N bounded variables, no constraints, exact gradient, Hessian by
// Gauss-Newton (dense lower triangle: in single shooting every torque reaches every later output)
// or limited-memory quasi-Newton. One object lives as long as its NlpSolver, so that Ipopt can
// re-optimize it (ReOptimizeTNLP keeps MUMPS' symbolic analysis and the algorithm objects); each
// solve points it at its problem and start.
class TorqueNlp final : public Ipopt::TNLP {
 public:
  explicit TorqueNlp(const NlpModel& m) : m_(m) {}

  // The problem and starting point of the next solve (both outlive it); z_l/z_u: bound multipliers
  // for a warm-started interior point, or null.
  void set(const NlpProblem* p, const double* x0, const double* z_l, const double* z_u) {
    p_ = p;
    x0_ = x0;
    z_l0_ = z_l;
    z_u0_ = z_u;
    x_.clear();
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = 2 * m_.steps;
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = m_.hessian == NlpHessian::kGaussNewton ? n * (n + 1) / 2 : 0;
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index, Ipopt::Number*,
                       Ipopt::Number*) override {
    for (Ipopt::Index i = 0; i < n; ++i) {  // eq 5.34 subject to |τ_i| ≤ limit_i
      x_l[i] = -m_.limit_nm[i % 2];
      x_u[i] = m_.limit_nm[i % 2];
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_l,
                          Ipopt::Number* z_u, Ipopt::Index, bool, Ipopt::Number*) override {
    if (!init_x) return false;  // init_lambda: no constraints, no multipliers to give
    std::copy_n(x0_, n, x);
    if (init_z) {
      if (z_l0_ == nullptr || z_u0_ == nullptr) return false;
      std::copy_n(z_l0_, n, z_l);
      std::copy_n(z_u0_, n, z_u);
    }
    return true;
  }
  bool get_scaling_parameters(Ipopt::Number& obj_scaling, bool& use_x_scaling, Ipopt::Index n,
                              Ipopt::Number* x_scaling, bool& use_g_scaling, Ipopt::Index,
                              Ipopt::Number*) override {
    // Each torque in units of its joint's limit: the two joints' variables span the same range.
    obj_scaling = 1.0;
    use_x_scaling = true;
    for (Ipopt::Index i = 0; i < n; ++i) x_scaling[i] = 1.0 / m_.limit_nm[i % 2];
    use_g_scaling = false;
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    obj_value = nlp_objective(m_, *p_, x, nullptr);
    return std::isfinite(obj_value);
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) override {
    const double f = nlp_objective(m_, *p_, x, grad_f);
    for (Ipopt::Index i = 0; i < n; ++i)
      if (!std::isfinite(grad_f[i])) return false;
    return std::isfinite(f);
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) override { return true; }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index*, Ipopt::Index*,
                  Ipopt::Number*) override {
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* i_row, Ipopt::Index* j_col, Ipopt::Number* values) override {
    if (m_.hessian != NlpHessian::kGaussNewton) return false;
    Ipopt::Index e = 0;
    if (values == nullptr) {  // dense lower triangle, row by row
      for (Ipopt::Index i = 0; i < n; ++i)
        for (Ipopt::Index j = 0; j <= i; ++j, ++e) {
          i_row[e] = i;
          j_col[e] = j;
        }
      return true;
    }
    nlp_gauss_newton(m_, *p_, x, &h_);
    for (Ipopt::Index i = 0; i < n; ++i)
      for (Ipopt::Index j = 0; j <= i; ++j, ++e) values[e] = obj_factor * h_(i, j);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* z_l,
                         const Ipopt::Number* z_u, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number obj_value, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_.assign(x, x + n);
    z_l_.assign(z_l, z_l + n);
    z_u_.assign(z_u, z_u + n);
    obj_ = obj_value;
  }

  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& z_l() const { return z_l_; }
  const std::vector<double>& z_u() const { return z_u_; }

 private:
  const NlpModel& m_;
  const NlpProblem* p_ = nullptr;
  const double* x0_ = nullptr;
  const double* z_l0_ = nullptr;
  const double* z_u0_ = nullptr;
  std::vector<double> x_, z_l_, z_u_;
  double obj_ = 0.0;
  Eigen::MatrixXd h_;
};

// Collects what Ipopt prints (the derivative checker's report).
class CaptureJournal final : public Ipopt::Journal {
 public:
  CaptureJournal() : Ipopt::Journal("capture", Ipopt::J_ITERSUMMARY) {}
  std::string text;

 protected:
  void PrintImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* str) override { text += str; }
  void PrintfImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* pformat, va_list ap) override {
    char buf[2048];
    std::vsnprintf(buf, sizeof buf, pformat, ap);
    text += buf;
  }
  void FlushBufferImpl() override {}
};

}  // namespace

NlpDerivativeCheck nlp_derivative_check(const NlpModel& m, const NlpProblem& p, const std::vector<double>& tau,
                                        double relative_tolerance) {
  if (static_cast<int>(tau.size()) != 2 * m.steps)
    throw std::invalid_argument("nlp_derivative_check: tau needs " + std::to_string(2 * m.steps) + " values");
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Jnlst()->DeleteAllJournals();  // nothing on the console
  Ipopt::SmartPtr<CaptureJournal> j = new CaptureJournal();
  j->SetAllPrintLevels(Ipopt::J_ITERSUMMARY);
  app->Jnlst()->AddJournal(Ipopt::SmartPtr<Ipopt::Journal>(GetRawPtr(j)));
  auto opt = app->Options();
  opt->SetStringValue("sb", "yes");
  opt->SetIntegerValue("print_level", 0);
  opt->SetStringValue("derivative_test", "first-order");
  opt->SetNumericValue("derivative_test_tol", relative_tolerance);
  opt->SetStringValue("nlp_scaling_method", "none");  // differences in N·m, not in units of the limits
  opt->SetStringValue("derivative_test_print_all", "no");
  opt->SetIntegerValue("max_iter", 0);
  opt->SetStringValue("hessian_approximation", "limited-memory");  // the GN Hessian is not exact
  // Ipopt checks at its (bound-pushed) starting point: keep that point where it was asked for.
  opt->SetNumericValue("bound_push", 1e-12);
  opt->SetNumericValue("bound_frac", 1e-12);
  std::istringstream none;
  if (app->Initialize(none) != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt Initialize failed");
  NlpModel mm = m;
  mm.hessian = NlpHessian::kLimitedMemory;
  Ipopt::SmartPtr<TorqueNlp> nlp = new TorqueNlp(mm);
  nlp->set(&p, tau.data(), nullptr, nullptr);
  app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  NlpDerivativeCheck r;
  r.log = j->text;
  if (r.log.find("No errors detected by derivative checker") != std::string::npos) {
    r.errors = 0;
  } else {
    const size_t at = r.log.find("Derivative checker detected ");
    if (at != std::string::npos) r.errors = std::atoi(r.log.c_str() + at + std::strlen("Derivative checker detected "));
  }
  return r;
}

struct NlpSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<TorqueNlp> nlp;
  bool optimized = false;            // OptimizeTNLP ran once: later solves re-optimize
  std::vector<double> z_l, z_u;      // bound multipliers of the warm start (empty: none)
};

NlpSolver::NlpSolver(const NlpModel& m) : model_(m), impl_(std::make_unique<Impl>()) {
  if (model_.steps < 1 || !(model_.step_s > 0)) throw std::invalid_argument("NlpSolver: steps and step_s must be > 0");
  impl_->app = IpoptApplicationFactory();
  impl_->nlp = new TorqueNlp(model_);
  auto opt = impl_->app->Options();
  opt->SetIntegerValue("print_level", model_.print_level);
  opt->SetStringValue("sb", "yes");  // no banner
  opt->SetStringValue("hessian_approximation",
                      model_.hessian == NlpHessian::kGaussNewton ? "exact" : "limited-memory");
  opt->SetIntegerValue("max_iter", static_cast<int>(model_.max_iterations));
  opt->SetNumericValue("tol", model_.tolerance);
  opt->SetIntegerValue("limited_memory_max_history", 20);
  opt->SetStringValue("nlp_scaling_method", "user-scaling");
  // The adaptive barrier update helps the quasi-Newton Hessian; with Gauss-Newton the monotone one
  // needs fewer linear solves per iteration (MUMPS' per-solve overhead dominates this small problem).
  opt->SetStringValue("mu_strategy", model_.hessian == NlpHessian::kGaussNewton ? "monotone" : "adaptive");
  // No constraints: a second-order correction has nothing to correct, yet each costs a back-solve.
  opt->SetIntegerValue("max_soc", 0);
  // MUMPS' workspace: Ipopt asks 1000 % over MUMPS' estimate by default, allocated and freed at
  // every factorization (malloc, page faults, brk trims were a fifth of the solve time).
  opt->SetIntegerValue("mumps_mem_percent", 5);
  // A warm start is already near the previous central path: keep it (and its multipliers) where
  // it is instead of pushing it 1 % into the box, so that 2-3 Newton steps finish it.
  opt->SetNumericValue("warm_start_bound_push", 1e-9);
  opt->SetNumericValue("warm_start_mult_bound_push", 1e-9);
  // No CPU-time bound (max_iter bounds a solve): Ipopt 3.11 measures it from the first
  // OptimizeTNLP, not from each re-optimization, so a long-lived solver would start failing every
  // solve once its total passed the bound. Nor would a clock belong in a deterministic solve.
  if (model_.print_level > 0) opt->SetStringValue("print_timing_statistics", "yes");
  std::istringstream none;  // no ipopt.opt file: the options above are the whole configuration
  const Ipopt::ApplicationReturnStatus st = impl_->app->Initialize(none);
  if (st != Ipopt::Solve_Succeeded)
    throw std::runtime_error(std::string("Ipopt Initialize failed: ") + ipopt_status_name(st));
}

NlpSolver::~NlpSolver() = default;

void NlpSolver::update_model(const plant::ArmParams& arm, const Vec2& kinetic_nm, const WallModel& wall) {
  model_.arm = arm;
  model_.friction.kinetic_nm = kinetic_nm;
  model_.friction.static_nm = model_.static_friction_ratio * kinetic_nm;
  model_.wall = wall;
}

void NlpSolver::reset() {
  warm_.clear();
  impl_->z_l.clear();
  impl_->z_u.clear();
}

NlpResult NlpSolver::solve(const NlpProblem& p, int shift_steps) {
  const size_t n = static_cast<size_t>(2 * model_.steps);
  std::vector<double> x0(n, 0.0);
  const bool warm = warm_.size() == n;
  if (warm) {
    // Warm start: the previous sequence shifted by shift_steps, its last torque held; the bound
    // multipliers shifted alike.
    const int s = std::clamp(shift_steps, 0, model_.steps - 1);
    auto shift = [&](std::vector<double>* v) {
      for (int k = 0; k < model_.steps; ++k) {
        const int from = std::min(k + s, model_.steps - 1);
        (*v)[static_cast<size_t>(2 * k)] = (*v)[static_cast<size_t>(2 * from)];
        (*v)[static_cast<size_t>(2 * k + 1)] = (*v)[static_cast<size_t>(2 * from + 1)];
      }
    };
    x0 = warm_;
    shift(&x0);
    if (impl_->z_l.size() == n && impl_->z_u.size() == n) {
      shift(&impl_->z_l);
      shift(&impl_->z_u);
    }
  }
  return run(p, x0, warm);
}

NlpResult NlpSolver::solve_from(const NlpProblem& p, const std::vector<double>& tau0) {
  impl_->z_l.clear();
  impl_->z_u.clear();
  return run(p, tau0, false);
}

NlpResult NlpSolver::run(const NlpProblem& p, const std::vector<double>& tau0, bool warm) {
  const int n = 2 * model_.steps;
  if (static_cast<int>(tau0.size()) != n || static_cast<int>(p.rx.size()) != model_.steps)
    throw std::invalid_argument("NlpSolver::solve_from: initial sequence or reference not sized for " +
                                std::to_string(model_.steps) + " steps");
  std::vector<double> x0(tau0);
  for (int i = 0; i < n; ++i) {
    const double l = model_.limit_nm[i % 2];
    x0[static_cast<size_t>(i)] = std::clamp(x0[static_cast<size_t>(i)], -l, l);
  }
  // A warm start with its multipliers starts the interior point close to the central path of the
  // previous solution (small barrier, the iterate barely pushed off the bounds); a cold one starts
  // at Ipopt's defaults.
  const bool with_z = warm && impl_->z_l.size() == static_cast<size_t>(n);
  auto opt = impl_->app->Options();
  opt->SetStringValue("warm_start_init_point", with_z ? "yes" : "no");
  opt->SetNumericValue("mu_init", with_z ? model_.warm_mu_init : 0.1);
  impl_->nlp->set(&p, x0.data(), with_z ? impl_->z_l.data() : nullptr, with_z ? impl_->z_u.data() : nullptr);
  const Ipopt::SmartPtr<Ipopt::TNLP> tnlp(GetRawPtr(impl_->nlp));
  const Ipopt::ApplicationReturnStatus st =
      impl_->optimized ? impl_->app->ReOptimizeTNLP(tnlp) : impl_->app->OptimizeTNLP(tnlp);
  impl_->optimized = true;
  NlpResult r;
  r.ipopt_code = static_cast<int>(st);
  r.ipopt_status = ipopt_status_name(st);
  if (st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level) r.status = NlpStatus::kSuccess;
  else if (st == Ipopt::Maximum_Iterations_Exceeded) r.status = NlpStatus::kMaxIterations;
  else r.status = NlpStatus::kFailure;
  Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = impl_->app->Statistics();
  if (IsValid(stats)) r.iterations = static_cast<uint32_t>(std::max(0, static_cast<int>(stats->IterationCount())));
  // The sequence Ipopt ended with (its best iterate on max_iter), else the start point.
  const TorqueNlp& t = *impl_->nlp;
  std::vector<double> x = static_cast<int>(t.x().size()) == n ? t.x() : x0;
  for (int i = 0; i < n; ++i) {  // Ipopt honours the bounds to its tolerance; make them exact
    const double l = model_.limit_nm[i % 2];
    x[static_cast<size_t>(i)] = std::clamp(x[static_cast<size_t>(i)], -l, l);
  }
  r.cost = nlp_objective(model_, p, x.data(), nullptr, &r.predicted);
  if (!std::isfinite(r.cost)) r.status = NlpStatus::kFailure;
  r.tau_nm.resize(static_cast<size_t>(model_.steps));
  for (int k = 0; k < model_.steps; ++k)
    r.tau_nm[static_cast<size_t>(k)] = Vec2(x[static_cast<size_t>(2 * k)], x[static_cast<size_t>(2 * k + 1)]);
  if (r.status != NlpStatus::kFailure && static_cast<int>(t.x().size()) == n) {
    warm_ = x;
    impl_->z_l = t.z_l();
    impl_->z_u = t.z_u();
  } else {
    reset();
  }
  return r;
}

}  // namespace foresight::mpc
