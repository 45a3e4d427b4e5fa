#include "rls.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include "plant/arm.h"

namespace foresight::estimator {

RlsModel make_rls_model(const config::RlsConfig& c) {
  RlsModel m;
  const double period = c.runtime().control_period_s();
  if (!(period > 0)) throw std::invalid_argument("rls: runtime.control_period_s must be > 0");
  m.sample_hz = 1.0 / period;
  m.forgetting = c.forgetting();
  if (!(m.forgetting > 0 && m.forgetting <= 1)) throw std::invalid_argument("rls: forgetting must be in (0, 1]");
  m.covariance_init = c.covariance_init();
  m.covariance_max = c.covariance_max();
  m.covariance_min_eig = c.covariance_min_eig();
  if (c.theta0_size() != 5) throw std::invalid_argument("rls: theta0 needs 5 values");
  for (int i = 0; i < 5; ++i) m.theta0[i] = c.theta0(i);
  m.min_speed_rad_s = c.min_speed_rad_s();
  m.min_accel_rad_s2 = c.min_accel_rad_s2();
  m.holdoff_samples = static_cast<int>(std::lround(c.holdoff_s() * m.sample_hz));
  // The filters start settled at rest; if the arm already moves, their start-up transient (time
  // constant 1/(ζω), ζ = 1/√2) must die out to well below the signal before the first update.
  m.warmup_samples = static_cast<int>(std::ceil(8.0 / (std::numbers::sqrt2 / 2.0 * 2.0 * std::numbers::pi *
                                                      c.derivative_cutoff_hz()) * m.sample_hz));
  m.deriv = derivative_filter(c.derivative_cutoff_hz(), m.sample_hz);
  // Low-frequency group delay of the second-order Butterworth: √2 / ω.
  m.lead_s = std::numbers::sqrt2 / (2.0 * std::numbers::pi * c.derivative_cutoff_hz());
  if (c.torque_noise_nm_size() == 2) {
    m.torque_noise_nm[0] = c.torque_noise_nm(0);
    m.torque_noise_nm[1] = c.torque_noise_nm(1);
  }
  if (c.actuator_bandwidth_hz() > 0) {
    m.use_actuator = true;
    m.actuator_pole = std::exp(-2.0 * std::numbers::pi * c.actuator_bandwidth_hz() * period);
  }
  return m;
}

RlsData make_rls_data(const RlsModel& m) {
  RlsData d;
  reset(m, &d);
  return d;
}

void reset(const RlsModel& m, RlsData* d) {
  *d = RlsData{};
  d->rls.theta = m.theta0;
  d->rls.p = Mat5::Identity() * m.covariance_init;
  d->rls.r = Mat5::Identity() / m.covariance_init;
}

void rls_update(const RlsModel& m, RlsState* s, const Eigen::Vector2d& y, const Eigen::Matrix<double, 2, 5>& phi) {
  // Information form R = P⁻¹ with exponential forgetting towards a floor of information
  // (Kulhavý–Zarrop, the EFRA idea of Salgado, Goodwin and Middleton):
  //   R_k = λ R_{k−1} + (1 − λ) I / p_max + Φᵀ Φ,   θ_k = θ_{k−1} + R_k⁻¹ Φᵀ (y − Φ θ_{k−1}).
  // Plain forgetting lets P grow without bound along every direction the data does not excite
  // (wind-up, then a burst of gain); here P tends to p_max·I there, so trace(P) ≤ covariance_max
  // once the initial prior has been forgotten, and the estimate stays where the last informative
  // data left it. With λ = 1 this is ordinary RLS.
  const double lambda = m.forgetting;
  const double p_max = m.covariance_max / 5.0;
  s->r = lambda * s->r + phi.transpose() * phi;
  s->r.diagonal().array() += (1.0 - lambda) / p_max;
  if (m.covariance_min_eig > 0) {
    // P ≥ p_min·I, i.e. R ≤ I/p_min: the estimator never stops listening.
    Eigen::SelfAdjointEigenSolver<Mat5> es(s->r);
    if (es.eigenvalues().maxCoeff() > 1.0 / m.covariance_min_eig) {
      const Vec5 ev = es.eigenvalues().cwiseMin(1.0 / m.covariance_min_eig);
      s->r = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
    }
  }
  s->r = 0.5 * (s->r + s->r.transpose());
  const Eigen::LLT<Mat5> llt(s->r);
  s->theta += llt.solve(phi.transpose() * (y - phi * s->theta));
  s->p = llt.solve(Mat5::Identity());
  ++s->updates;
}

RlsSignals rls_step(const RlsModel& m, RlsData* d, const Eigen::Vector2d& q, const Eigen::Vector2d& tau_cmd, bool free) {
  if (!d->started) {
    for (int j = 0; j < 2; ++j) {
      derivative_settle(m.deriv, &d->q_filter[j], q[j]);
      d->tau_prev_nm[j] = tau_cmd[j];
      d->tau_model_nm[j] = tau_cmd[j];
      biquad_settle(m.deriv.h, &d->tau_filter[j], tau_cmd[j]);
    }
    d->started = true;
  }
  RlsSignals sig;
  for (int j = 0; j < 2; ++j) {
    // The torque acting at t_k: the amplifier model's output (exact for a first-order lag driven by
    // the held command), or, without one, the mean of the commands either side of the hold step.
    double tau_now;
    if (m.use_actuator) {
      d->tau_model_nm[j] = m.actuator_pole * d->tau_model_nm[j] + (1.0 - m.actuator_pole) * d->tau_prev_nm[j];
      tau_now = d->tau_model_nm[j];
    } else {
      tau_now = 0.5 * (d->tau_prev_nm[j] + tau_cmd[j]);
    }
    d->tau_prev_nm[j] = tau_cmd[j];
    const Derivatives dq = derivative_step(m.deriv, &d->q_filter[j], q[j]);
    sig.q_rad[j] = dq.value;
    sig.qd_rad_s[j] = dq.rate;
    sig.qdd_rad_s2[j] = dq.accel;
    // The same low-pass on the torque keeps both sides of eq 6.11 with the same lag.
    sig.tau_nm[j] = biquad_step(m.deriv.h, &d->tau_filter[j], tau_now);
  }
  ++d->steps;

  // Eq 6.13 holds in free motion with every joint moving (the sgn terms, no stiction): |q̇| above
  // min_speed for holdoff samples, and still so one filter lag ahead (the filtered speed is late).
  bool moving = free;
  for (int j = 0; j < 2 && moving; ++j) {
    const double v = sig.qd_rad_s[j];
    const double ahead = v + m.lead_s * sig.qdd_rad_s2[j];
    moving = std::abs(v) > m.min_speed_rad_s && std::abs(ahead) > m.min_speed_rad_s && (v > 0) == (ahead > 0);
  }
  d->valid_run = moving ? d->valid_run + 1 : 0;
  if (d->valid_run <= m.holdoff_samples || d->steps <= static_cast<uint64_t>(m.warmup_samples)) {
    ++d->skipped;
    return sig;
  }
  // Excitation gate: where no joint accelerates, the acceleration columns hold only the
  // derivative filter's noise; fed with forgetting, such samples pull θ1..θ3 towards zero
  // (errors in the variables) however the covariance is bounded.
  if (std::max(std::abs(sig.qdd_rad_s2[0]), std::abs(sig.qdd_rad_s2[1])) <= m.min_accel_rad_s2) {
    ++d->skipped;
    return sig;
  }
  Eigen::Matrix<double, 2, 5> phi = plant::regressor(sig.q_rad, sig.qd_rad_s, sig.qdd_rad_s2);  // eq 6.13
  Eigen::Vector2d y = sig.tau_nm;
  for (int j = 0; j < 2; ++j) {
    phi.row(j) /= m.torque_noise_nm[j];
    y[j] /= m.torque_noise_nm[j];
  }
  rls_update(m, &d->rls, y, phi);
  sig.valid = true;
  return sig;
}

}  // namespace foresight::estimator

