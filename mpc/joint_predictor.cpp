#include "joint_predictor.h"

#include "controller.h"

#include <cmath>

namespace foresight::mpc {

namespace {
// Tip position, Jacobian and inverse inertia from one evaluation of the trigonometric functions
// (the same formulas as plant/arm.h, fused: this is the predictor's inner loop).
struct Kin {
  Vec2 x;
  Mat2 j, minv;
};
inline void kinematics(const plant::ArmParams& a, const Vec2& q, Kin* k) {
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  const double c12 = std::cos(q[0] + q[1]), s12 = std::sin(q[0] + q[1]);
  const double c2 = c1 * c12 + s1 * s12;  // cos(q2) = cos(q12 − q1)
  k->x << a.l1_m * c1 + a.l2_m * c12, a.l1_m * s1 + a.l2_m * s12;
  k->j << -a.l1_m * s1 - a.l2_m * s12, -a.l2_m * s12, a.l1_m * c1 + a.l2_m * c12, a.l2_m * c12;
  const double m11 = a.theta1_kgm2 + 2 * a.theta3_kgm2 * c2, m12 = a.theta2_kgm2 + a.theta3_kgm2 * c2;
  const double m22 = a.theta2_kgm2;
  const double det = m11 * m22 - m12 * m12;
  k->minv << m22 / det, -m12 / det, -m12 / det, m11 / det;
}
}  // namespace

double joint_rollout_cost(const JointProblem& p, const Vec2& tau, bool* contact) {
  Vec2 q = p.q0_rad, qd = p.qd0_rad_s;
  const double dt = p.step_s;
  Kin kin;
  kinematics(p.arm, q, &kin);
  const Mat2 j0 = kin.j, minv0 = kin.minv;
  double cost = 0.0;
  bool any = false;
  const auto& w = p.q1;
  for (int k = 0;; ++k) {
    if (k > 0) kinematics(p.arm, q, &kin);
    const Mat2& j = p.freeze ? j0 : kin.j;
    const Mat2& minv = p.freeze ? minv0 : kin.minv;
    const Vec2& x = kin.x;
    const Vec2 v = j * qd;
    const double pn = normal_load(p.wall, x[0], v[0]);
    if (pn > 0) any = true;
    if (k >= 1) {
      const int i = k - 1;
      const double e[5] = {x[0] - p.rx[i], x[1] - p.ry[i], v[0] - p.rvx[i], v[1] - p.rvy[i], pn - p.rf[i]};
      for (int m = 0; m < 5; ++m) cost += w[m] * e[m] * e[m];
    }
    if (k == p.steps) break;
    // Wall reaction on the tip: −P along x, kinetic friction against the tangential speed.
    const double ft = -p.wall.mu * pn * std::clamp(v[1] / p.friction_band_m_s, -1.0, 1.0);
    const Vec2 qdd = minv * (j.transpose() * Vec2(-pn, ft) + tau);  // eq 5.45
    qd += dt * qdd;
    q += dt * qd;
  }
  if (contact) *contact = any;
  return cost;
}

void fill_joint_reference(const ControllerInput& in, JointProblem* p) {
  for (int k = 1; k <= p->steps; ++k) {
    const RefSample r = reference_at(in, k * p->step_s);
    const int i = k - 1;
    p->rx[i] = r.pos_m[0];
    p->ry[i] = r.pos_m[1];
    p->rvx[i] = r.vel_m_s[0];
    p->rvy[i] = r.vel_m_s[1];
    p->rf[i] = r.force_n;
  }
}

}  // namespace foresight::mpc
