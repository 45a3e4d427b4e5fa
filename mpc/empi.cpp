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
  if (c.empi().stiffness_delay_s() > 0) p.delay_s = c.empi().stiffness_delay_s();
  if (c.runtime().control_period_s() > 0) p.period_s = c.runtime().control_period_s();
  if (c.empi().stiffness_forgetting() > 0) p.forgetting = c.empi().stiffness_forgetting();
  if (c.empi().wall_sigma_m() > 0) p.wall_sigma_m = c.empi().wall_sigma_m();
  if (c.empi().stiffness_sigma() > 0) p.stiffness_sigma = c.empi().stiffness_sigma();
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

EmpiController::EmpiController(const config::ControllerConfig& c, Mode mode)
    : mode_(mode),
      arm_(model_params(c)),
      tk_nm_{c.model().theta(3), c.model().theta(4)},
      limit_nm_(c.torque_limit_nm(0), c.torque_limit_nm(1)),
      wall0_(wall_model(c.model_environment())),
      q2_(c.empi().q2(0), c.empi().q2(1)),
      gamma_x_(c.empi().gamma_x()),
      gamma_v_(c.empi().gamma_v()),
      gamma_f_(c.empi().gamma_f()),
      max_iterations_(std::max<uint32_t>(1, c.empi().max_iterations())),
      tolerance_(c.empi().tolerance() > 0 ? c.empi().tolerance() : 1e-6),
      disturbance_gain_(mode == Mode::kImproved ? c.empi().disturbance_gain() : 0.0),
      friction_band_rad_s_(c.empi().friction_band_rad_s() > 0 ? c.empi().friction_band_rad_s() : 0.01),
      period_s_(c.runtime().control_period_s() > 0 ? c.runtime().control_period_s() : 0.001),
      preload_n_(mode == Mode::kImproved ? c.empi().contact_preload_n() : 0.0),
      preload_depth_m_(mode == Mode::kImproved ? c.empi().contact_preload_depth_m() : 0.0),
      force_ki_(mode == Mode::kImproved ? c.empi().force_ki() : 0.0),
      predicted_band_rad_s_(c.empi().predicted_band_rad_s() > 0 ? c.empi().predicted_band_rad_s()
                                                                 : friction_band_rad_s_),
      static_ratio_(c.empi().static_friction_ratio() > 0 ? c.empi().static_friction_ratio() : 1.0),
      joint_friction_(mode == Mode::kImproved && c.empi().joint_friction()),
      gap_cost_n_(mode == Mode::kImproved ? c.empi().gap_cost_n() : 0.0),
      wall_reset_sigma_m_(c.empi().wall_reset_sigma_m() > 0 ? c.empi().wall_reset_sigma_m() : 6e-4),
      seek_speed_m_s_(mode == Mode::kImproved ? std::max(0.0, c.empi().seek_speed_m_s()) : 0.0),
      seek_margin_m_(std::max(0.0, c.empi().seek_margin_m())),
      seek_ramp_m_(c.empi().seek_ramp_m() > 0 ? c.empi().seek_ramp_m() : 1e-4),
      approach_speed_m_s_(mode == Mode::kImproved ? std::max(0.0, c.empi().approach_speed_m_s()) : 0.0),
      approach_margin_m_(std::max(0.0, c.empi().approach_margin_m())),
      approach_decel_m_s2_(c.empi().approach_decel_m_s2() > 0 ? c.empi().approach_decel_m_s2() : 10.0),
      dither_band_rad_s_(std::max(0.0, c.empi().dither_band_rad_s())),
      torque_step_nm_(c.empi().torque_step_nm()),
      contact_force_n_(c.empi().contact_force_n() > 0 ? c.empi().contact_force_n() : 1.0),
      release_decay_(std::exp(-period_s_ / (c.empi().contact_release_s() > 0 ? c.empi().contact_release_s() : 0.05))),
      wall_est_(wall_estimator_params(c, wall0_)) {
  {
    const double rise = mode == Mode::kImproved ? (c.empi().force_rise_s() == 0 ? 0.03 : c.empi().force_rise_s()) : -1;
    rise_w_ = rise > 0 ? 1.0 / rise : 0.0;
    const double lag = c.empi().force_lag_s() > 0 ? c.empi().force_lag_s()
                       : c.empi().stiffness_delay_s() > 0 ? c.empi().stiffness_delay_s() : 0.0;
    lag_steps_ = std::clamp(static_cast<int>(std::lround(lag / period_s_)), 0, kLagRing - 1);
  }
  if (mode == Mode::kImproved && c.empi().dither_nm_size() == 2)
    dither_nm_ = Vec2(c.empi().dither_nm(0), c.empi().dither_nm(1)).cwiseAbs();
  prob_.joint_friction = joint_friction_;
  if (c.empi().stick_band_rad_s() > 0) prob_.stick_band_rad_s = c.empi().stick_band_rad_s();
  if (c.empi().surface_band_m_s() > 0) prob_.surface_band_m_s = c.empi().surface_band_m_s();
  prob_.step_s = c.empi().step_s();
  prob_.steps = std::clamp(static_cast<int>(std::lround(c.empi().horizon_s() / prob_.step_s)), 1, kMaxHorizonSteps);
  for (int i = 0; i < 5; ++i) prob_.q1[i] = c.empi().q1(i);
  prob_.reevaluate = mode == Mode::kPredictiveImpedance;
  prob_.arm = arm_;
  period_steps_ = std::clamp(static_cast<int>(std::lround(period_s_ / prob_.step_s)), 1, prob_.steps);
  reset();
}

