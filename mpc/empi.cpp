#include "empi.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "brent.h"
#include "stiffness.h"

namespace foresight::mpc {

namespace {

// Interval of s for which box_lo ≤ τ0 + b·s ≤ box_hi holds componentwise (empty: lo > hi on return).
void torque_interval(const Vec2& tau0, const Vec2& b, const Vec2& box_lo, const Vec2& box_hi, double* lo, double* hi) {
  *lo = -1e9;
  *hi = 1e9;
  for (int i = 0; i < 2; ++i) {
    if (std::abs(b[i]) < 1e-12) continue;
    double s1 = (box_lo[i] - tau0[i]) / b[i];
    double s2 = (box_hi[i] - tau0[i]) / b[i];
    if (s1 > s2) std::swap(s1, s2);
    *lo = std::max(*lo, s1);
    *hi = std::min(*hi, s2);
  }
}

// Minimizes ½ΔᵀHΔ + gᵀΔ over the box lo ≤ Δ ≤ hi (2-D, H positive definite): the unconstrained
// minimizer if it is inside, else the best of the four edges (each a clamped 1-D minimum).
Vec2 box_qp(const Mat2& h, const Vec2& g, const Vec2& lo, const Vec2& hi) {
  auto model = [&](const Vec2& d) { return 0.5 * d.dot(h * d) + g.dot(d); };
  const double det = h(0, 0) * h(1, 1) - h(0, 1) * h(1, 0);
  if (det > 1e-300) {
    const Vec2 d(-(h(1, 1) * g[0] - h(0, 1) * g[1]) / det, -(-h(1, 0) * g[0] + h(0, 0) * g[1]) / det);
    if ((d.array() >= lo.array()).all() && (d.array() <= hi.array()).all()) return d;
  }
  Vec2 best = lo.cwiseMax(Vec2::Zero()).cwiseMin(hi);
  double best_m = model(best);
  for (int i = 0; i < 2; ++i) {
    const int j = 1 - i;
    for (double bound : {lo[i], hi[i]}) {
      Vec2 d;
      d[i] = bound;
      d[j] = h(j, j) > 0 ? -(g[j] + h(j, i) * bound) / h(j, j) : 0.0;
      d[j] = std::clamp(d[j], lo[j], hi[j]);
      const double m = model(d);
      if (m < best_m) {
        best_m = m;
        best = d;
      }
    }
  }
  return best;
}


}  // namespace

WallEstimatorParams wall_estimator_params(const config::ControllerConfig& c, const WallModel& w) {
  WallEstimatorParams p;
  p.prior_stiffness_n_m = w.stiffness_n_m;
  p.radius_m = w.radius_m;
  p.delay_s = c.empi().stiffness_delay_s();
  p.period_s = c.runtime().control_period_s();
  p.forgetting = c.empi().stiffness_forgetting();
  p.wall_sigma_m = c.empi().wall_sigma_m();
  p.stiffness_sigma = c.empi().stiffness_sigma();
  p.steady_floor_m = std::max(0.0, c.empi().stiffness_gate_floor_m());
  return p;
}

void check_inputs(const config::ControllerConfig& c, bool has_filtered_force) {
  if (c.kind() != "empi" || has_filtered_force) return;
  throw std::invalid_argument(
      "controller 'empi' needs the filtered force (use_filtered_force: true, the force estimator "
      "running: `foresight run --estimators`): it estimates the wall, the contact stiffness and the "
      "extent of contact from the measured force, and the raw sensor's bias (2 N) reads as a "
      "contact where there is none");
}

RefSample capped_reference(const WallModel& w, RefSample r, double preload_n, double force_bias_n) {
  // A position reference past the wall is unreachable without the force it implies. One that runs
  // into the wall with no force asked for means "touch it": ask for a light preload so that the
  // contact is made, and kept, where the reference meets the wall.
  const double touch = w.x_wall_m - w.radius_m;
  if (r.pos_m[0] > touch) r.force_n = std::max(r.force_n, preload_n);
  if (r.force_n > 0) r.force_n = std::max(0.0, r.force_n + force_bias_n);
  const double cap = touch + std::max(0.0, r.force_n) / w.stiffness_n_m;
  if (r.pos_m[0] > cap) {
    r.pos_m[0] = cap;
    r.vel_m_s[0] = std::min(0.0, r.vel_m_s[0]);
  }
  return r;
}

EmpiParams empi_params(const config::ControllerConfig& c, EmpiMode mode) {
  const auto& e = c.empi();
  const bool improved = mode == EmpiMode::kImproved;  // the settings only `empi` has are off otherwise
  EmpiParams p;
  p.mode = mode;
  p.arm = model_params(c);
  p.tk_nm[0] = c.model().theta(3);
  p.tk_nm[1] = c.model().theta(4);
  p.limit_nm = Vec2(c.torque_limit_nm(0), c.torque_limit_nm(1));
  p.wall = wall_model(c.model_environment());
  p.q2 = Vec2(e.q2(0), e.q2(1));
  p.gamma_x = e.gamma_x();
  p.gamma_v = e.gamma_v();
  p.gamma_f = e.gamma_f();
  p.max_iterations = e.max_iterations();
  p.tolerance = e.tolerance();
  p.period_s = c.runtime().control_period_s();
  p.friction_band_rad_s = e.friction_band_rad_s();
  p.predicted_band_rad_s = e.predicted_band_rad_s();
  p.static_ratio = e.static_friction_ratio();
  p.joint_friction = improved && e.joint_friction();
  p.disturbance_gain = improved ? e.disturbance_gain() : 0.0;
  p.preload_n = improved ? e.contact_preload_n() : 0.0;
  p.preload_depth_m = improved ? e.contact_preload_depth_m() : 0.0;
  p.force_ki = improved ? e.force_ki() : 0.0;
  p.gap_cost_n = improved ? e.gap_cost_n() : 0.0;
  p.wall_reset_sigma_m = e.wall_reset_sigma_m();
  p.seek_speed_m_s = improved ? std::max(0.0, e.seek_speed_m_s()) : 0.0;
  p.seek_margin_m = std::max(0.0, e.seek_margin_m());
  p.seek_ramp_m = e.seek_ramp_m();
  p.approach_speed_m_s = improved ? std::max(0.0, e.approach_speed_m_s()) : 0.0;
  p.approach_margin_m = std::max(0.0, e.approach_margin_m());
  p.approach_decel_m_s2 = e.approach_decel_m_s2();
  if (improved && e.dither_nm_size() == 2) p.dither_nm = Vec2(e.dither_nm(0), e.dither_nm(1)).cwiseAbs();
  p.dither_band_rad_s = std::max(0.0, e.dither_band_rad_s());
  p.torque_step_nm = e.torque_step_nm();
  p.contact_force_n = e.contact_force_n();
  p.release_decay = std::exp(-p.period_s / e.contact_release_s());
  // force_rise_s ≤ 0: no prefilter.
  const double rise = improved ? e.force_rise_s() : -1;
  p.rise_w = rise > 0 ? 1.0 / rise : 0.0;
  p.lag_steps = std::clamp(static_cast<int>(std::lround(e.force_lag_s() / p.period_s)), 0, kEmpiLagRing - 1);
  p.wall_estimator = wall_estimator_params(c, p.wall);
  p.step_s = e.step_s();
  p.steps = std::clamp(static_cast<int>(std::lround(e.horizon_s() / p.step_s)), 1, kMaxHorizonSteps);
  for (int i = 0; i < 5; ++i) p.q1[static_cast<size_t>(i)] = e.q1(i);
  p.stick_band_rad_s = e.stick_band_rad_s();
  p.surface_band_m_s = e.surface_band_m_s();
  p.reevaluate = mode == EmpiMode::kPredictiveImpedance;
  p.period_steps = std::clamp(static_cast<int>(std::lround(p.period_s / p.step_s)), 1, p.steps);
  return p;
}

EmpiController::EmpiController(const config::ControllerConfig& c, Mode mode)
    : p_(empi_params(c, mode)), arm_(p_.arm), tk_nm_{p_.tk_nm[0], p_.tk_nm[1]}, s_(p_.wall_estimator) {
  reset();
}

const char* EmpiController::name() const {
  switch (p_.mode) {
    case Mode::kThesis: return "empi-thesis";
    case Mode::kPredictiveImpedance: return "pi";
    default: return "empi";
  }
}

void EmpiController::reset() {
  PredictorProblem& pr = s_.prob;
  pr.steps = p_.steps;
  pr.step_s = p_.step_s;
  pr.q1 = p_.q1;
  pr.joint_friction = p_.joint_friction;
  pr.stick_band_rad_s = p_.stick_band_rad_s;
  pr.surface_band_m_s = p_.surface_band_m_s;
  pr.reevaluate = p_.reevaluate;
  pr.arm = arm_;
  pr.wall = p_.wall;
  s_.wall_est.reset(p_.wall.x_wall_m);
  pr.dist_m_s2.setZero();
  s_.force_bias_n = 0.0;
  s_.chi = 0.0;
  s_.fd_filt_n = 0.0;
  s_.fd_rate_n_s = 0.0;
  s_.fd_hist.fill(0.0);
  s_.fd_head = 0;
  s_.p_prev = Vec2(1.0, 0.0);
  s_.c_prev.setZero();
  s_.v_pred.setZero();
  s_.have_pred = false;
  s_.clamped = 0;
  s_.wall_found_m = p_.wall.x_wall_m;
  s_.gov_x_m = std::numeric_limits<double>::quiet_NaN();
  s_.dither_sign = 1.0;
  s_.tau_prev.setZero();
  s_.have_tau_prev = false;
}

double EmpiController::approach_bound(double x_m, double touch_m) const {
  const double gap = std::max(0.0, touch_m - p_.approach_margin_m - x_m);
  return std::sqrt(p_.approach_speed_m_s * p_.approach_speed_m_s + 2.0 * p_.approach_decel_m_s2 * gap);
}

void EmpiController::set_parameters(const double theta[5]) {
  arm_.theta1_kgm2 = theta[0];
  arm_.theta2_kgm2 = theta[1];
  arm_.theta3_kgm2 = theta[2];
  tk_nm_[0] = theta[3];
  tk_nm_[1] = theta[4];
  s_.prob.arm = arm_;
}

double EmpiController::q2_cost(const Vec2& tau) const {
  // eq 5.38: the mean-level torque counted over the h_p steps of the horizon.
  return s_.prob.steps * (p_.q2[0] * tau[0] * tau[0] + p_.q2[1] * tau[1] * tau[1]);
}

void EmpiController::prefilter_step(double fd, double dt, double* f, double* rate) const {
  // Critically damped second order, f̈ = ω²(f_d − f) − 2ω ḟ (semi-implicit Euler, stable for
  // ω dt < 1): a step of the request becomes an S-curve with no overshoot and no jerk at its start,
  // within 0.2 % of the level after 9/ω.
  if (fd <= 0.0) {
    // A request that ends is a release, not a force to ramp down to: the reference leaves the wall
    // with it, and a force asked to fade over the prefilter's 0.2 s held the tip there.
    *f = 0.0;
    *rate = 0.0;
    return;
  }
  const double w = p_.rise_w;
  *rate += dt * (w * w * (fd - *f) - 2.0 * w * *rate);
  *f += dt * *rate;
}

void EmpiController::fill_reference(const ControllerInput& in, double seek_speed_m_s, double touch_m) {
  const WallModel& w = s_.prob.wall;
  double fbar = s_.fd_filt_n, fbar_rate = s_.fd_rate_n_s;  // the prefilter run on along the horizon
  double xg = s_.gov_x_m;                                // the governor run on along the horizon
  for (int k = 1; k <= s_.prob.steps; ++k) {
    RefSample r = reference_at(in, k * s_.prob.step_s);
    if (p_.approach_speed_m_s > 0 && std::isfinite(xg)) {
      const double vb = approach_bound(xg, touch_m);
      xg = std::min(r.pos_m[0], xg + vb * s_.prob.step_s);
      if (xg < r.pos_m[0]) {
        r.pos_m[0] = xg;
        r.vel_m_s[0] = std::min(r.vel_m_s[0], vb);
      }
    }
    if (p_.rise_w > 0) {
      prefilter_step(r.force_n, s_.prob.step_s, &fbar, &fbar_rate);
      r.force_n = fbar;
    }
    // The touch must be deeper than a few encoder counts whatever the wall's stiffness: the
    // preload is at least K̂ times `contact_preload_depth_m`.
    if (p_.mode == Mode::kImproved) {
      const double uncapped_x_m = r.pos_m[0];
      r = capped_reference(w, r, std::max(p_.preload_n, w.stiffness_n_m * p_.preload_depth_m), s_.force_bias_n);
      // Seeking: the capped reference moves on into the (unfound) wall at the seek speed.
      if (seek_speed_m_s > 0 && r.pos_m[0] < uncapped_x_m) r.vel_m_s[0] = std::max(r.vel_m_s[0], seek_speed_m_s);
    }
    const int i = k - 1;
    s_.prob.rx[i] = r.pos_m[0];
    s_.prob.ry[i] = r.pos_m[1];
    s_.prob.rvx[i] = r.vel_m_s[0];
    s_.prob.rvy[i] = r.vel_m_s[1];
    s_.prob.rf[i] = r.force_n;
  }
}

void EmpiController::update_wall(const ControllerInput& in, const Vec2& x0, const Vec2& v0) {
  WallModel& w = s_.prob.wall;
  if (!in.force_valid) return;
  const double fn = in.force_n[0];
  // Stiffness and wall together from (tip x, measured force); nothing here reads the force
  // estimator's contact decision: the estimator's own force floor (1 N) decides which pairs it
  // learns from, and the estimates move only as the data move them.
  const bool moved = s_.wall_est.update(x0[0], v0[0], fn, true);
  if (moved) {
    w.stiffness_n_m = s_.wall_est.stiffness_n_m();
    w.x_wall_m = s_.wall_est.wall_x_m();
  }
  if (fn > 1.0) {
    // A measured force says the ball was at least f/K_max deep a filter lag ago, K_max = 20 K̂ (the
    // estimator's max_ratio: a wall 20 times stiffer than believed), hence the wall is no farther
    // out than x_w ≤ max x + R − f/K_max, the deepest tip position over that lag. A belief beyond it
    // (a wall met before it was believed: the predictor would press on through a force it does
    // not see, the fit learns only from quasi-static pairs) is moved there at once, and the fit
    // restarted with the position uncertain (wall_reset_sigma_m, at least the f/K̂ of depth it
    // may be), so that the data move the wall rather than K̂. Continuous in the data: the bound
    // moves only as the force and the tip do.
    const double bound = s_.wall_est.max_recent_x_m(p_.lag_steps + 1) + w.radius_m - fn / (s_.wall_est.max_ratio() * w.stiffness_n_m);
    // Only a belief more than 4 N short of the measurement moves: below that, a stiffer wall
    // than believed explains the force as well, and the fit is left to find K̂ (on seeds 1-20 a
    // 0.5-2 N margin made K ×4 and K ×10 bounce).
    // A force read far from the believed wall (more than 3 wall_reset_sigma_m, 1.8 mm, before
    // it: a filter transient, a push in free space) is not taken for the wall.
    if (w.x_wall_m > bound + 4.0 / w.stiffness_n_m && w.x_wall_m - bound < 3.0 * p_.wall_reset_sigma_m) {
      w.x_wall_m = bound;
      s_.wall_est.restart(w.x_wall_m, std::max(p_.wall_reset_sigma_m, fn / w.stiffness_n_m));
    }
  } else if (!moved && fn < 0.5 && x0[0] + w.radius_m > w.x_wall_m) {
    w.x_wall_m = x0[0] + w.radius_m;  // no force measured: the wall is at least where the ball is
    s_.wall_est.restart(w.x_wall_m);
  }
}

Vec2 EmpiController::search_direction(const ControllerInput& in, const Vec2& x0, const Vec2& v0) {
  // eq 5.47 with the measured state and force (normal component: f_d is a normal force).
  const RefSample r = reference_at(in, 0.0);
  const double f = in.force_valid ? in.force_n[0] : 0.0;
  const Vec2 e = p_.gamma_x * (r.pos_m - x0) + p_.gamma_v * (r.vel_m_s - v0) + p_.gamma_f * Vec2(r.force_n - f, 0.0);
  const double n = e.norm();
  if (n < 1e-12) return s_.p_prev;
  s_.p_prev = e / n;
  return s_.p_prev;
}

double EmpiController::search_scalar(const Vec2& p, const Vec2& tau0, const Mat2& b, uint32_t* evals) {
  const Vec2 bp = b * p;
  double lo, hi;
  torque_interval(tau0, bp, s_.box_lo_nm, s_.box_hi_nm, &lo, &hi);
  if (lo > hi) {  // no λ keeps both joints inside: the one that violates least (clamped later)
    lo = hi = 0.5 * (lo + hi);
  }
  auto cost = [&](double lam) {
    return rollout_cost(s_.prob, lam * p, nullptr) + q2_cost(tau0 + lam * bp);
  };
  const ScalarMin m = brent_minimize(cost, lo, hi, p_.tolerance, p_.max_iterations);
  *evals += m.evaluations;
  return m.x;
}

Vec2 EmpiController::search_plane(const Vec2& tau0, const Mat2& b, const Mat2& binv, uint32_t* evals) {
  // Decision u = B c, the torque beyond τ0 (so that the torque limits are a box); c = B⁻¹ u.
  const Vec2 ulo = s_.box_lo_nm - tau0, uhi = s_.box_hi_nm - tau0;
  Vec2 u = (b * s_.c_prev).cwiseMax(ulo).cwiseMin(uhi);
  auto total = [&](const Vec2& uu, RolloutInfo* info) {
    return rollout_cost(s_.prob, binv * uu, info) + q2_cost(tau0 + uu);
  };
  // Projected Gauss-Newton from *uu (cost *ff) for at most `iters` iterations; returns false if the
  // first step found no descent.
  auto descend = [&](Vec2* uu, double* ff, uint32_t iters) {
    for (uint32_t it = 0; it < iters; ++it) {
      Mat2 hc;
      Vec2 gc;
      RolloutInfo gi;
      rollout_gauss_newton(s_.prob, binv * *uu, &hc, &gc, &gi);
      *evals += 1;
      Mat2 h = binv.transpose() * hc * binv;
      Vec2 g = binv.transpose() * gc;
      for (int i = 0; i < 2; ++i) {
        h(i, i) += s_.prob.steps * p_.q2[i] + 1e-12 * (1.0 + h(i, i));
        g[i] += s_.prob.steps * p_.q2[i] * (tau0[i] + (*uu)[i]);
      }
      Vec2 d = box_qp(h, g, ulo - *uu, uhi - *uu);
      // Backtrack while the true cost does not fall (mode switches make the model local).
      double fn = *ff;
      bool accepted = false;
      RolloutInfo ni;
      for (int bt = 0; bt < 4; ++bt) {
        fn = total(*uu + d, &ni);
        *evals += 1;
        if (fn <= *ff) {
          accepted = true;
          break;
        }
        d *= 0.5;
      }
      if (!accepted) return it > 0;
      *uu += d;
      *ff = fn;
      if (!gi.contact && !ni.contact && !s_.prob.joint_friction) break;  // quadratic: the step was exact
      if (d.norm() < p_.tolerance) break;
    }
    return true;
  };
  double f = total(u, nullptr);
  *evals += 1;
  if (!descend(&u, &f, p_.max_iterations) && u.squaredNorm() > 0) {
    // No descent from the warm start: it may be a stale local minimum (the plant stuck where the
    // last command left it). Start once more from zero command beyond τ0, keep the better.
    Vec2 u0 = Vec2::Zero().cwiseMax(ulo).cwiseMin(uhi);
    double f0 = total(u0, nullptr);
    *evals += 1;
    descend(&u0, &f0, p_.max_iterations);
    if (f0 < f) {
      u = u0;
      f = f0;
    }
  }
  if (p_.mode == Mode::kImproved) {
    // A tip that the predictor keeps (nearly) stuck on the wall over the whole horizon has almost
    // no gradient along the wall: the local search cannot see the push that sets it sliding.
    // Search the tangential command over its whole torque-limited range (Brent), then refine.
    RolloutInfo si;
    f = total(u, &si);
    *evals += 1;
    if (si.surface_stuck) {
      const Vec2 dir = b * Vec2(0.0, 1.0);  // torque per unit of tangential command acceleration
      double lo, hi;
      torque_interval(tau0 + u, dir, s_.box_lo_nm, s_.box_hi_nm, &lo, &hi);  // keeps τ0 + u + s·dir in the box
      lo = std::max(lo, -50.0);
      hi = std::min(hi, 50.0);
      if (lo < hi) {
        const ScalarMin m = brent_minimize([&](double t) { return total(u + t * dir, nullptr); }, lo, hi, 1e-3, 30);
        *evals += m.evaluations;
        // Refine from the best tangential push (the normal command re-balanced for it), keep the
        // better of that and where the search stood.
        Vec2 us = u + m.x * dir;
        double fs = m.f;
        descend(&us, &fs, 2);
        if (fs < f) {
          u = us;
          f = fs;
        }
      }
    }
  }
  if (s_.prob.joint_friction) {
    // A joint held by stiction over the whole horizon has no gradient: the search cannot see that
    // more torque would set it moving. Search that joint's torque over its whole range (Brent).
    RolloutInfo fi;
    f = total(u, &fi);
    *evals += 1;
    for (int i = 0; i < 2; ++i) {
      if (!fi.stuck_all[i]) continue;
      Vec2 uu = u;
      auto along = [&](double t) {
        uu[i] = t;
        return total(uu, nullptr);
      };
      const ScalarMin m = brent_minimize(along, ulo[i], uhi[i], 1e-3, 25);
      *evals += m.evaluations;
      if (m.f < f) {
        u[i] = m.x;
        f = m.f;
      }
    }
  }
  return binv * u;
}

void EmpiController::step(const ControllerInput& in, ControllerOutput* out) {
  const Vec2& q = in.q_rad;
  const Vec2& qd = in.qd_rad_s;
  const plant::ArmTerms<double> at = plant::arm_terms(arm_, q, qd);  // the arm's terms (plant/arm.h), once
  const Vec2 x0 = plant::tip_position(at);
  const Mat2 j = plant::jacobian(at);
  const Vec2 v0 = j * qd;
  const Mat2 m = plant::mass_matrix(at);
  const Mat2 jinv = j.inverse();
  const Mat2 b = m * jinv;          // c ↦ joint torque: M J⁻¹
  const Mat2 binv = j * m.inverse();
  // Torque for zero command acceleration: friction (outside the Jacobian), Coriolis, −M J⁻¹ J̇q̇.
  const Vec2 tau0 = friction_compensation(tk_nm_[0], tk_nm_[1], qd, p_.friction_band_rad_s) +
                    plant::coriolis(at) - b * plant::jacobian_dot_qd(at);

  const RefSample r0 = reference_at(in, 0.0);
  // χ, the extent of contact: its target is the measured force over `contact_force_n` (clipped to
  // [0, 1]); it follows a rising target at once and a falling one with the release time constant,
  // so that a short separation does not take away what the contact has established. Continuous in
  // the data; the force estimator's contact decision is not read.
  const double fm = in.force_valid ? in.force_n[0] : 0.0;
  if (p_.mode == Mode::kImproved) s_.chi = std::max(std::clamp(fm / p_.contact_force_n, 0.0, 1.0), p_.release_decay * s_.chi);
  if (p_.mode == Mode::kImproved) update_wall(in, x0, v0);
  // The force request prefiltered (first order): a step asks the predictor for a force it can reach
  // without overshoot within its 20 ms horizon. Its past values are what the measured force, lagged
  // by the force filter, is compared with.
  if (p_.rise_w > 0) {
    prefilter_step(r0.force_n, p_.period_s, &s_.fd_filt_n, &s_.fd_rate_n_s);
  } else {
    s_.fd_filt_n = r0.force_n;
  }
  s_.fd_hist[static_cast<size_t>(s_.fd_head)] = s_.fd_filt_n;
  const double fd_then = s_.fd_hist[static_cast<size_t>((s_.fd_head - p_.lag_steps + kEmpiLagRing) % kEmpiLagRing)];
  s_.fd_head = (s_.fd_head + 1) % kEmpiLagRing;
  if (p_.force_ki > 0) {
    // Integral action on the force: what joint stiction and model error leave of the force error
    // moves the force target the predictor is asked to reach; its gain is χ force_ki (no force
    // measured, no integration), bounded; reset when no force is asked for.
    if (in.force_valid && r0.force_n > 0) {
      s_.force_bias_n += s_.chi * p_.force_ki * p_.period_s * (fd_then - fm);
      s_.force_bias_n = std::clamp(s_.force_bias_n, -0.5 * r0.force_n, 0.5 * r0.force_n);
    } else if (r0.force_n <= 0) {
      s_.force_bias_n = 0.0;
    }
  }
  if (p_.disturbance_gain > 0 && s_.have_pred) {
    // Velocity innovation over the last period → constant disturbance acceleration (integral action).
    s_.prob.dist_m_s2 += p_.disturbance_gain * (v0 - s_.v_pred) / p_.period_s;
    const double cap = 20.0;
    s_.prob.dist_m_s2 = s_.prob.dist_m_s2.cwiseMax(Vec2(-cap, -cap)).cwiseMin(Vec2(cap, cap));
  }
  s_.prob.x0_m = x0;
  s_.prob.v0_m_s = v0;
  // A predicted separation where force is asked for costs as the force K·gap would, bounded at
  // χ gap_cost_n: as much as the contact is established, so that leaving the wall is never the cheap
  // answer to a force overshoot, and nothing pulls the tip towards a wall it has not touched.
  s_.prob.gap_cost_n = s_.chi * p_.gap_cost_n;
  s_.prob.mx_inv = binv * j.transpose();  // M_x⁻¹ = J M⁻¹ Jᵀ, frozen at q0 (§5.2.6)
  s_.prob.q0_rad = q;
  if (p_.joint_friction) {
    s_.prob.j = j;
    s_.prob.jinv = jinv;
    s_.prob.m = m;
    s_.prob.minv = m.inverse();
    s_.prob.qd0_rad_s = qd;
    s_.prob.tau_comp_nm = friction_compensation(tk_nm_[0], tk_nm_[1], qd, p_.friction_band_rad_s);
    s_.prob.kinetic_nm = Vec2(tk_nm_[0], tk_nm_[1]);
    s_.prob.static_nm = p_.static_ratio * s_.prob.kinetic_nm;
  }
  // Guarded move (seek): a ball past the farthest wall any measured force has shown, with no force
  // measured, has not found the wall where it was believed. The predictor is shown the wall as far
  // ahead as the seek speed goes over its horizon and the force filter's lag, and the reference
  // moves on at that speed: the ball approaches at a bounded speed (a wall 1-2 mm out is found
  // before the force is asked for; a stiff one is met at ~10 mm/s, not pushed into by a creeping
  // preload). Continuous: zero within `seek_margin_m` of that wall (the prior's few σ: the
  // nominal touch is untouched), ramped in over `seek_ramp_m`, faded by χ.
  if (fm > 1.0) s_.wall_found_m = std::max(s_.wall_found_m, s_.prob.wall.x_wall_m);
  const double passed_m = s_.prob.wall.x_wall_m - s_.wall_found_m - p_.seek_margin_m;
  const double seek_speed = p_.seek_speed_m_s * (1.0 - s_.chi) * std::clamp(passed_m / p_.seek_ramp_m, 0.0, 1.0);
  const double wall_x_m = s_.prob.wall.x_wall_m;  // the estimate; the seek moves only what the predictor sees
  s_.prob.wall.x_wall_m += seek_speed * (s_.prob.steps * s_.prob.step_s + p_.lag_steps * p_.period_s);
  const double touch_m = wall_x_m - s_.prob.wall.radius_m;  // the believed touch point
  if (p_.approach_speed_m_s > 0) {
    // The governor's own state moves on by one period (behind a retreating reference at once).
    s_.gov_x_m = std::isfinite(s_.gov_x_m) ? std::min(r0.pos_m[0], s_.gov_x_m + approach_bound(s_.gov_x_m, touch_m) * p_.period_s)
                                       : r0.pos_m[0];
  }
  fill_reference(in, seek_speed, touch_m);

  // The torque box: the limits, and within torque_step_nm of the last command (input rate bound).
  s_.box_lo_nm = -p_.limit_nm;
  s_.box_hi_nm = p_.limit_nm;
  if (p_.torque_step_nm > 0 && s_.have_tau_prev) {
    s_.box_lo_nm = s_.box_lo_nm.cwiseMax(s_.tau_prev - Vec2::Constant(p_.torque_step_nm));
    s_.box_hi_nm = s_.box_hi_nm.cwiseMin(s_.tau_prev + Vec2::Constant(p_.torque_step_nm));
  }
  uint32_t evals = 0;
  Vec2 c;
  double lambda = 0.0;
  if (p_.mode == Mode::kImproved) {
    c = search_plane(tau0, b, binv, &evals);
    lambda = c.norm();  // the size of the mean-level command acceleration
  } else {
    const Vec2 p = search_direction(in, x0, v0);
    lambda = search_scalar(p, tau0, b, &evals);
    c = lambda * p;
  }
  if (!std::isfinite(c[0]) || !std::isfinite(c[1])) c.setZero();  // a failed search commands nothing
  // τ = τ̂f + Ĵᵀ(N̂x + M̂x c), computed in joint space (docs/design.md §4).
  Vec2 tau = tau0 + b * c;
  if (p_.mode == Mode::kImproved) {
    // The predictor assumes the joint friction compensated; a joint at rest that the command is
    // about to set moving needs its friction compensated now, not once the encoder sees it move:
    // use the predicted joint speed one period ahead (the model's own acceleration).
    Vec2 ft;
    const double pn = plant::tip_normal_load(s_.prob.wall, x0[0], v0[0]);
    ft << -pn, 0.0;
    const Vec2 qdd = jinv * (c + s_.prob.dist_m_s2 + s_.prob.mx_inv * ft - plant::jacobian_dot_qd(at));
    const Vec2 qd_next = qd + p_.period_s * qdd;
    tau += friction_compensation(tk_nm_[0], tk_nm_[1], qd_next, p_.predicted_band_rad_s) -
           friction_compensation(tk_nm_[0], tk_nm_[1], qd, p_.friction_band_rad_s);
    if (!std::isfinite(tau[0]) || !std::isfinite(tau[1])) tau = tau0 + b * c;
  }
  if (p_.mode == Mode::kImproved) {
    // Dither (EmpiConfig.dither_nm): ±a at half the control rate, zero-mean over two steps, as
    // much as the contact is established (χ), faded as the joint moves on its own (1 / (1 + u⁴),
    // u = q̇ / band: full while the joint would stick, gone while it slides). The predictor does not
    // see it: the actuators' bandwidth and the arm's inertia leave a sub-micrometre motion at the
    // tip, enough to keep joint 1 (4.4 Nm of Coulomb friction) from sticking.
    for (int i = 0; i < 2; ++i) {
      if (p_.dither_nm[i] <= 0) continue;
      const double u = p_.dither_band_rad_s > 0 ? qd[i] / p_.dither_band_rad_s : 0.0;
      tau[i] += s_.chi * p_.dither_nm[i] * s_.dither_sign / (1.0 + u * u * u * u);
    }
    s_.dither_sign = -s_.dither_sign;
  }
  {
    // What the search chose lies in the box; the friction feed-forward and the dither added after
    // it may not: cut to the box, counted.
    const Vec2 boxed = tau.cwiseMax(s_.box_lo_nm).cwiseMin(s_.box_hi_nm);
    if (boxed != tau) {
      tau = boxed;
      ++s_.clamped;
      c = binv * (tau - tau0);
    }
  }
  s_.tau_prev = tau;
  s_.have_tau_prev = true;
  s_.c_prev = c;
  RolloutInfo info;
  const double cost = rollout_cost(s_.prob, c, &info, p_.period_steps) + q2_cost(tau);
  ++evals;
  s_.v_pred = info.v_first_m_s;
  s_.have_pred = true;

  out->tau_nm = tau;
  out->cost = cost;
  out->iterations = evals;
  out->rollouts = evals;  // every evaluation is one rollout of the predictor
  out->lambda = lambda;
  s_.prob.wall.x_wall_m = wall_x_m;
  out->wall_x_m = s_.prob.wall.x_wall_m;
  out->stiffness_n_m = s_.prob.wall.stiffness_n_m;
  out->clamped = s_.clamped;
}

}  // namespace foresight::mpc
