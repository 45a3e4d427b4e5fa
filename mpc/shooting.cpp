#include "shooting.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

#include "stiffness.h"

namespace foresight::mpc {

namespace {

using Vec8 = Eigen::Matrix<double, 8, 1>;
using Mat4 = Eigen::Matrix4d;

// Reference at grid time index u (fractional: RK4's half steps interpolate linearly).
void reference(const ShootingProblem& p, double u, double r[5]) {
  const int n = static_cast<int>(p.rx.size()) - 1;
  const int i = std::clamp(static_cast<int>(std::floor(u)), 0, std::max(0, n - 1));
  const double a = std::clamp(u - i, 0.0, 1.0);
  const std::vector<double>* v[5] = {&p.rx, &p.ry, &p.rvx, &p.rvy, &p.rf};
  for (int c = 0; c < 5; ++c) r[c] = n <= 0 ? (*v[c])[0] : (1 - a) * (*v[c])[static_cast<size_t>(i)] + a * (*v[c])[static_cast<size_t>(i + 1)];
}

// The stationary condition, eq 6.25: τ = −½ Q2⁻¹ G(w)ᵀ λ (G = ∂f/∂τ does not depend on τ).
Vec2 stationary_torque(const ShootingModel& m, const ShootingProblem& p, const double* w, const double* lam) {
  double f[4], g[8];
  const double zero[2] = {0.0, 0.0};
  nlp_dynamics(m.nlp, -p.tau_friction_nm, w, zero, f, nullptr, g);
  Vec2 tau;
  for (int c = 0; c < 2; ++c) {
    double s = 0.0;
    for (int r = 0; r < 4; ++r) s += g[2 * r + c] * lam[r];
    tau[c] = -0.5 * s / m.nlp.q2[c];
  }
  return tau;
}

// Right-hand side of the state and costate equations (eq 6.17, 6.19) at z = (w, λ); also the
// integrand L = (y − r)ᵀ Q1 (y − r) + τᵀ Q2 τ and the normal force.
Vec8 rhs(const ShootingModel& m, const ShootingProblem& p, double u, const Vec8& z, double* l, double* fn) {
  const double* w = z.data();
  const double* lam = z.data() + 4;
  const Vec2 tau = stationary_torque(m, p, w, lam);
  double f[4], a[16], y[5], c[20], r[5];
  nlp_dynamics(m.nlp, -p.tau_friction_nm, w, tau.data(), f, a, nullptr);
  nlp_outputs(m.nlp, w, y, c);
  reference(p, u, r);
  Vec8 dz;
  double cost = m.nlp.q2[0] * tau[0] * tau[0] + m.nlp.q2[1] * tau[1] * tau[1];
  double e[5];
  for (int k = 0; k < 5; ++k) {
    e[k] = y[k] - r[k];
    cost += m.nlp.q1[static_cast<size_t>(k)] * e[k] * e[k];
  }
  for (int i = 0; i < 4; ++i) {
    dz[i] = f[i];
    // λ̇ = −(∂f/∂w)ᵀ λ − 2 (∂y/∂w)ᵀ Q1 (y − r): −∂H/∂w with H = L + λᵀ f (the thesis prints the
    // tracking term with a + in eq 4.31 and 5.39, with a − in eq 6.19; − is the one that follows).
    double s = 0.0;
    for (int j = 0; j < 4; ++j) s += a[4 * j + i] * lam[j];
    for (int k = 0; k < 5; ++k) s += 2.0 * c[4 * k + i] * m.nlp.q1[static_cast<size_t>(k)] * e[k];
    dz[4 + i] = -s;
  }
  if (l) *l = cost;
  if (fn) *fn = y[4];
  return dz;
}

// One shot (step 2): integrates (w, λ) over the horizon from (w0, λ0) by RK4. Returns false on
// overflow (non-finite, or beyond costate_limit), with *why set.
struct Shot {
  Vec4 lambda_end = Vec4::Zero();
  double cost = 0.0;
  bool contact = false;
};

bool shoot(const ShootingModel& m, const ShootingProblem& p, const Vec4& lambda0, Shot* s, ShootingResult* rec,
           std::string* why) {
  const double h = m.horizon_s / m.steps;
  Vec8 z;
  z << p.w0, lambda0;
  s->cost = 0.0;
  s->contact = false;
  if (rec) {
    rec->tip_m.assign(static_cast<size_t>(m.steps + 1), Vec2::Zero());
    rec->force_n.assign(static_cast<size_t>(m.steps + 1), 0.0);
    rec->tau_nm.assign(static_cast<size_t>(m.steps + 1), Vec2::Zero());
  }
  for (int k = 0; k <= m.steps; ++k) {
    double l0, fn;
    const Vec8 k1 = rhs(m, p, k, z, &l0, &fn);
    if (fn > 0) s->contact = true;
    if (rec) {
      double y[5];
      nlp_outputs(m.nlp, z.data(), y, nullptr);
      rec->tip_m[static_cast<size_t>(k)] = Vec2(y[0], y[1]);
      rec->force_n[static_cast<size_t>(k)] = y[4];
      rec->tau_nm[static_cast<size_t>(k)] = stationary_torque(m, p, z.data(), z.data() + 4);
    }
    if (k == m.steps) break;
    const Vec8 k2 = rhs(m, p, k + 0.5, z + 0.5 * h * k1, nullptr, nullptr);
    const Vec8 k3 = rhs(m, p, k + 0.5, z + 0.5 * h * k2, nullptr, nullptr);
    double l1;
    const Vec8 k4 = rhs(m, p, k + 1.0, z + h * k3, &l1, nullptr);
    z += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    s->cost += 0.5 * h * (l0 + l1);  // trapezoidal ∫ L dt
    if (!z.allFinite() || z.cwiseAbs().maxCoeff() > m.costate_limit || !std::isfinite(s->cost)) {
      *why = "numerical overflow of the shot at t = " + std::to_string((k + 1) * h) + " s";
      return false;
    }
  }
  s->lambda_end = z.tail<4>();
  return true;
}

}  // namespace

ShootingModel thesis_shooting_model(const config::ControllerConfig& c) {
  ShootingModel m;
  m.nlp = nlp_model(c);
  m.nlp.joint_friction = false;
  m.compensation_band_rad_s = c.empi().friction_band_rad_s() > 0 ? c.empi().friction_band_rad_s() : 0.01;
  m.nlp.q1 = {1e5, 1e5, 0.2, 0.2, 100.0};  // eq 6.27
  m.nlp.q2 = Vec2(0.03, 0.03);
  m.horizon_s = 0.05;
  m.steps = 50;
  return m;
}

ShootingProblem shooting_problem(const ShootingModel& m, const ControllerInput& in) {
  ShootingProblem p;
  p.w0 << in.q_rad, in.qd_rad_s;
  p.tau_friction_nm = friction_compensation(m.nlp.friction.kinetic_nm[0], m.nlp.friction.kinetic_nm[1], in.qd_rad_s,
                                            m.compensation_band_rad_s);
  const size_t n = static_cast<size_t>(m.steps + 1);
  for (auto* v : {&p.rx, &p.ry, &p.rvx, &p.rvy, &p.rf}) v->assign(n, 0.0);
  for (size_t k = 0; k < n; ++k) {
    const RefSample r = reference_at(in, static_cast<double>(k) * m.horizon_s / m.steps);
    p.rx[k] = r.pos_m[0];
    p.ry[k] = r.pos_m[1];
    p.rvx[k] = r.vel_m_s[0];
    p.rvy[k] = r.vel_m_s[1];
    p.rf[k] = r.force_n;
  }
  return p;
}

const char* shooting_status_name(ShootingStatus s) {
  switch (s) {
    case ShootingStatus::kConverged: return "converged";
    case ShootingStatus::kMaxIterations: return "max_iterations";
    case ShootingStatus::kDiverged: return "diverged";
    case ShootingStatus::kSingular: return "singular";
  }
  return "diverged";
}

ShootingResult solve_shooting(const ShootingModel& m, const ShootingProblem& p, const Vec4& lambda0) {
  ShootingResult r;
  if (!(m.nlp.q2[0] > 0) || !(m.nlp.q2[1] > 0) || m.steps < 1 || static_cast<int>(p.rx.size()) != m.steps + 1) {
    r.status = ShootingStatus::kSingular;
    r.reason = "Q2 must be positive and the reference sized for the grid";
    return r;
  }
  // The residual in units of each costate's own size at the start (1 where that is below 1): the
  // position and velocity costates differ by orders of magnitude.
  Vec4 scale = lambda0.cwiseAbs().cwiseMax(1.0);
  auto residual = [&](const Vec4& le) { return le.cwiseQuotient(scale).cwiseAbs().maxCoeff(); };
  Vec4 lam = lambda0;
  Shot s;
  std::string why;
  if (!shoot(m, p, lam, &s, nullptr, &why)) {  // step 2: the first shot
    r.status = ShootingStatus::kDiverged;
    r.reason = why;
    r.lambda0 = lam;
    return r;
  }
  bool contact = s.contact;
  double res = residual(s.lambda_end);
  r.residual_history.push_back(res);
  r.status = ShootingStatus::kMaxIterations;
  for (uint32_t it = 0; it <= m.max_iterations; ++it) {
    if (res < m.tolerance) {  // step 3
      r.status = ShootingStatus::kConverged;
      break;
    }
    if (it == m.max_iterations) break;
    // Step 4: the Jacobian ∂λ(t_f)/∂λ0 by one perturbed shot per component.
    Mat4 jac;
    for (int i = 0; i < 4; ++i) {
      Vec4 lp = lam;
      const double d = m.fd_step * std::max(1.0, std::abs(lam[i]));
      lp[i] += d;
      Shot sp;
      if (!shoot(m, p, lp, &sp, nullptr, &why)) {
        r.status = ShootingStatus::kDiverged;
        r.reason = "perturbed shot: " + why;
        break;
      }
      contact = contact || sp.contact;
      jac.col(i) = (sp.lambda_end - s.lambda_end) / d;
    }
    if (r.status == ShootingStatus::kDiverged) break;
    const Eigen::PartialPivLU<Mat4> lu(jac);
    const double rcond = lu.rcond();
    if (!(rcond > m.min_rcond)) {
      r.status = ShootingStatus::kSingular;
      r.reason = "Jacobian of the shot singular (rcond " + std::to_string(rcond) + ")";
      break;
    }
    // Step 5: Newton's correction.
    const Vec4 next = lam + lu.solve(-s.lambda_end);
    Shot sn;
    if (!shoot(m, p, next, &sn, nullptr, &why)) {
      r.status = ShootingStatus::kDiverged;
      r.reason = why;
      break;
    }
    contact = contact || sn.contact;
    const double rn = residual(sn.lambda_end);
    ++r.iterations;
    r.residual_history.push_back(rn);
    // Step 6: divergence test on the residual's growth.
    if (!(rn <= m.growth_limit * res)) {
      r.status = ShootingStatus::kDiverged;
      r.reason = "residual grew from " + std::to_string(res) + " to " + std::to_string(rn);
      lam = next;
      res = rn;
      break;
    }
    lam = next;
    s = sn;
    res = rn;
  }
  if (r.status == ShootingStatus::kMaxIterations)
    r.reason = "no convergence in " + std::to_string(m.max_iterations) + " corrections (residual " +
               std::to_string(res) + ")";
  r.residual = res;
  r.lambda0 = lam;
  r.contact_predicted = contact;
  if (r.status != ShootingStatus::kConverged) return r;  // no command, no trajectory: nothing to apply
  Shot fin;
  shoot(m, p, lam, &fin, &r, &why);
  r.cost = fin.cost;
  // Step 8: the first optimal command from w0, λ0 and the stationary condition.
  r.tau0_nm = stationary_torque(m, p, p.w0.data(), lam.data());
  return r;
}

}  // namespace foresight::mpc