namespace foresight::estimator {

// The rule (the first test failed is the one reported). An estimate is converged when
//  1. θ and P are finite;
//  2. it is a physical arm: the mass matrix of eq 6.12 positive definite at every elbow angle
//     (det M = θ1θ2 − θ2² − θ3² cos² q2, so θ2 > 0 and θ2 (θ1 − θ2) > θ3²), and no friction
//     below zero by more than two standard deviations;
//  3. it rests on at least one second's worth of updates (sample_hz of them): a shorter record
//     does not average the torque noise out;
//  4. every parameter is known closely: the standard deviation √P_ii (P is θ's covariance, the
//     equations being σ-normalized) at most kInertiaSd of |θi| for the inertias θ1..θ3, and at most
//     kFrictionSd of the joint's torque noise σ for the frictions θ4, θ5 (their effect on the
//     torque then below the noise). With forgetting, P tends to covariance_max/5 along every
//     direction the data no longer excites, so an estimate the data has left fails here too.
// Only the estimate enters (not its path), so the final ParameterEstimate alone is judged alike by
// the estimator, `foresight run` and `foresight identify`.
RlsConvergence rls_convergence(const RlsModel& m, const Vec5& theta, const Mat5& p, uint64_t updates) {
  constexpr double kInertiaSd = 0.05;  // of |θi|
  constexpr double kFrictionSd = 0.5;  // of the joint's torque noise σ
  char b[200];
  auto verdict = [&] { return RlsConvergence{false, std::string("not converged: ") + b}; };
  if (!theta.allFinite() || !p.allFinite()) {
    std::snprintf(b, sizeof b, "a non-finite value in theta or its covariance");
    return verdict();
  }
  if (!(theta[1] > 0.0) || !(theta[1] * (theta[0] - theta[1]) > theta[2] * theta[2])) {
    std::snprintf(b, sizeof b, "theta1..3 = %.3g, %.3g, %.3g kg*m^2 are no arm (mass matrix not positive definite)",
                  theta[0], theta[1], theta[2]);
    return verdict();
  }
  for (int i = 3; i < 5; ++i)
    if (theta[i] < -2.0 * std::sqrt(std::max(0.0, p(i, i)))) {
      std::snprintf(b, sizeof b, "friction theta%d = %.3g N*m is negative", i + 1, theta[i]);
      return verdict();
    }
  const double need = std::ceil(m.sample_hz);
  if (static_cast<double>(updates) < need) {
    std::snprintf(b, sizeof b, "%llu updates, fewer than one second's (%.0f): too little exciting motion",
                  static_cast<unsigned long long>(updates), need);
    return verdict();
  }
  for (int i = 0; i < 5; ++i) {
    const double sd = std::sqrt(std::max(0.0, p(i, i)));
    const bool inertia = i < 3;
    const double bound = inertia ? kInertiaSd * std::abs(theta[i]) : kFrictionSd * m.torque_noise_nm[i - 3];
    if (!(sd <= bound)) {
      std::snprintf(b, sizeof b, "sd(theta%d) %.3g %s above %.3g (%s)", i + 1, sd, inertia ? "kg*m^2" : "N*m", bound,
                    inertia ? "5 % of theta" : "half the joint's torque noise");
      return verdict();
    }
  }
  return {true, "converged"};
}

}  // namespace foresight::estimator