const char* EmpiController::name() const {
  switch (mode_) {
    case Mode::kThesis: return "empi-thesis";
    case Mode::kPredictiveImpedance: return "pi";
    default: return "empi";
  }
}

void EmpiController::reset() {
  prob_.wall = wall0_;
  wall_est_.reset(wall0_.x_wall_m);
  prob_.dist_m_s2.setZero();
  force_bias_n_ = 0.0;
  chi_ = 0.0;
  fd_filt_n_ = 0.0;
  fd_rate_n_s_ = 0.0;
  fd_hist_.fill(0.0);
  fd_head_ = 0;
  p_prev_ = Vec2(1.0, 0.0);
  c_prev_.setZero();
  v_pred_.setZero();
  have_pred_ = false;
  clamped_ = 0;
  wall_found_m_ = wall0_.x_wall_m;
  gov_x_m_ = std::numeric_limits<double>::quiet_NaN();
  dither_sign_ = 1.0;
  tau_prev_.setZero();
  have_tau_prev_ = false;
}

double EmpiController::approach_bound(double x_m, double touch_m) const {
  const double gap = std::max(0.0, touch_m - approach_margin_m_ - x_m);
  return std::sqrt(approach_speed_m_s_ * approach_speed_m_s_ + 2.0 * approach_decel_m_s2_ * gap);
}

void EmpiController::set_parameters(const double theta[5]) {
  arm_.theta1_kgm2 = theta[0];
  arm_.theta2_kgm2 = theta[1];
  arm_.theta3_kgm2 = theta[2];
  tk_nm_[0] = theta[3];
  tk_nm_[1] = theta[4];
  prob_.arm = arm_;
}

double EmpiController::q2_cost(const Vec2& tau) const {
  // eq 5.38: the mean-level torque counted over the h_p steps of the horizon.
  return prob_.steps * (q2_[0] * tau[0] * tau[0] + q2_[1] * tau[1] * tau[1]);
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
  const double w = rise_w_;
  *rate += dt * (w * w * (fd - *f) - 2.0 * w * *rate);
  *f += dt * *rate;
}

