// Joint estimate of the wall's position and contact stiffness from the measured
// normal force and the tip position (the thesis re-estimates the wall from its
// force trigger, §6.4; the stiffness is estimated alongside because every force
// the predictor sees scales with it: a 4× stiffer wall than believed makes each
// correction of the force four times too large).
//
// Model, at rest or while loading: f = K·(x(t − delay) + R − x_w), where the delay stands for the
// lag of the force filter (the measured force is the filtered force; the encoders are not
// filtered). Linear in θ = (K, c) with f = K·(x − x̄) + c, x̄ = x_w0 − R fixed when contact began
// (x_w0 the wall believed then), so that x_w = x̄ + R − c/K. Recursive least squares with
// forgetting, started from the believed wall and stiffness as a prior, on quasi-static pairs only;
// fixed-size storage, no allocation.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace foresight::mpc {

// Immutable settings of the estimator.
struct WallEstimatorParams {
  double prior_stiffness_n_m = 5e4;  // K believed before any contact, N/m
  double radius_m = 0.01;            // tip ball radius R, m
  double delay_s = 0.012;            // lag of the measured force behind the tip position, s
  double period_s = 0.001;           // control period (one update per step), s
  double forgetting = 0.999;         // RLS forgetting factor per update
  double stiffness_sigma = 1.0;      // prior standard deviation of K, as a fraction of the prior K
  double wall_sigma_m = 1e-4;        // prior standard deviation of the wall position, m
  double min_force_n = 1.0;          // updates only above this measured force, N
  double max_unload_m_s = 0.002;     // …and while the tip is not leaving the wall faster than this, m/s
  double min_ratio = 0.05,
         max_ratio = 20.0;    // K̂ kept within these multiples of the prior
  double max_log_step = 0.5;  // largest change of ln K̂ per update
  double steady_n = 0.3;      // quasi-static gate: force and K̂·depth each moved less
                              // than this over the delay, N
  double steady_floor_m = 0.0;  // …where the depth gate is never tighter than this, m: the
                                // computed tip position jitters by ~10 µm while sliding
};

// Mutable state; update() does not allocate.
class WallEstimator {
 public:
  static constexpr int kMaxDelaySteps = 64;

  explicit WallEstimator(const WallEstimatorParams& p) : p_(p) { reset(0.40); }

  // Forgets every contact: the wall at `wall_x_m`, the prior stiffness.
  void reset(double wall_x_m) {
    k_ = p_.prior_stiffness_n_m;
    restart(wall_x_m);
    head_ = 0;
    filled_ = 0;
    updates_ = 0;
    bounded_ = 0;
    limited_ = 0;
  }

  // A new contact began with the wall believed at `wall_x_m`: keeps what was
  // learnt of K, the position is uncertain again.
  void restart(double wall_x_m) { restart(wall_x_m, p_.wall_sigma_m); }

  // …with the position known only to `wall_sigma_m` (standard deviation, m).
  void restart(double wall_x_m, double wall_sigma_m) {
    xbar_m_ = wall_x_m - p_.radius_m;
    c_ = 0.0;
    const double sk = p_.stiffness_sigma * k_, sc = k_ * wall_sigma_m;
    pm_ = {sk * sk, 0.0, 0.0, sc * sc};
  }

