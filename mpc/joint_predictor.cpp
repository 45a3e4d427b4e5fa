#include "joint_predictor.h"

#include "controller.h"


namespace foresight::mpc {

double joint_rollout_cost(const JointProblem& p, const Vec2& tau, bool* contact) {
  Vec2 q = p.q0_rad, qd = p.qd0_rad_s;
  const double dt = p.step_s;
  // The arm's position terms (plant/arm.h), evaluated once per predictor step (frozen: at q0).
  const plant::ArmTerms<double> kin0 = plant::arm_kinematics(p.arm, q);
  plant::ArmTerms<double> kin = kin0;
  double cost = 0.0;
  bool any = false;
  const auto& w = p.q1;
  for (int k = 0;; ++k) {
    if (k > 0) plant::arm_kinematics(p.arm, q[0], q[1], &kin);
    const plant::ArmTerms<double>& km = p.freeze ? kin0 : kin;  // J and M of the dynamics
    const Mat2 j = plant::jacobian(km);
    const Vec2 x = plant::tip_position(kin);
    const Vec2 v = j * qd;
    const double pn = plant::tip_normal_load(p.wall, x[0], v[0]);
    if (pn > 0) any = true;
    if (k >= 1) {
      const int i = k - 1;
      const double e[5] = {x[0] - p.rx[i], x[1] - p.ry[i], v[0] - p.rvx[i], v[1] - p.rvy[i], pn - p.rf[i]};
      for (int m = 0; m < 5; ++m) cost += w[m] * e[m] * e[m];
    }
    if (k == p.steps) break;
    // Wall reaction on the tip: −P along x, kinetic friction against the tangential speed.
    const double ft = plant::banded_surface_friction(p.wall, pn, v[1], p.friction_band_m_s);
    const Vec2 r = j.transpose() * Vec2(-pn, ft) + tau;  // eq 5.45
    double qdd[2];
    plant::solve_inertia(km, r.data(), qdd);
    qd += dt * Vec2(qdd[0], qdd[1]);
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