void EmpiController::fill_reference(const ControllerInput& in, double seek_speed_m_s, double touch_m) {
  const WallModel& w = prob_.wall;
  double fbar = fd_filt_n_, fbar_rate = fd_rate_n_s_;  // the prefilter run on along the horizon
  double xg = gov_x_m_;                                // the governor run on along the horizon
  for (int k = 1; k <= prob_.steps; ++k) {
    RefSample r = reference_at(in, k * prob_.step_s);
    if (approach_speed_m_s_ > 0 && std::isfinite(xg)) {
      const double vb = approach_bound(xg, touch_m);
      xg = std::min(r.pos_m[0], xg + vb * prob_.step_s);
      if (xg < r.pos_m[0]) {
        r.pos_m[0] = xg;
        r.vel_m_s[0] = std::min(r.vel_m_s[0], vb);
      }
    }
    if (rise_w_ > 0) {
      prefilter_step(r.force_n, prob_.step_s, &fbar, &fbar_rate);
      r.force_n = fbar;
    }
    // The touch must be deeper than a few encoder counts whatever the wall's stiffness: the
    // preload is at least K̂ times `preload_depth_m_`.
    if (mode_ == Mode::kImproved) {
      const double uncapped_x_m = r.pos_m[0];
      r = capped_reference(w, r, std::max(preload_n_, w.stiffness_n_m * preload_depth_m_), force_bias_n_);
      // Seeking: the capped reference moves on into the (unfound) wall at the seek speed.
      if (seek_speed_m_s > 0 && r.pos_m[0] < uncapped_x_m) r.vel_m_s[0] = std::max(r.vel_m_s[0], seek_speed_m_s);
    }
    const int i = k - 1;
    prob_.rx[i] = r.pos_m[0];
    prob_.ry[i] = r.pos_m[1];
    prob_.rvx[i] = r.vel_m_s[0];
    prob_.rvy[i] = r.vel_m_s[1];
    prob_.rf[i] = r.force_n;
  }
}

void EmpiController::update_wall(const ControllerInput& in, const Vec2& x0, const Vec2& v0) {
  WallModel& w = prob_.wall;
  if (!in.force_valid) return;
  const double fn = in.force_n[0];
  // Stiffness and wall together from (tip x, measured force); nothing here reads the force
  // estimator's contact decision: the estimator's own force floor (1 N) decides which pairs it
  // learns from, and the estimates move only as the data move them.
  const bool moved = wall_est_.update(x0[0], v0[0], fn, true);
  if (moved) {
    w.stiffness_n_m = wall_est_.stiffness_n_m();
    w.x_wall_m = wall_est_.wall_x_m();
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
    const double bound = wall_est_.max_recent_x_m(lag_steps_ + 1) + w.radius_m - fn / (wall_est_.max_ratio() * w.stiffness_n_m);
    // Only a belief more than 4 N short of the measurement moves: below that, a stiffer wall
    // than believed explains the force as well, and the fit is left to find K̂ (on seeds 1-20 a
    // 0.5-2 N margin made K ×4 and K ×10 bounce).
    // A force read far from the believed wall (more than 3 wall_reset_sigma_m, 1.8 mm, before
    // it: a filter transient, a push in free space) is not taken for the wall.
    if (w.x_wall_m > bound + 4.0 / w.stiffness_n_m && w.x_wall_m - bound < 3.0 * wall_reset_sigma_m_) {
      w.x_wall_m = bound;
      wall_est_.restart(w.x_wall_m, std::max(wall_reset_sigma_m_, fn / w.stiffness_n_m));
    }
  } else if (!moved && fn < 0.5 && x0[0] + w.radius_m > w.x_wall_m) {
    w.x_wall_m = x0[0] + w.radius_m;  // no force measured: the wall is at least where the ball is
    wall_est_.restart(w.x_wall_m);
  }
}

Vec2 EmpiController::search_direction(const ControllerInput& in, const Vec2& x0, const Vec2& v0) {
  // eq 5.47 with the measured state and force (normal component: f_d is a normal force).
  const RefSample r = reference_at(in, 0.0);
  const double f = in.force_valid ? in.force_n[0] : 0.0;
  const Vec2 e = gamma_x_ * (r.pos_m - x0) + gamma_v_ * (r.vel_m_s - v0) + gamma_f_ * Vec2(r.force_n - f, 0.0);
  const double n = e.norm();
  if (n < 1e-12) return p_prev_;
  p_prev_ = e / n;
  return p_prev_;
}

