#include "predictor.h"

namespace foresight::mpc {

WallModel wall_model(const config::EnvironmentConfig& e) { return plant::contact_params(e); }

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
  bool stuck_all[2] = {p.joint_friction, p.joint_friction};
  bool surface_stuck = true;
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
    pn = plant::tip_normal_load(p.wall, x, vx);  // force of the tip on the wall, + into it
    if (value(pn) > 0) contact = true;
    if (k >= 1) {  // eq 5.35: outputs y = (x, y, ẋ, ẏ, f_n) at steps 1..h_p
      const int i = k - 1;
      add(w[0], x - p.rx[i]);
      add(w[1], y - p.ry[i]);
      add(w[2], vx - p.rvx[i]);
      add(w[3], vy - p.rvy[i]);
      if (p.gap_cost_n > 0 && value(pn) <= 0 && p.rf[i] > 0) {
        // In contact and asked to stay: a predicted separation costs the force it would take to
        // close the gap (K·d, bounded), not just the missing reference force.
        S fv = p.wall.stiffness_n_m * plant::penetration(p.wall, x);
        if (value(fv) < -p.gap_cost_n) fv = S(-p.gap_cost_n);
        add(w[4], fv - p.rf[i]);
      } else {
        add(w[4], pn - p.rf[i]);
      }
    }
    if (k == first_steps && info) info->v_first_m_s = {value(vx), value(vy)};
    if (k == p.steps) break;
    if (p.reevaluate) {  // §5.2.5: M_x(q)⁻¹ = J M⁻¹ Jᵀ along the prediction
      const plant::ArmTerms<double> at = plant::arm_kinematics(p.arm, q);
      mi = plant::op_space_inverse_inertia(at);
      q += dt * plant::jacobian(at).inverse() * Vec2(value(vx), value(vy));
    }
    // Reaction of the wall on the tip: −P along x, surface friction along y. Coulomb friction
    // regularized over a tangential speed band (viscous inside it), solved implicitly for the new
    // tangential speed: stable at any step, and a push along the wall always has a gradient (a
    // stiction model would give the search none while the tip sticks).
    const S ay_free = cy + p.dist_m_s2[1] - mi(1, 0) * pn;
    S ft(0.0);
    if (value(pn) > 0) {
      // ft = banded_surface_friction(v_new) with v_new = v_free + dt·M_x⁻¹_yy·ft: inside the band
      // the law is linear in v_new, so v_new has the closed form below; outside, its sign is v_free's.
      const S lim = p.wall.mu_kinetic * pn;
      const S vfree = vy + dt * ay_free;
      const double band = p.surface_band_m_s;
      const S vnew = vfree / (1.0 + (dt * mi(1, 1) / band) * lim);
      ft = plant::banded_surface_friction(p.wall, pn, vnew, band);
      if (!(std::abs(value(vnew)) < band)) surface_stuck = false;
    } else {
      surface_stuck = false;
    }
    if (!p.joint_friction) {
      const S ax = cx + p.dist_m_s2[0] - mi(0, 0) * pn + mi(0, 1) * ft;
      const S ay = ay_free + mi(1, 1) * ft;
      vx = vx + dt * ax;
      vy = vy + dt * ay;
    } else {
      // Joint space, frozen M and J: M q̈ = w − τf with w = M J⁻¹(c + d̂) + Jᵀ f_tip + τ̂f.
      const S ux = cx + p.dist_m_s2[0], uy = cy + p.dist_m_s2[1];
      const S fx = -pn;
      S tq[2];
      for (int i = 0; i < 2; ++i) {
        tq[i] = p.m(i, 0) * (p.jinv(0, 0) * ux + p.jinv(0, 1) * uy) + p.m(i, 1) * (p.jinv(1, 0) * ux + p.jinv(1, 1) * uy) +
               p.j(0, i) * fx + p.j(1, i) * ft + p.tau_comp_nm[i];
      }
      S qd[2] = {p.jinv(0, 0) * vx + p.jinv(0, 1) * vy, p.jinv(1, 0) * vx + p.jinv(1, 1) * vy};
      bool rest[2], stuck[2] = {false, false};
      S tf[2];
      for (int i = 0; i < 2; ++i) {
        rest[i] = std::abs(value(qd[i])) < p.stick_band_rad_s;
        const double sg = value(qd[i]) > 0 ? 1.0 : -1.0;
        tf[i] = S(rest[i] ? 0.0 : sg * p.kinetic_nm[i]);
      }
      // eq 5.3: a joint at rest sticks while the torque that holds it is inside ±τs.
      if (rest[0] && rest[1] && std::abs(value(tq[0])) <= p.static_nm[0] && std::abs(value(tq[1])) <= p.static_nm[1]) {
        stuck[0] = stuck[1] = true;
      } else {
        for (int i = 0; i < 2; ++i) {
          if (!rest[i]) continue;
          const int o = 1 - i;
          // Joint o moves (or breaks away in the direction of its torque).
          S tfo = tf[o];
          if (rest[o]) tfo = S(value(tq[o]) > 0 ? p.kinetic_nm[o] : -p.kinetic_nm[o]);
          const S qddo = (1.0 / p.m(o, o)) * (tq[o] - tfo);
          const S hold = tq[i] - p.m(i, o) * qddo;
          if (std::abs(value(hold)) <= p.static_nm[i]) {
            stuck[i] = true;
            tf[i] = hold;
            tf[o] = tfo;
            break;
          }
          tf[i] = S(value(hold) > 0 ? p.kinetic_nm[i] : -p.kinetic_nm[i]);
        }
      }
      S qdd[2];
      if (stuck[0] && stuck[1]) {
        qdd[0] = qdd[1] = S(0.0);
      } else {
        const S r0 = tq[0] - tf[0], r1 = tq[1] - tf[1];
        qdd[0] = p.minv(0, 0) * r0 + p.minv(0, 1) * r1;
        qdd[1] = p.minv(1, 0) * r0 + p.minv(1, 1) * r1;
      }
      for (int i = 0; i < 2; ++i) {
        if (stuck[i]) {
          qd[i] = S(0.0);
          qdd[i] = S(0.0);
        } else {
          stuck_all[i] = false;
        }
        qd[i] = qd[i] + dt * qdd[i];
      }
      vx = p.j(0, 0) * qd[0] + p.j(0, 1) * qd[1];
      vy = p.j(1, 0) * qd[0] + p.j(1, 1) * qd[1];
    }
    x = x + dt * vx;
    y = y + dt * vy;
  }
  if (info) {
    info->contact = contact;
    info->x_end_m = {value(x), value(y)};
    info->v_end_m_s = {value(vx), value(vy)};
    info->f_end_n = value(pn);
    info->stuck_all[0] = stuck_all[0];
    info->stuck_all[1] = stuck_all[1];
    info->surface_stuck = surface_stuck;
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
