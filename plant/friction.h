// Joint friction (eq 6.2-6.4 augmented Coulomb with stiction, eq 2.13 Stribeck, eq 2.14-2.15 LuGre,
// viscous): its parameters and its sliding law, written once as templates over the scalar for the
// sim plant and the controllers' smooth models (the NLP). The plant enforces sticking as a
// constraint (plant.h); a smooth model regularizes the sign of q̇ instead.
#pragma once

#include <Eigen/Core>

#include <cmath>

#include "config.pb.h"
#include "dual.h"

namespace foresight::plant {

// Joint friction parameters, per joint where a vector (units in the field names).
struct JointFrictionParams {
  config::FrictionModel model = config::COULOMB_STICTION;
  Eigen::Vector2d kinetic_nm = Eigen::Vector2d::Zero();        // τk
  Eigen::Vector2d static_nm = Eigen::Vector2d::Zero();         // τs
  Eigen::Vector2d viscous_nm_s_rad = Eigen::Vector2d::Zero();  // b
  double stick_band_rad_s = 1e-4;      // Karnopp band: |q̇| below this counts as zero
  double stribeck_speed_rad_s = 0.01;  // eq 2.13 v_s
  double stribeck_exponent = 2.0;      // eq 2.13 δ
  double lugre_sigma0_nm_rad = 1e4;    // eq 2.14 σ0
  double lugre_sigma1_nm_s_rad = 10.0; // eq 2.15 σ1
};

// Parameters from the configuration (model NONE: every level zero; a 0 exponent means 2).
JointFrictionParams joint_friction_params(const config::JointFrictionConfig& f);

// Whether the model has a Coulomb level with stiction (COULOMB_STICTION or STRIBECK).
inline bool coulomb_like(const JointFrictionParams& f) {
  return f.model == config::COULOMB_STICTION || f.model == config::STRIBECK;
}

// Stribeck excess of eq 2.13 at joint speed q̇: (τs − τk)·exp(−(|q̇|/v_s)^δ), N·m.
template <class S>
S stribeck_excess(const JointFrictionParams& f, int i, const S& qd_rad_s) {
  using std::abs;
  using std::exp;
  using std::pow;
  return (f.static_nm[i] - f.kinetic_nm[i]) * exp(-pow(abs(qd_rad_s) / f.stribeck_speed_rad_s, f.stribeck_exponent));
}

// Sliding friction level of joint i at speed q̇: τk, or the Stribeck curve τk + excess (eq 2.13), N·m.
template <class S>
S sliding_level(const JointFrictionParams& f, int i, const S& qd_rad_s) {
  S level(f.kinetic_nm[i]);
  if (f.model == config::STRIBECK) level = level + stribeck_excess(f, i, qd_rad_s);
  return level;
}

// Friction torque of joint i sliding in direction dir = ±1: level·dir + b·q̇ (eq 6.2), N·m.
template <class S>
S sliding_friction(const JointFrictionParams& f, int i, const S& qd_rad_s, double dir) {
  return sliding_level(f, i, qd_rad_s) * dir + f.viscous_nm_s_rad[i] * qd_rad_s;
}

// The joint friction regularized for a smooth model (C∞): the Coulomb level with the Stribeck
// excess (τk + (τs − τk)·exp(−(|q̇|/v_s)^δ), so that a joint near rest resists up to τs) times
// tanh(q̇/band) in place of sgn q̇, plus b·q̇, N·m. Every model but NONE is regularized so (LuGre as
// its steady state).
template <class S>
S smooth_joint_friction(const JointFrictionParams& f, int i, const S& qd_rad_s, double band_rad_s) {
  using std::tanh;
  if (f.model == config::NONE) return S(0.0);
  const S level = f.static_nm[i] > f.kinetic_nm[i] ? f.kinetic_nm[i] + stribeck_excess(f, i, qd_rad_s)
                                                   : S(f.kinetic_nm[i]);
  return level * tanh(qd_rad_s / band_rad_s) + f.viscous_nm_s_rad[i] * qd_rad_s;
}

}  // namespace foresight::plant