double EmpiController::search_scalar(const Vec2& p, const Vec2& tau0, const Mat2& b, uint32_t* evals) {
  const Vec2 bp = b * p;
  double lo, hi;
  torque_interval(tau0, bp, box_lo_nm_, box_hi_nm_, &lo, &hi);
  if (lo > hi) {  // no λ keeps both joints inside: the one that violates least (clamped later)
    lo = hi = 0.5 * (lo + hi);
  }
  auto cost = [&](double lam) {
    return rollout_cost(prob_, lam * p, nullptr) + q2_cost(tau0 + lam * bp);
  };
  const ScalarMin m = brent_minimize(cost, lo, hi, tolerance_, max_iterations_);
  *evals += m.evaluations;
  return m.x;
}

Vec2 EmpiController::search_plane(const Vec2& tau0, const Mat2& b, const Mat2& binv, uint32_t* evals) {
  // Decision u = B c, the torque beyond τ0 (so that the torque limits are a box); c = B⁻¹ u.
  const Vec2 ulo = box_lo_nm_ - tau0, uhi = box_hi_nm_ - tau0;
  Vec2 u = (b * c_prev_).cwiseMax(ulo).cwiseMin(uhi);
  auto total = [&](const Vec2& uu, RolloutInfo* info) {
    return rollout_cost(prob_, binv * uu, info) + q2_cost(tau0 + uu);
  };
  // Projected Gauss-Newton from *uu (cost *ff) for at most `iters` iterations; returns false if the
  // first step found no descent.
  auto descend = [&](Vec2* uu, double* ff, uint32_t iters) {
    for (uint32_t it = 0; it < iters; ++it) {
      Mat2 hc;
      Vec2 gc;
      RolloutInfo gi;
      rollout_gauss_newton(prob_, binv * *uu, &hc, &gc, &gi);
      *evals += 1;
      Mat2 h = binv.transpose() * hc * binv;
      Vec2 g = binv.transpose() * gc;
      for (int i = 0; i < 2; ++i) {
        h(i, i) += prob_.steps * q2_[i] + 1e-12 * (1.0 + h(i, i));
        g[i] += prob_.steps * q2_[i] * (tau0[i] + (*uu)[i]);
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
      if (!gi.contact && !ni.contact && !prob_.joint_friction) break;  // quadratic: the step was exact
      if (d.norm() < tolerance_) break;
    }
    return true;
  };
  double f = total(u, nullptr);
  *evals += 1;
  if (!descend(&u, &f, max_iterations_) && u.squaredNorm() > 0) {
    // No descent from the warm start: it may be a stale local minimum (the plant stuck where the
    // last command left it). Start once more from zero command beyond τ0, keep the better.
    Vec2 u0 = Vec2::Zero().cwiseMax(ulo).cwiseMin(uhi);
    double f0 = total(u0, nullptr);
    *evals += 1;
    descend(&u0, &f0, max_iterations_);
    if (f0 < f) {
      u = u0;
      f = f0;
    }
  }
  if (mode_ == Mode::kImproved) {
    // A tip that the predictor keeps (nearly) stuck on the wall over the whole horizon has almost
    // no gradient along the wall: the local search cannot see the push that sets it sliding.
    // Search the tangential command over its whole torque-limited range (Brent), then refine.
    RolloutInfo si;
    f = total(u, &si);
    *evals += 1;
    if (si.surface_stuck) {
      const Vec2 dir = b * Vec2(0.0, 1.0);  // torque per unit of tangential command acceleration
      double lo, hi;
      torque_interval(tau0 + u, dir, box_lo_nm_, box_hi_nm_, &lo, &hi);  // keeps τ0 + u + s·dir in the box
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
  if (prob_.joint_friction) {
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
  const Vec2 tau0 = friction_compensation(tk_nm_[0], tk_nm_[1], qd, friction_band_rad_s_) +
                    plant::coriolis(at) - b * plant::jacobian_dot_qd(at);

  const RefSample r0 = reference_at(in, 0.0);
  // χ, the extent of contact: its target is the measured force over `contact_force_n_` (clipped to
  // [0, 1]); it follows a rising target at once and a falling one with the release time constant,
  // so that a short separation does not take away what the contact has established. Continuous in
  // the data; the force estimator's contact decision is not read.
  const double fm = in.force_valid ? in.force_n[0] : 0.0;
  if (mode_ == Mode::kImproved) chi_ = std::max(std::clamp(fm / contact_force_n_, 0.0, 1.0), release_decay_ * chi_);
  if (mode_ == Mode::kImproved) update_wall(in, x0, v0);
  // The force request prefiltered (first order): a step asks the predictor for a force it can reach
  // without overshoot within its 20 ms horizon. Its past values are what the measured force, lagged
  // by the force filter, is compared with.
  if (rise_w_ > 0) {
    prefilter_step(r0.force_n, period_s_, &fd_filt_n_, &fd_rate_n_s_);
  } else {
    fd_filt_n_ = r0.force_n;
  }
  fd_hist_[static_cast<size_t>(fd_head_)] = fd_filt_n_;
  const double fd_then = fd_hist_[static_cast<size_t>((fd_head_ - lag_steps_ + kLagRing) % kLagRing)];
  fd_head_ = (fd_head_ + 1) % kLagRing;
  if (force_ki_ > 0) {
    // Integral action on the force: what joint stiction and model error leave of the force error
    // moves the force target the predictor is asked to reach; its gain is χ force_ki (no force
    // measured, no integration), bounded; reset when no force is asked for.
    if (in.force_valid && r0.force_n > 0) {
      force_bias_n_ += chi_ * force_ki_ * period_s_ * (fd_then - fm);
      force_bias_n_ = std::clamp(force_bias_n_, -0.5 * r0.force_n, 0.5 * r0.force_n);
    } else if (r0.force_n <= 0) {
      force_bias_n_ = 0.0;
    }
  }
  if (disturbance_gain_ > 0 && have_pred_) {
    // Velocity innovation over the last period → constant disturbance acceleration (integral action).
    prob_.dist_m_s2 += disturbance_gain_ * (v0 - v_pred_) / period_s_;
    const double cap = 20.0;
    prob_.dist_m_s2 = prob_.dist_m_s2.cwiseMax(Vec2(-cap, -cap)).cwiseMin(Vec2(cap, cap));
  }
  prob_.x0_m = x0;
  prob_.v0_m_s = v0;
  // A predicted separation where force is asked for costs as the force K·gap would, bounded at
  // χ gap_cost_n: as much as the contact is established, so that leaving the wall is never the cheap
  // answer to a force overshoot, and nothing pulls the tip towards a wall it has not touched.
  prob_.gap_cost_n = chi_ * gap_cost_n_;
  prob_.mx_inv = binv * j.transpose();  // M_x⁻¹ = J M⁻¹ Jᵀ, frozen at q0 (§5.2.6)
  prob_.q0_rad = q;
  if (joint_friction_) {
    prob_.j = j;
    prob_.jinv = jinv;
    prob_.m = m;
    prob_.minv = m.inverse();
    prob_.qd0_rad_s = qd;
    prob_.tau_comp_nm = friction_compensation(tk_nm_[0], tk_nm_[1], qd, friction_band_rad_s_);
    prob_.kinetic_nm = Vec2(tk_nm_[0], tk_nm_[1]);
    prob_.static_nm = static_ratio_ * prob_.kinetic_nm;
  }
  // Guarded move (seek): a ball past the farthest wall any measured force has shown, with no force
  // measured, has not found the wall where it was believed. The predictor is shown the wall as far
  // ahead as the seek speed goes over its horizon and the force filter's lag, and the reference
  // moves on at that speed: the ball approaches at a bounded speed (a wall 1-2 mm out is found
  // before the force is asked for; a stiff one is met at ~10 mm/s, not pushed into by a creeping
  // preload). Continuous: zero within `seek_margin_m_` of that wall (the prior's few σ: the
  // nominal touch is untouched), ramped in over `seek_ramp_m_`, faded by χ.
  if (fm > 1.0) wall_found_m_ = std::max(wall_found_m_, prob_.wall.x_wall_m);
  const double passed_m = prob_.wall.x_wall_m - wall_found_m_ - seek_margin_m_;
  const double seek_speed = seek_speed_m_s_ * (1.0 - chi_) * std::clamp(passed_m / seek_ramp_m_, 0.0, 1.0);
  const double wall_x_m = prob_.wall.x_wall_m;  // the estimate; the seek moves only what the predictor sees
  prob_.wall.x_wall_m += seek_speed * (prob_.steps * prob_.step_s + lag_steps_ * period_s_);
  const double touch_m = wall_x_m - prob_.wall.radius_m;  // the believed touch point
  if (approach_speed_m_s_ > 0) {
    // The governor's own state moves on by one period (behind a retreating reference at once).
    gov_x_m_ = std::isfinite(gov_x_m_) ? std::min(r0.pos_m[0], gov_x_m_ + approach_bound(gov_x_m_, touch_m) * period_s_)
                                       : r0.pos_m[0];
  }
  fill_reference(in, seek_speed, touch_m);

  // The torque box: the limits, and within torque_step_nm_ of the last command (input rate bound).
  box_lo_nm_ = -limit_nm_;
  box_hi_nm_ = limit_nm_;
  if (torque_step_nm_ > 0 && have_tau_prev_) {
    box_lo_nm_ = box_lo_nm_.cwiseMax(tau_prev_ - Vec2::Constant(torque_step_nm_));
    box_hi_nm_ = box_hi_nm_.cwiseMin(tau_prev_ + Vec2::Constant(torque_step_nm_));
  }
  uint32_t evals = 0;
  Vec2 c;
  double lambda = 0.0;
  if (mode_ == Mode::kImproved) {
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
  if (mode_ == Mode::kImproved) {
    // The predictor assumes the joint friction compensated; a joint at rest that the command is
    // about to set moving needs its friction compensated now, not once the encoder sees it move:
    // use the predicted joint speed one period ahead (the model's own acceleration).
    Vec2 ft;
    const double pn = plant::tip_normal_load(prob_.wall, x0[0], v0[0]);
    ft << -pn, 0.0;
    const Vec2 qdd = jinv * (c + prob_.dist_m_s2 + prob_.mx_inv * ft - plant::jacobian_dot_qd(at));
    const Vec2 qd_next = qd + period_s_ * qdd;
    tau += friction_compensation(tk_nm_[0], tk_nm_[1], qd_next, predicted_band_rad_s_) -
           friction_compensation(tk_nm_[0], tk_nm_[1], qd, friction_band_rad_s_);
    if (!std::isfinite(tau[0]) || !std::isfinite(tau[1])) tau = tau0 + b * c;
  }
  if (mode_ == Mode::kImproved) {
    // Dither (EmpiConfig.dither_nm): ±a at half the control rate, zero-mean over two steps, as
    // much as the contact is established (χ), faded as the joint moves on its own (1 / (1 + u⁴),
    // u = q̇ / band: full while the joint would stick, gone while it slides). The predictor does not
    // see it: the actuators' bandwidth and the arm's inertia leave a sub-micrometre motion at the
    // tip, enough to keep joint 1 (4.4 Nm of Coulomb friction) from sticking.
    for (int i = 0; i < 2; ++i) {
      if (dither_nm_[i] <= 0) continue;
      const double u = dither_band_rad_s_ > 0 ? qd[i] / dither_band_rad_s_ : 0.0;
      tau[i] += chi_ * dither_nm_[i] * dither_sign_ / (1.0 + u * u * u * u);
    }
    dither_sign_ = -dither_sign_;
  }
  {
    // What the search chose lies in the box; the friction feed-forward and the dither added after
    // it may not: cut to the box, counted.
    const Vec2 boxed = tau.cwiseMax(box_lo_nm_).cwiseMin(box_hi_nm_);
    if (boxed != tau) {
      tau = boxed;
      ++clamped_;
      c = binv * (tau - tau0);
    }
  }
  tau_prev_ = tau;
  have_tau_prev_ = true;
  c_prev_ = c;
  RolloutInfo info;
  const double cost = rollout_cost(prob_, c, &info, period_steps_) + q2_cost(tau);
  ++evals;
  v_pred_ = info.v_first_m_s;
  have_pred_ = true;

  out->tau_nm = tau;
  out->cost = cost;
  out->iterations = evals;
  out->rollouts = evals;  // every evaluation is one rollout of the predictor
  out->lambda = lambda;
  prob_.wall.x_wall_m = wall_x_m;
  out->wall_x_m = prob_.wall.x_wall_m;
  out->stiffness_n_m = prob_.wall.stiffness_n_m;
  out->clamped = clamped_;
}

}  // namespace foresight::mpc