  // One control step: tip x now, its normal speed, the measured normal force
  // and whether the force estimator reports contact. Returns true if the
  // estimate moved.
  bool update(double tip_x_m, double tip_vx_m_s, double force_n, bool in_contact) {
    xs_[head_] = tip_x_m;
    fs_[head_] = force_n;
    head_ = (head_ + 1) % kMaxDelaySteps;
    if (filled_ < kMaxDelaySteps) ++filled_;
    const int lag = std::clamp(static_cast<int>(std::lround(p_.delay_s / p_.period_s)), 1, kMaxDelaySteps - 1);
    if (!in_contact || force_n < p_.min_force_n || tip_vx_m_s < -p_.max_unload_m_s || filled_ <= lag) return false;
    // Quasi-static only: the filter's transient is not a pure delay, so pair
    // (x, f) only where neither the force nor the depth moved over the last
    // `lag` steps.
    double xlo = tip_x_m, xhi = tip_x_m;
    for (int i = 1; i <= lag; ++i) {
      const double xi = xs_[(head_ - 1 - i + 2 * kMaxDelaySteps) % kMaxDelaySteps];
      xlo = std::min(xlo, xi);
      xhi = std::max(xhi, xi);
    }
    const double f_then = fs_[(head_ - 1 - lag + 2 * kMaxDelaySteps) % kMaxDelaySteps];
    // On a stiff wall steady_n / K̂ falls below what the computed tip position resolves while the
    // tip slides (0.6 µm at K̂ = 5·10⁵ N/m): the floor keeps the fit fed there; the force gate
    // still rejects every pair over which the force moved.
    if (std::abs(force_n - f_then) > p_.steady_n ||
        xhi - xlo > std::max(p_.steady_n / k_, p_.steady_floor_m))
      return false;
    const double x = xs_[(head_ - 1 - lag + 2 * kMaxDelaySteps) % kMaxDelaySteps];
    // RLS on f = K·φ0 + c·1 with φ = (x − x̄, 1).
    const double phi0 = x - xbar_m_, phi1 = 1.0;
    const double pp0 = pm_[0] * phi0 + pm_[1] * phi1, pp1 = pm_[2] * phi0 + pm_[3] * phi1;
    const double denom = p_.forgetting + phi0 * pp0 + phi1 * pp1;
    const double g0 = pp0 / denom, g1 = pp1 / denom;
    const double err = force_n - (k_ * phi0 + c_);
    double k = k_ + g0 * err, c = c_ + g1 * err;
    // One sample may move K by at most a factor exp(±max_log_step): a stray
    // pair (a slip the gate let through) must not collapse the model in one
    // step. Scaled back along the gain.
    const double kmin = k_ * std::exp(-p_.max_log_step), kmax = k_ * std::exp(p_.max_log_step);
    if (k < kmin || k > kmax) {
      const double s = ((k < kmin ? kmin : kmax) - k_) / (k - k_);
      k = k_ + s * (k - k_);
      c = c_ + s * (c - c_);
      ++limited_;
    }
    const double lo = p_.min_ratio * p_.prior_stiffness_n_m, hi = p_.max_ratio * p_.prior_stiffness_n_m;
    if (k < lo || k > hi) {
      k = std::clamp(k, lo, hi);
      ++bounded_;
    }
    k_ = k;
    c_ = c;
    const std::array<double, 4> pm = pm_;
    pm_[0] = (pm[0] - g0 * pp0) / p_.forgetting;
    pm_[1] = (pm[1] - g0 * pp1) / p_.forgetting;
    pm_[2] = (pm[2] - g1 * pp0) / p_.forgetting;
    pm_[3] = (pm[3] - g1 * pp1) / p_.forgetting;
    // Keep the covariance from winding up while the data stay at one force
    // level.
    const double sk = p_.stiffness_sigma * p_.prior_stiffness_n_m;
    pm_[0] = std::min(pm_[0], sk * sk);
    ++updates_;
    return true;
  }

  // Largest tip x over the last `steps` updates (this one included; at most the history held), m:
  // where the tip was at its deepest over the force filter's lag.
  double max_recent_x_m(int steps) const {
    const int n = std::clamp(steps, 1, std::max(1, filled_));
    double m = xs_[(head_ - 1 + kMaxDelaySteps) % kMaxDelaySteps];
    for (int i = 1; i < n; ++i) m = std::max(m, xs_[(head_ - 1 - i + 2 * kMaxDelaySteps) % kMaxDelaySteps]);
    return m;
  }

  // Largest ratio of the stiffness to its prior the estimate admits.
  double max_ratio() const { return p_.max_ratio; }

  // Estimated contact stiffness K̂, N/m.
  double stiffness_n_m() const { return k_; }
  // Estimated wall plane x_w, m: f = 0 where x + R = x_w, i.e. x_w = x̄ + R −
  // c/K.
  double wall_x_m() const { return xbar_m_ + p_.radius_m - c_ / k_; }
  // Updates made, and how many of them hit the stiffness bounds.
  uint64_t updates() const { return updates_; }
  uint64_t bounded() const { return bounded_; }
  // Updates whose step was shortened by max_log_step.
  uint64_t limited() const { return limited_; }

 private:
  WallEstimatorParams p_;
  double k_ = 0.0, c_ = 0.0, xbar_m_ = 0.0;
  std::array<double, 4> pm_{};                      // covariance of (K, c), row-major
  std::array<double, kMaxDelaySteps> xs_{}, fs_{};  // tip x and measured force of the last steps
  int head_ = 0, filled_ = 0;
  uint64_t updates_ = 0, bounded_ = 0, limited_ = 0;
};

}  // namespace foresight::mpc
