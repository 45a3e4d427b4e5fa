#include "predictor.h"

namespace foresight::mpc {

WallModel wall_model(const config::EnvironmentConfig& e) {
  WallModel w;
  w.x_wall_m = e.wall_x_m();
  w.radius_m = e.tip_radius_m();
  w.stiffness_n_m = e.stiffness_n_m();
  w.restitution = e.restitution();
  w.mu = e.mu_kinetic();
  w.unload_band_m_s = e.unload_band_m_s();
  return w;
}

namespace {

// One rollout, generic in the scalar type (double for the cost, Dual2 for the sensitivities).
// Semi-implicit Euler (velocity first), which keeps the stiff wall's oscillation undamped and stable
// at the 0.5 ms step.
template <typename S>
double rollout(const PredictorProblem& p, const S& cx, const S& cy, Mat2* h, Vec2* g, RolloutInfo* info,
               int first_steps) {
  S x = p.x0_m[0], y = p.x0_m[1], vx = p.v0_m_s[0], vy = p.v0_m_s[1];
  const double dt = p.step_s;
  Mat2 mi = p.mx_inv;
  Vec2 q = p.q0_rad;
  double cost = 0.0;
  bool contact = false;
  const auto& w = p.q1;
  auto add = [&](double wt, const S& e) {
    const double ev = value(e);
    cost += wt * ev * ev;
    if constexpr (std::is_same_v<S, Dual2>) {
      (*h)(0, 0) += wt * e.d0 * e.d0;
      (*h)(0, 1) += wt * e.d0 * e.d1;
      (*h)(1, 1) += wt * e.d1 * e.d1;
      (*g)[0] += wt * ev * e.d0;
      (*g)[1] += wt * ev * e.d1;
    }
  };
  S pn(0.0);
  for (int k = 0;; ++k) {
    pn = normal_load(p.wall, x, vx);  // force of the tip on the wall, + into it
    if (value(pn) > 0) contact = true;
    if (k >= 1) {  // eq 5.35: outputs y = (x, y, ẋ, ẏ, f_n) at steps 1..h_p
      const int i = k - 1;
      add(w[0], x - p.rx[i]);
      add(w[1], y - p.ry[i]);
      add(w[2], vx - p.rvx[i]);
      add(w[3], vy - p.rvy[i]);
      add(w[4], pn - p.rf[i]);
    }
    if (k == first_steps && info) info->v_first_m_s = {value(vx), value(vy)};
    if (k == p.steps) break;
    if (p.reevaluate) {  // §5.2.5: M_x(q)⁻¹ = J M⁻¹ Jᵀ along the prediction
      const Mat2 j = plant::jacobian(p.arm, q);
      mi = j * plant::mass_matrix(p.arm, q).inverse() * j.transpose();
      q += dt * j.inverse() * Vec2(value(vx), value(vy));
    }
    // Reaction of the wall on the tip: −P along x, surface friction along y. The friction is the
    // one that would stop the tangential motion within the step, saturated at μP (stiction inside
    // the cone, kinetic friction outside it), which stays stable at any step.
    const S ay_free = cy + p.dist_m_s2[1] - mi(1, 0) * pn;
    S ft(0.0);
    if (value(pn) > 0) {
      const S stop = -(1.0 / (dt * mi(1, 1))) * (vy + dt * ay_free);
      const S lim = p.wall.mu * pn;
      if (value(stop) > value(lim)) ft = lim;
      else if (value(stop) < -value(lim)) ft = -lim;
      else ft = stop;
    }
    const S ax = cx + p.dist_m_s2[0] - mi(0, 0) * pn + mi(0, 1) * ft;
    const S ay = ay_free + mi(1, 1) * ft;
    vx = vx + dt * ax;
    vy = vy + dt * ay;
    x = x + dt * vx;
    y = y + dt * vy;
  }
  if (info) {
    info->contact = contact;
    info->x_end_m = {value(x), value(y)};
    info->v_end_m_s = {value(vx), value(vy)};
    info->f_end_n = value(pn);
  }
  return cost;
}

}  // namespace

double rollout_cost(const PredictorProblem& p, const Vec2& c, RolloutInfo* info, int first_steps) {
  return rollout<double>(p, c[0], c[1], nullptr, nullptr, info, first_steps);
}

double rollout_gauss_newton(const PredictorProblem& p, const Vec2& c, Mat2* h, Vec2* g, RolloutInfo* info) {
  h->setZero();
  g->setZero();
  const double cost = rollout<Dual2>(p, Dual2(c[0], 1.0, 0.0), Dual2(c[1], 0.0, 1.0), h, g, info, -1);
  (*h)(1, 0) = (*h)(0, 1);
  return cost;
}

}  // namespace foresight::mpc
