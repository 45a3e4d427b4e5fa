#include "plant.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "plant_config.h"

namespace foresight::plant {

namespace {

constexpr int kMaxEventsPerStep = 16;  // located events per plant step (Zeno guard)
constexpr int kBisections = 24;        // event time to 2^-24 of the trial step (30 ps at 0.5 ms)
constexpr int kMaxLugreSubsteps = 4096;

double sgn(double v) { return (v > 0) - (v < 0); }

// Amplifier output over a control period: first-order response to the held quantized command
// (closed form, so the integrator sees an explicit function of time).
struct TorqueHold {
  Vec2 target = Vec2::Zero(), start = Vec2::Zero();
  double omega = 0, t0 = 0;
  Vec2 at(double t) const {
    if (!(omega > 0)) return target;
    return target + (start - target) * std::exp(-omega * (t - t0));
  }
};

// Everything the right-hand side computes at one state under fixed modes.
struct Eval {
  Vec2 qdd = Vec2::Zero(), zd = Vec2::Zero();
  Vec2 tau_f = Vec2::Zero();   // joint friction torque (enters the dynamics as -τ_f)
  double p_n = 0;              // normal load of the wall on the tip
  double t_n = 0;              // tangential force of the wall on the tip
  double f_eq = 0;             // eq 6.10
  double d_m = 0;
  double ydd = 0;              // tangential tip acceleration
  Vec2 tip = Vec2::Zero(), tip_vel = Vec2::Zero();
};

bool surface_frictional(const PlantModel& m) { return m.contact.mu_static > 0 || m.contact.mu_kinetic > 0; }

// Right-hand side: M q̈ + N = τ - τ_f + Jᵀ f_tip (eq 2.49, G = 0), with stuck joints (q̈_i = 0) and
// a stuck tip (ÿ = 0) as constraints whose multipliers are the friction torque / force (eq 6.3-6.4).
void evaluate(const PlantModel& m, const Modes& md, const Vec2& tau, const State& s, Eval* e) {
  // The arm's terms (plant/arm.h, eq 6.1 corrected), evaluated once at this state.
  ArmTerms<double> at;
  arm_terms(m.arm, s.q[0], s.q[1], s.qd[0], s.qd[1], &at);
  const Mat2 j = jacobian(at);
  e->tip = tip_position(at);
  e->tip_vel = tip_velocity(at);
  const Mat2 minv = inverse_mass_matrix(at);
  const Vec2 nq = coriolis(at);
  const Vec2 jdqd = jacobian_dot_qd(at);
  Vec2 b = tau - nq;

  e->d_m = penetration(m.contact, e->tip);
  e->p_n = m.contact_enabled ? normal_load(m.contact, e->d_m, e->tip_vel[0], md.restitution) : 0.0;
  b -= e->p_n * j.row(0).transpose();  // wall pushes the tip along n = (-1, 0)

  e->tau_f.setZero();
  e->zd.setZero();
  const JointFrictionParams& fr = m.friction;
  const bool cl = coulomb_like(fr);
  for (int i = 0; i < 2; ++i) {
    if (cl) {
      if (md.joint[i] == SlipMode::kSliding) e->tau_f[i] = sliding_friction(fr, i, s.qd[i], md.joint_dir[i]);
    } else if (fr.model == config::LUGRE) {  // eq 2.14-2.15 (Canudas de Wit form)
      const double g = sliding_level(fr, i, s.qd[i]) + stribeck_excess(fr, i, s.qd[i]);
      const double zd = g > 0 ? s.qd[i] - fr.lugre_sigma0_nm_rad * std::abs(s.qd[i]) * s.z[i] / g : s.qd[i];
      e->zd[i] = zd;
      e->tau_f[i] = fr.lugre_sigma0_nm_rad * s.z[i] + fr.lugre_sigma1_nm_s_rad * zd + fr.viscous_nm_s_rad[i] * s.qd[i];
    }
  }
  b -= e->tau_f;

  e->t_n = 0;
  const bool loaded = e->p_n > 0;
  if (loaded && md.surface == SlipMode::kSliding) {
    e->t_n = kinetic_surface_friction(m.contact, e->p_n, md.surface_dir);  // eq 6.9, kinetic
    b += e->t_n * j.row(1).transpose();
  }

  const bool st0 = cl && md.joint[0] == SlipMode::kStuck, st1 = cl && md.joint[1] == SlipMode::kStuck;
  const bool surf = loaded && md.surface == SlipMode::kStuck;
  if (st0 && st1) {
    // Both joints stuck: the arm cannot move; their friction is whatever keeps q̈ = 0.
    e->qdd.setZero();
    if (surf) {
      // Joints and wall all stuck: 2 balance equations for 3 reactions (statically indeterminate).
      // The reactions form a line, λ = -b - s·J_y (joint torques on the joints), T = s (wall);
      // take the s that loads each in proportion to its static limit (weighted least squares),
      // clamped into the range where every reaction is within its limit, if that range exists.
      const double lim[3] = {fr.static_nm[0], fr.static_nm[1], m.contact.mu_static * e->p_n};
      const double jy[2] = {j(1, 0), j(1, 1)};
      double num = 0, den = 0, lo = -std::numeric_limits<double>::infinity(), hi = -lo;
      bool feasible = true;
      for (int i = 0; i < 2; ++i) {
        const double w = 1.0 / std::max(lim[i] * lim[i], 1e-300);
        num += b[i] * jy[i] * w;
        den += jy[i] * jy[i] * w;
        if (jy[i] != 0.0) {
          double a = (-b[i] - lim[i]) / jy[i], c = (-b[i] + lim[i]) / jy[i];
          if (a > c) std::swap(a, c);
          lo = std::max(lo, a);
          hi = std::min(hi, c);
        } else if (std::abs(b[i]) >= lim[i]) {
          feasible = false;
        }
      }
      den += 1.0 / std::max(lim[2] * lim[2], 1e-300);
      lo = std::max(lo, -lim[2]);
      hi = std::min(hi, lim[2]);
      double sol = -num / den;
      if (feasible && lo < hi) {
        const double margin = 1e-9 * (hi - lo);  // strictly inside: the limits themselves count as slip
        sol = std::clamp(sol, lo + margin, hi - margin);
      }
      e->tau_f[0] += b[0] + jy[0] * sol;
      e->tau_f[1] += b[1] + jy[1] * sol;
      e->t_n = sol;
    } else {
      e->tau_f += b;
    }
  } else {
    // Constraint rows G q̈ = c with multipliers λ: M q̈ = b + Gᵀ λ.
    Vec2 g[2];
    double c[2];
    int kind[2];  // 0, 1: joint; 2: surface
    int n = 0;
    for (int i = 0; i < 2; ++i)
      if (i == 0 ? st0 : st1) {
        g[n] = Vec2::Unit(i);
        c[n] = 0.0;
        kind[n++] = i;
      }
    if (surf) {
      g[n] = j.row(1).transpose();
      c[n] = -jdqd[1];
      kind[n++] = 2;
    }
    const Vec2 a0 = minv * b;
    double lambda[2] = {0, 0};
    if (n == 2) {
      const Vec2 mg0 = minv * g[0], mg1 = minv * g[1];
      const double a00 = g[0].dot(mg0), a01 = g[0].dot(mg1), a11 = g[1].dot(mg1);
      const double det = a00 * a11 - a01 * a01;
      if (std::abs(det) > 1e-10 * (a00 * a11)) {
        const double r0 = c[0] - g[0].dot(a0), r1 = c[1] - g[1].dot(a0);
        lambda[0] = (a11 * r0 - a01 * r1) / det;
        lambda[1] = (a00 * r1 - a01 * r0) / det;
      } else {
        n = 1;  // degenerate: the surface row adds nothing the stuck joint does not already fix
      }
    }
    if (n == 1) {
      const Vec2 mg = minv * g[0];
      lambda[0] = (c[0] - g[0].dot(a0)) / g[0].dot(mg);
    }
    Vec2 qdd = a0;
    for (int k = 0; k < n; ++k) {
      qdd += lambda[k] * (minv * g[k]);
      if (kind[k] < 2)
        e->tau_f[kind[k]] = -lambda[k];
      else
        e->t_n = lambda[k];
    }
    if (st0) qdd[0] = 0.0;
    if (st1) qdd[1] = 0.0;
    e->qdd = qdd;
  }
  e->ydd = 0;
  if (loaded) {
    e->f_eq = equivalent_tangential_force(at, tau - e->tau_f);  // eq 6.10
    e->ydd = j.row(1).dot(e->qdd) + jdqd[1];
  } else {
    e->f_eq = 0;
  }
}

// Kreyszig's 4th-order Runge-Kutta-Nyström step for q̈ = f(t, q, q̇); z rides along as a
// velocity-like component (its "position" is never needed).
State rkn_step(const PlantModel& m, const Modes& md, const TorqueHold& hold, const State& s, double t, double h) {
  Eval e;
  const double h2 = 0.5 * h;
  State st;
  evaluate(m, md, hold.at(t), s, &e);
  const Vec2 k1 = h2 * e.qdd, l1 = h2 * e.zd;
  const Vec2 kq = h2 * (s.qd + 0.5 * k1);
  st.q = s.q + kq;
  st.qd = s.qd + k1;
  st.z = s.z + l1;
  evaluate(m, md, hold.at(t + h2), st, &e);
  const Vec2 k2 = h2 * e.qdd, l2 = h2 * e.zd;
  st.qd = s.qd + k2;
  st.z = s.z + l2;
  evaluate(m, md, hold.at(t + h2), st, &e);
  const Vec2 k3 = h2 * e.qdd, l3 = h2 * e.zd;
  st.q = s.q + h * (s.qd + k3);
  st.qd = s.qd + 2.0 * k3;
  st.z = s.z + 2.0 * l3;
  evaluate(m, md, hold.at(t + h), st, &e);
  const Vec2 k4 = h2 * e.qdd, l4 = h2 * e.zd;
  State out;
  out.q = s.q + h * (s.qd + (k1 + k2 + k3) / 3.0);
  out.qd = s.qd + (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 3.0;
  out.z = s.z + (l1 + 2.0 * l2 + 2.0 * l3 + l4) / 3.0;
  return out;
}

// Stuck items whose sticking torque/force has left its static limit (0..1 joints, 2 tip), and how far.
bool joint_violates(const PlantModel& m, int i, const Eval& e) {
  const double t = std::abs(e.tau_f[i]);
  return t >= m.friction.static_nm[i] && t > 0;
}
bool surface_violates(const PlantModel& m, const Eval& e) {
  // eq 6.9-6.10 on F_eq, and the constraint force that actually holds the tip must be in the cone.
  const double f = std::max(std::abs(e.f_eq), std::abs(e.t_n));
  return e.p_n > 0 && f >= m.contact.mu_static * e.p_n && f > 0;
}

struct Locks {
  bool item[3] = {false, false, false};  // stuck despite a violation (no consistent sliding direction)
};

// Re-selects the friction and contact modes at the current state (Karnopp band, eq 6.2-6.4, 6.9);
// removes the velocity of what sticks. Returns the evaluation under the selected modes.
void select_modes(const PlantModel& m, PlantData* d, const Vec2& tau, Locks* locks, Eval* e) {
  State& s = d->x;
  Modes& md = d->modes;
  const Modes before = md;
  const ArmParams& p = m.arm;
  ArmTerms<double> at;
  arm_geometry(p, s.q[0], s.q[1], &at);
  const Mat2 j = jacobian(at);
  const Vec2 tip = tip_position(at), v = j * s.qd;
  const double pen = penetration(m.contact, tip);
  const bool contact = m.contact_enabled && pen > 0;
  if (contact && !d->in_contact) md.restitution = restitution_at(m.contact, std::max(0.0, v[0]));
  d->in_contact = contact;

  const bool cl = coulomb_like(m.friction);
  for (int i = 0; i < 2; ++i) {
    if (!cl) {
      md.joint[i] = SlipMode::kSmooth;
    } else if (std::abs(s.qd[i]) >= m.friction.stick_band_rad_s) {
      md.joint[i] = SlipMode::kSliding;
      md.joint_dir[i] = sgn(s.qd[i]);
    } else {
      md.joint[i] = SlipMode::kStuck;  // candidate; released below if its torque exceeds τs
    }
  }
  const double pn = contact ? normal_load(m.contact, pen, v[0], md.restitution) : 0.0;
  if (!(pn > 0) || !surface_frictional(m)) {
    md.surface = SlipMode::kSmooth;
  } else if (std::abs(v[1]) >= m.contact.surface_stick_band_m_s) {
    md.surface = SlipMode::kSliding;
    md.surface_dir = sgn(v[1]);
  } else {
    md.surface = SlipMode::kStuck;
  }

  // Items inside their stick band choose among stuck / sliding + / sliding - (a small
  // complementarity problem solved by enumeration, most stuck items first): a stuck item must be
  // within its static limit, a sliding one must accelerate the way it slides.
  int cand[3];
  int nc = 0;
  for (int i = 0; i < 2; ++i)
    if (md.joint[i] == SlipMode::kStuck) cand[nc++] = i;
  if (md.surface == SlipMode::kStuck) cand[nc++] = 2;
  bool solved = nc == 0;
  if (solved) evaluate(m, md, tau, s, e);
  int total = 1;
  for (int k = 0; k < nc; ++k) total *= 3;
  for (int want_stuck = nc; want_stuck >= 0 && !solved; --want_stuck) {
    for (int code = 0; code < total && !solved; ++code) {
      int digit[3] = {0, 0, 0}, c = code, n_stuck = 0;
      for (int k = 0; k < nc; ++k) {
        digit[k] = c % 3;
        c /= 3;
        n_stuck += digit[k] == 0;
      }
      if (n_stuck != want_stuck) continue;
      for (int k = 0; k < nc; ++k) {
        const SlipMode mode = digit[k] == 0 ? SlipMode::kStuck : SlipMode::kSliding;
        const double dir = digit[k] == 1 ? 1.0 : -1.0;
        if (cand[k] < 2) {
          md.joint[cand[k]] = mode;
          md.joint_dir[cand[k]] = dir;
        } else {
          md.surface = mode;
          md.surface_dir = dir;
        }
      }
      evaluate(m, md, tau, s, e);
      bool ok = true;
      for (int k = 0; k < nc && ok; ++k) {
        const int it = cand[k];
        const double dir = digit[k] == 1 ? 1.0 : -1.0;
        if (digit[k] == 0)
          ok = it < 2 ? !joint_violates(m, it, *e) : !surface_violates(m, *e);
        else
          ok = dir * (it < 2 ? e->qdd[it] : e->ydd) > 0;
      }
      solved = ok;
    }
  }
  if (!solved) {
    // No consistent combination (degenerate geometry): release the worst violation at a time.
    for (int k = 0; k < nc; ++k) {
      if (cand[k] < 2)
        md.joint[cand[k]] = SlipMode::kStuck;
      else
        md.surface = SlipMode::kStuck;
    }
    for (int iter = 0; iter < 4; ++iter) {
      evaluate(m, md, tau, s, e);
      int worst = -1;
      double worst_ratio = 0;
      for (int i = 0; i < 2; ++i)
        if (md.joint[i] == SlipMode::kStuck && !locks->item[i] && joint_violates(m, i, *e)) {
          const double r = std::abs(e->tau_f[i]) / std::max(m.friction.static_nm[i], 1e-300);
          if (worst < 0 || r > worst_ratio) worst = i, worst_ratio = r;
        }
      if (md.surface == SlipMode::kStuck && !locks->item[2] && surface_violates(m, *e)) {
        const double r = std::max(std::abs(e->f_eq), std::abs(e->t_n)) / std::max(m.contact.mu_static * e->p_n, 1e-300);
        if (worst < 0 || r > worst_ratio) worst = 2, worst_ratio = r;
      }
      if (worst < 0) break;
      if (worst < 2) {
        md.joint[worst] = SlipMode::kSliding;
        double dir = sgn(e->tau_f[worst]);  // the joint moves the way its sticking torque resisted
        for (int tries = 0; tries < 2; ++tries) {
          md.joint_dir[worst] = dir;
          evaluate(m, md, tau, s, e);
          if (dir * e->qdd[worst] >= 0) break;
          dir = -dir;
          if (tries == 1) {
            md.joint[worst] = SlipMode::kStuck;
            locks->item[worst] = true;
          }
        }
      } else {
        md.surface = SlipMode::kSliding;
        double dir = std::abs(e->f_eq) >= std::abs(e->t_n) ? sgn(e->f_eq) : -sgn(e->t_n);
        for (int tries = 0; tries < 2; ++tries) {
          md.surface_dir = dir;
          evaluate(m, md, tau, s, e);
          if (dir * e->ydd >= 0) break;
          dir = -dir;
          if (tries == 1) {
            md.surface = SlipMode::kStuck;
            locks->item[2] = true;
          }
        }
      }
    }

  }

  // Stick: remove the velocity along the stuck directions with the impulse friction applies
  // (q̇ ← q̇ - M⁻¹Gᵀ(GM⁻¹Gᵀ)⁻¹Gq̇), then make stuck joint speeds exactly zero.
  const bool st0 = md.joint[0] == SlipMode::kStuck, st1 = md.joint[1] == SlipMode::kStuck;
  const bool surf = md.surface == SlipMode::kStuck && !(st0 && st1);
  bool changed = false;
  if (st0 && st1) {
    changed = s.qd[0] != 0.0 || s.qd[1] != 0.0;
    s.qd.setZero();
  } else if (st0 || st1 || surf) {
    const Mat2 minv = mass_matrix(p, s.q).inverse();
    Vec2 g[2];
    int n = 0;
    if (st0) g[n++] = Vec2::Unit(0);
    if (st1) g[n++] = Vec2::Unit(1);
    if (surf) g[n++] = j.row(1).transpose();
    if (n == 1) {
      const double gv = g[0].dot(s.qd);
      if (gv != 0.0) {
        s.qd -= (minv * g[0]) * (gv / g[0].dot(minv * g[0]));
        changed = true;
      }
    } else {
      s.qd.setZero();  // two independent rows in two dimensions: nothing moves
      changed = true;
    }
    if (st0) s.qd[0] = 0.0;
    if (st1) s.qd[1] = 0.0;
  }
  if (changed) evaluate(m, md, tau, s, e);
  for (int i = 0; i < 2; ++i)
    if (md.joint[i] != before.joint[i]) ++d->mode_switches;
  if (md.surface != before.surface && md.surface != SlipMode::kSmooth && before.surface != SlipMode::kSmooth)
    ++d->mode_switches;
}

// Whether the trial step from the modes' state to `s1` crossed an event.
bool event_at(const PlantModel& m, const PlantData& d, const Locks& locks, const TorqueHold& hold, double t1,
              const State& s1) {
  const Modes& md = d.modes;
  if (m.contact_enabled && m.locate_events) {
    const double pen = penetration(m.contact, forward_kinematics(m.arm, s1.q));
    if ((pen > 0) != d.in_contact) return true;
  }
  bool need_eval = md.surface != SlipMode::kSmooth;
  for (int i = 0; i < 2; ++i) {
    // a reversal: a sliding joint that moved its way at the start now moves against it
    if (md.joint[i] == SlipMode::kSliding && md.joint_dir[i] * s1.qd[i] < 0 && md.joint_dir[i] * d.x.qd[i] >= 0)
      return true;
    if (md.joint[i] == SlipMode::kStuck && !locks.item[i]) need_eval = true;
  }
  if (!need_eval) return false;
  Eval e;
  evaluate(m, md, hold.at(t1), s1, &e);
  for (int i = 0; i < 2; ++i)
    if (md.joint[i] == SlipMode::kStuck && !locks.item[i] && joint_violates(m, i, e)) return true;
  if (md.surface == SlipMode::kSliding && md.surface_dir * e.tip_vel[1] < 0 &&
      md.surface_dir * (jacobian(m.arm, d.x.q).row(1).dot(d.x.qd)) >= 0)
    return true;
  if (md.surface == SlipMode::kStuck && !locks.item[2] && surface_violates(m, e)) return true;
  return false;
}

// Largest stable step for the LuGre bristle dynamics at the current state.
double lugre_max_step(const PlantModel& m, const PlantData& d) {
  const Mat2 minv = mass_matrix(m.arm, d.x.q).inverse();
  double r = 0;
  for (int i = 0; i < 2; ++i) {
    const JointFrictionParams& f = m.friction;
    const double gmin = std::max(std::min(f.kinetic_nm[i], f.static_nm[i]), 1e-12);
    r = std::max(r, f.lugre_sigma0_nm_rad * std::abs(d.x.qd[i]) / gmin + f.lugre_sigma1_nm_s_rad * minv(i, i) +
                        std::sqrt(f.lugre_sigma0_nm_rad * minv(i, i)));
  }
  return r > 0 ? 1.0 / r : std::numeric_limits<double>::infinity();
}

// One plant step [t0, t0 + H] with event location and contact sub-steps; leaves the modes
// selected at the end and `e` evaluated there.
void plant_step(const PlantModel& m, PlantData* d, const TorqueHold& hold, double t0, double big_h, Eval* e) {
  double rem = big_h, t = t0;
  int events = 0;
  Locks locks;
  const double h_sub = big_h / m.contact_substeps;
  while (rem > 1e-12 * big_h) {
    select_modes(m, d, hold.at(t), &locks, e);
    double h = rem;
    if (d->in_contact) h = rem / std::ceil(rem / h_sub - 1e-9);
    if (m.friction.model == config::LUGRE) {
      const double hmax = std::max(lugre_max_step(m, *d), big_h / kMaxLugreSubsteps);
      if (h > hmax) h = rem / std::ceil(rem / hmax);
    }
    const State trial = rkn_step(m, d->modes, hold, d->x, t, h);
    if (event_at(m, *d, locks, hold, t + h, trial)) {
      if (events < kMaxEventsPerStep) {
        double lo = 0, hi = 1;
        State best = trial;
        for (int k = 0; k < kBisections; ++k) {
          const double mid = 0.5 * (lo + hi);
          const State s = rkn_step(m, d->modes, hold, d->x, t, mid * h);
          if (event_at(m, *d, locks, hold, t + mid * h, s)) {
            hi = mid;
            best = s;
          } else {
            lo = mid;
          }
        }
        d->x = best;
        t += hi * h;
        rem -= hi * h;
        ++events;
        ++d->events;
        continue;
      }
      if (events == kMaxEventsPerStep) {
        ++d->event_overflows;
        ++events;
      }
    }
    d->x = trial;
    t += h;
    rem -= h;
  }
  select_modes(m, d, hold.at(t0 + big_h), &locks, e);
}

// Force platform (§6.2.4), analog filter, 400 Hz sampling, 12-bit ADC; one plant step.
void force_sensor_step(const PlantModel& m, PlantData* d, const Vec2& f_wall) {
  Vec2 f = f_wall;
  if (m.platform_modes && m.n_modes > 0) {
    for (int a = 0; a < 2; ++a) {
      double sum = 0;
      for (int k = 0; k < m.n_modes; ++k) {
        m.modes[k].step(d->mode_state[a][k], f_wall[a]);
        sum += d->mode_state[a][k][0];
      }
      f[a] = sum / m.n_modes;  // equal modal participation, unit static gain
    }
  }
  if (!m.force_sensor_enabled) {
    d->held_n = f;
    d->fresh = true;
    return;
  }
  for (int a = 0; a < 2; ++a) d->analog_n[a] = m.force_filter.step(d->analog_n[a], f[a] + m.force_offset_n[a]);
  const double t = static_cast<double>(d->step_count) * m.step_s;
  if (t >= static_cast<double>(d->sample_index) * m.sample_period_s - 1e-9 * m.step_s) {
    for (int a = 0; a < 2; ++a) {
      const double noise = m.force_noise_n > 0 ? m.force_noise_n * d->normal(d->rng) : 0.0;
      d->held_n[a] = m.force_adc.apply(d->analog_n[a] + noise);
    }
    ++d->sample_index;
    d->fresh = true;
  }
}

void fill_outputs(const PlantModel& m, PlantData* d, const Eval& e) {
  PlantOutputs& o = d->out;
  o.t_s = static_cast<double>(d->step_count) * m.step_s;
  o.q_rad = d->x.q;
  o.qd_rad_s = d->x.qd;
  o.tip_m = e.tip;
  o.tip_vel_m_s = e.tip_vel;
  o.contact_force_n = {e.p_n, -e.t_n};
  o.penetration_m = e.d_m;
  o.tau_applied_nm = d->tau_amp_nm;
  o.force_meas_n = d->held_n;
  o.force_fresh = d->fresh;
  o.q_meas_rad = m.encoders_enabled ? d->q_meas_prev : d->x.q;
  o.qd_meas_rad_s = m.encoders_enabled ? d->qd_meas : d->x.qd;
  const bool cl = coulomb_like(m.friction);
  for (int i = 0; i < 2; ++i) o.joint_stuck[i] = cl && d->modes.joint[i] == SlipMode::kStuck;
  o.surface_stuck = d->modes.surface == SlipMode::kStuck;
  o.clamped_commands = d->clamped_commands;
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

PlantModel make_plant_model(const config::PlantConfig& cfg) {
  try {
    validate(cfg, nullptr);
  } catch (const ConfigError& e) {
    throw std::invalid_argument(std::string("plant configuration: ") + e.what());
  }
  auto fail = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("plant configuration: field '" + field + "' " + why);
  };
  PlantModel m;
  m.config = cfg;
  m.arm = arm_params(cfg.arm());
  m.contact = contact_params(cfg.environment());
  m.contact_enabled = !cfg.contact_off();
  if (m.contact_enabled && !(m.contact.stiffness_n_m > 0)) fail("environment.stiffness_n_m", "must be > 0");
  if (m.contact.mu_static < m.contact.mu_kinetic)
    fail("environment.mu_static", "must be >= environment.mu_kinetic (got " + num(m.contact.mu_static) + ")");
  if (m.contact.law == config::SPEED_RESTITUTION &&
      !(m.contact.restitution_half_speed_m_s > m.contact.restitution_critical_speed_m_s))
    fail("environment.restitution_speed_m_s", "must exceed restitution_critical_speed_m_s for SPEED_RESTITUTION");
  if (m.contact.law == config::SMOOTH && !(m.contact.smooth_width_m > 0))
    fail("environment.smooth_width_m", "must be > 0 for the SMOOTH law");

  m.friction = joint_friction_params(cfg.friction());
  if (m.friction.model == config::LUGRE && !(m.friction.lugre_sigma0_nm_rad > 0))
    fail("friction.lugre_sigma0_nm_rad", "must be > 0 for the LUGRE model");

  m.step_s = cfg.integrator().step_s();
  m.control_period_s = cfg.runtime().control_period_s();
  m.steps_per_period = static_cast<int>(std::lround(m.control_period_s / m.step_s));
  m.contact_substeps = static_cast<int>(cfg.integrator().contact_substeps());
  m.locate_events = cfg.integrator().locate_onset();

  const auto& a = cfg.actuators();
  m.actuators_enabled = a.enabled();
  m.amplifier_omega_rad_s = 2.0 * std::numbers::pi * a.bandwidth_hz();
  for (int i = 0; i < 2; ++i) m.amp_quant[i] = symmetric_quantizer(a.limit_nm(i), a.resolution_bits());

  const auto& en = cfg.encoders();
  m.encoders_enabled = en.enabled();
  m.counts_per_rev = {en.counts_per_rev(0), en.counts_per_rev(1)};
  m.velocity_filter = low_pass1(en.velocity_filter_hz(), m.control_period_s);

  const auto& fs = cfg.force_sensor();
  m.force_sensor_enabled = fs.enabled();
  m.force_offset_n = {fs.offset_n(0), fs.offset_n(1)};
  m.force_noise_n = fs.noise_n();
  m.force_filter = low_pass1(fs.filter_hz(), m.step_s);
  m.sample_period_s = 1.0 / fs.sample_hz();
  m.force_adc = adc_quantizer(fs.range_n(), fs.resolution_bits());
  m.platform_modes = fs.platform_modes();
  if (fs.mode_hz_size() > 4) fail("force_sensor.mode_hz", "takes at most 4 modes (got " + std::to_string(fs.mode_hz_size()) + ")");
  m.n_modes = fs.mode_hz_size();
  for (int k = 0; k < m.n_modes; ++k) {
    if (fs.mode_hz(k) >= 0.5 / m.step_s) fail("force_sensor.mode_hz", "must be below the plant's Nyquist rate");
    m.modes[k] = mode2(fs.mode_hz(k), fs.mode_damping(), m.step_s);
  }

  if (cfg.q0_rad_size() == 2) {
    m.q0_rad = {cfg.q0_rad(0), cfg.q0_rad(1)};
  } else {
    const Vec2 tip{cfg.start_tip_m(0), cfg.start_tip_m(1)};
    if (!inverse_kinematics(m.arm, tip, &m.q0_rad))
      fail("start_tip_m", "(" + num(tip[0]) + ", " + num(tip[1]) + ") m is out of the arm's reach");
  }
  m.seed = cfg.seed();
  return m;
}

config::PlantConfig ideal_config(config::PlantConfig cfg) {
  auto* f = cfg.mutable_friction();
  f->set_model(config::NONE);
  for (int i = 0; i < f->viscous_nm_s_rad_size(); ++i) f->set_viscous_nm_s_rad(i, 0.0);
  cfg.set_contact_off(true);
  cfg.mutable_actuators()->set_enabled(false);
  cfg.mutable_encoders()->set_enabled(false);
  cfg.mutable_force_sensor()->set_enabled(false);
  cfg.mutable_force_sensor()->set_platform_modes(false);
  return cfg;
}

void reset(const PlantModel& m, PlantData* d) { reset_to(m, d, m.q0_rad, Vec2::Zero()); }

void reset_to(const PlantModel& m, PlantData* d, const Vec2& q, const Vec2& qd) {
  d->step_count = 0;
  d->x = State{q, qd, Vec2::Zero()};
  d->modes = Modes{};
  d->modes.restitution = m.contact.restitution;
  d->in_contact = false;
  d->tau_target_nm.setZero();
  d->tau_amp_nm.setZero();
  d->period_t0_s = 0;
  d->clamped_commands = 0;
  d->events = d->event_overflows = d->mode_switches = 0;
  d->rng.seed(m.seed);
  d->normal.reset();

  Locks locks;
  Eval e;
  select_modes(m, d, Vec2::Zero(), &locks, &e);
  d->mode_switches = 0;
  const Vec2 f_wall{e.p_n, -e.t_n};
  // Filters start settled on the initial contact force (no start-up transient).
  for (int a = 0; a < 2; ++a)
    for (int k = 0; k < 4; ++k) {
      d->mode_state[a][k][0] = f_wall[a];
      d->mode_state[a][k][1] = 0.0;
    }
  d->analog_n = f_wall + m.force_offset_n;
  d->sample_index = 0;
  d->fresh = false;
  if (m.force_sensor_enabled) {
    force_sensor_step(m, d, f_wall);  // the sample at t = 0 (the filters are already settled)
    d->analog_n = f_wall + m.force_offset_n;
  } else {
    d->held_n = f_wall;
    d->fresh = true;
  }
  if (m.encoders_enabled) {
    for (int i = 0; i < 2; ++i) d->q_meas_prev[i] = quantize_angle(q[i], m.counts_per_rev[i]);
    d->qd_meas = d->x.qd;
  }
  fill_outputs(m, d, e);
}

void step_control_period(const PlantModel& m, PlantData* d, const Vec2& tau_cmd) {
  bool clamped = false;
  Vec2 target;
  for (int i = 0; i < 2; ++i) {
    if (m.actuators_enabled) {
      target[i] = m.amp_quant[i].apply(tau_cmd[i], &clamped);
    } else if (std::isfinite(tau_cmd[i])) {
      target[i] = tau_cmd[i];
    } else {
      target[i] = 0.0;
      clamped = true;
    }
  }
  if (clamped) ++d->clamped_commands;
  d->tau_target_nm = target;
  TorqueHold hold;
  hold.target = target;
  hold.start = m.actuators_enabled ? d->tau_amp_nm : target;
  hold.omega = m.actuators_enabled ? m.amplifier_omega_rad_s : 0.0;
  hold.t0 = static_cast<double>(d->step_count) * m.step_s;
  d->period_t0_s = hold.t0;
  d->fresh = false;
  Eval e;
  for (int k = 0; k < m.steps_per_period; ++k) {
    const double t0 = static_cast<double>(d->step_count) * m.step_s;
    plant_step(m, d, hold, t0, m.step_s, &e);
    ++d->step_count;
    force_sensor_step(m, d, Vec2{e.p_n, -e.t_n});
  }
  d->tau_amp_nm = hold.at(static_cast<double>(d->step_count) * m.step_s);
  if (m.encoders_enabled) {
    for (int i = 0; i < 2; ++i) {
      const double qm = quantize_angle(d->x.q[i], m.counts_per_rev[i]);
      const double raw = (qm - d->q_meas_prev[i]) / m.control_period_s;
      d->qd_meas[i] = m.velocity_filter.step(d->qd_meas[i], raw);
      d->q_meas_prev[i] = qm;
    }
  }
  fill_outputs(m, d, e);
}

const PlantOutputs& outputs(const PlantData& d) { return d.out; }

SlidingRhs sliding_rhs(const PlantModel& m, const Vec2& q, const Vec2& qd, const Vec2& tau, double restitution) {
  Modes md;
  md.restitution = restitution;
  for (int i = 0; i < 2; ++i) {
    md.joint[i] = coulomb_like(m.friction) ? SlipMode::kSliding : SlipMode::kSmooth;
    md.joint_dir[i] = sgn(qd[i]);
  }
  md.surface = surface_frictional(m) ? SlipMode::kSliding : SlipMode::kSmooth;
  md.surface_dir = sgn(jacobian(m.arm, q).row(1).dot(qd));
  State s;
  s.q = q;
  s.qd = qd;
  Eval e;
  evaluate(m, md, tau, s, &e);
  SlidingRhs r;
  r.qdd_rad_s2 = e.qdd;
  r.tip_m = e.tip;
  r.tip_vel_m_s = e.tip_vel;
  r.normal_n = e.p_n;
  r.tangential_n = e.t_n;
  r.friction_nm = e.tau_f;
  return r;
}

double mechanical_energy(const PlantModel& m, const PlantData& d) {
  double e = kinetic_energy(m.arm, d.x.q, d.x.qd);
  if (m.contact_enabled) {
    const double pen = penetration(m.contact, forward_kinematics(m.arm, d.x.q));
    if (pen > 0) e += 0.5 * m.contact.stiffness_n_m * pen * pen;
  }
  if (m.friction.model == config::LUGRE) e += 0.5 * m.friction.lugre_sigma0_nm_rad * d.x.z.squaredNorm();
  return e;
}

}  // namespace foresight::plant
