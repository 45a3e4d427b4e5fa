// Test fixture: synthetic data from known θ. A rigid two-link arm (plant/arm.h with θ1..θ3) with
// smooth kinetic Coulomb friction θ4, θ5, a held torque command (optionally through a first-order
// amplifier) and quantized encoders, under joint-space PD plus inverse-dynamics feed-forward on a
// multi-sine reference. RK4 at 0.1 ms inside each 1 ms control period.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <numbers>

#include "plant/arm.h"

namespace foresight::estimator::testing {

using Vec2 = Eigen::Vector2d;
using Vec5 = Eigen::Matrix<double, 5, 1>;

// Known parameters: nominal θ and the plant's friction levels.
inline Vec5 truth() {
  Vec5 t;
  t << 0.833, 0.1084, 0.1156, 4.386, 0.01492;
  return t;
}

struct ArmSim {
  Vec5 theta = truth();
  double period_s = 1e-3;
  int substeps = 10;
  double friction_band_rad_s = 1e-3;  // tanh smoothing of sgn(q̇)
  double actuator_hz = 0.0;           // 0: the held command acts directly
  double counts[2] = {640000.0, 409600.0};
  Vec2 q = Vec2(0.3, 1.6), qd = Vec2::Zero(), tau_act = Vec2::Zero();
  double t_s = 0.0;

  plant::ArmParams params() const {
    plant::ArmParams p;
    p.theta1_kgm2 = theta[0];
    p.theta2_kgm2 = theta[1];
    p.theta3_kgm2 = theta[2];
    return p;
  }
  Vec2 accel(const Vec2& qq, const Vec2& vv, const Vec2& tau) const {
    const plant::ArmParams p = params();
    const Vec2 fr(theta[3] * std::tanh(vv[0] / friction_band_rad_s), theta[4] * std::tanh(vv[1] / friction_band_rad_s));
    return plant::mass_matrix(p, qq).ldlt().solve(tau - plant::coriolis(p, qq, vv) - fr);
  }
  // Advances one period under the held command u.
  void step(const Vec2& u) {
    const double h = period_s / substeps;
    const double a = actuator_hz > 0 ? std::exp(-2.0 * std::numbers::pi * actuator_hz * h) : 0.0;
    for (int i = 0; i < substeps; ++i) {
      // The amplifier output is held over a sub-step (midpoint value) — fine at 0.1 ms.
      const Vec2 tau_next = actuator_hz > 0 ? Vec2(a * tau_act + (1 - a) * u) : u;
      const Vec2 tau = actuator_hz > 0 ? Vec2(0.5 * (tau_act + tau_next)) : u;
      tau_act = tau_next;
      const Vec2 k1v = accel(q, qd, tau), k1q = qd;
      const Vec2 k2v = accel(q + 0.5 * h * k1q, qd + 0.5 * h * k1v, tau), k2q = qd + 0.5 * h * k1v;
      const Vec2 k3v = accel(q + 0.5 * h * k2q, qd + 0.5 * h * k2v, tau), k3q = qd + 0.5 * h * k2v;
      const Vec2 k4v = accel(q + h * k3q, qd + h * k3v, tau), k4q = qd + h * k3v;
      q += h / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q);
      qd += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    t_s += period_s;
  }
  // Encoder reading.
  Vec2 q_meas() const {
    Vec2 m;
    for (int j = 0; j < 2; ++j) {
      const double c = 2.0 * std::numbers::pi / counts[j];
      m[j] = c * std::round(q[j] / c);
    }
    return m;
  }
};

// Multi-sine joint reference q_d(t) with velocities and accelerations; offsets keep both joints
// moving most of the time.
struct JointReference {
  Vec2 q0 = Vec2(0.3, 1.6);
  double amp[2][3] = {{0.35, 0.15, 0.05}, {0.5, 0.2, 0.08}};
  double f_hz[2][3] = {{0.37, 1.1, 2.3}, {0.53, 1.3, 2.9}};
  double scale = 1.0;  // 0: no sines
  Vec2 w = Vec2::Zero();  // constant joint speed added, rad/s
  void at(double t, Vec2* qd_ref, Vec2* vd, Vec2* ad) const {
    for (int j = 0; j < 2; ++j) {
      double p = q0[j] + w[j] * t, v = w[j], a = 0;
      for (int i = 0; i < 3; ++i) {
        const double om = 2.0 * std::numbers::pi * f_hz[j][i];
        p += scale * amp[j][i] * std::sin(om * t + 0.7 * i);
        v += scale * amp[j][i] * om * std::cos(om * t + 0.7 * i);
        a -= scale * amp[j][i] * om * om * std::sin(om * t + 0.7 * i);
      }
      (*qd_ref)[j] = p;
      (*vd)[j] = v;
      (*ad)[j] = a;
    }
  }
};

// Joint-space PD plus inverse-dynamics feed-forward with the true θ (eq 6.13 as a model).
inline Vec2 track(const ArmSim& s, const JointReference& r, const Vec2& q_meas, const Vec2& qd_est) {
  Vec2 p, v, a;
  r.at(s.t_s, &p, &v, &a);
  const Vec2 ff = plant::regressor(p, v, a) * s.theta;
  return ff + Vec2(400.0, 40.0).cwiseProduct(p - q_meas) + Vec2(40.0, 4.0).cwiseProduct(v - qd_est);
}

}  // namespace foresight::estimator::testing
