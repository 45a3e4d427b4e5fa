// Frictional unilateral contact of the ball tip with the flat wall x = x_wall_m, normal n = (-1, 0)
// (eq 6.5-6.10, 2.26, 2.31, 2.32), written once as templates over the scalar for the sim plant and
// every controller's model (predictors, NLP): the controllers' belief about the wall is a
// ContactParams too (mpc::WallModel). Sign convention (docs/design.md §3): d > 0 is penetration;
// P >= 0 is the normal load; the force the tip applies TO the wall is (+P, F_t) with +x pushing into
// the wall.
#pragma once

#include <cmath>

#include "arm.h"
#include "config.pb.h"
#include "dual.h"

namespace foresight::plant {

// The wall and its contact law, taken once from an EnvironmentConfig (units in the field names): the
// sim plant's truth, or a controller's belief.
struct ContactParams {
  double x_wall_m = 0.40;                  // wall plane x = x_wall_m
  double radius_m = 0.01;                  // R, the ball tip's radius
  double stiffness_n_m = 5.0e4;            // K
  double restitution = 0.5;                // e (e_max of eq 2.32)
  double mu_kinetic = 0.2;
  double mu_static = 0.2;
  config::ContactLaw law = config::RESTITUTION;
  double unload_band_m_s = 0.002;          // ḋ band of the loading/unloading blend
  double restitution_min = 0.0;            // eq 2.32 e_min
  double restitution_critical_speed_m_s = 0.0;  // eq 2.32 v_c
  double restitution_half_speed_m_s = 0.5; // speed at which e is half-way from e_max to e_min
  double restitution_exponent = 2.0;       // eq 2.32 p
  double smooth_width_m = 2.0e-4;          // eq 2.26 ε
  double smooth_exponent = 2.0;            // eq 2.26 δ
  double surface_stick_band_m_s = 1.0e-4;  // |ẏ| below this may stick
};

// Parameters from the configuration (0 exponents mean 2).
ContactParams contact_params(const config::EnvironmentConfig& env);

// Penetration d = x_tip + R - x_wall (eq 6.7) for the tip's x, m; positive when the ball is pressed in.
template <class S>
S penetration(const ContactParams& c, const S& x_tip_m) {
  return x_tip_m + c.radius_m - c.x_wall_m;
}
// The same for a tip position (x, y), m.
inline double penetration(const ContactParams& c, const Vec2& tip_m) { return penetration(c, tip_m[0]); }

// Coefficient of restitution for an impact at normal speed v_imp >= 0 (eq 2.32 for the
// SPEED_RESTITUTION law, the constant e otherwise).
double restitution_at(const ContactParams& c, double impact_speed_m_s);

// Loading/unloading factor of the regularized eq 2.31: 1 while loading (ḋ >= 0), e once unloading
// faster than the band (ḋ <= -band), a C1 smoothstep between (so the switch cannot chatter).
template <class S>
S unload_factor(double e, const S& d_dot_m_s, double band_m_s) {
  if (value(d_dot_m_s) >= 0.0) return S(1.0);
  if (!(band_m_s > 0.0) || value(d_dot_m_s) <= -band_m_s) return S(e);
  const S u = -d_dot_m_s / band_m_s;  // 0 .. 1 across the band
  const S s = u * u * (3.0 - 2.0 * u);  // C1 smoothstep
  return 1.0 - (1.0 - e) * s;
}

// Stiffness factor of eq 2.26's smoothed onset, 1 − exp(−(d/ε)^δ), for d > 0.
template <class S>
S smooth_onset(const ContactParams& c, const S& d_m) {
  using std::exp;
  using std::pow;
  return 1.0 - exp(-pow(d_m / c.smooth_width_m, c.smooth_exponent));
}

// Normal load P >= 0 (N) the wall exerts for penetration d (m) and penetration rate ḋ (m/s):
// K·d loading, e·K·d unloading (eq 2.31/5.15), with the smoothed onset of eq 2.26 for the SMOOTH
// law; 0 for d <= 0. `e` is the episode's restitution (restitution_at of the impact speed).
template <class S>
S normal_load(const ContactParams& c, const S& d_m, const S& d_dot_m_s, double e) {
  if (!(value(d_m) > 0.0)) return S(0.0);
  S k(c.stiffness_n_m);
  if (c.law == config::SMOOTH && c.smooth_width_m > 0.0) k = k * smooth_onset(c, d_m);
  return unload_factor(e, d_dot_m_s, c.unload_band_m_s) * k * d_m;  // eq 2.31 (regularized)
}

// The normal load a predictor sees at tip position x (m) and normal tip speed ẋ = ḋ (m/s), with
// the wall's own restitution e, N.
template <class S>
S tip_normal_load(const ContactParams& c, const S& x_tip_m, const S& vx_tip_m_s) {
  return normal_load(c, penetration(c, x_tip_m), vx_tip_m_s, c.restitution);
}

// normal_load in double (as the plant evaluates it).
double normal_force(const ContactParams& c, double d_m, double d_dot_m_s, double e);
// Same, straight from the configuration (e from the impact speed for SPEED_RESTITUTION).
double normal_force(const config::EnvironmentConfig& env, double d_m, double d_dot_m_s, double impact_speed_m_s);

// Kinetic surface friction of eq 6.9 on a tip sliding in direction dir = ±1: the tangential force
// the wall applies to the tip, −μk·P·dir, N.
template <class S>
S kinetic_surface_friction(const ContactParams& c, const S& p_n, double dir) {
  return -c.mu_kinetic * p_n * dir;
}

// Kinetic surface friction regularized over a tangential speed band (the predictors'): viscous
// −μk·P·v/band inside |v| < band, −μk·P·sgn(v) outside (continuous, a kink at ±band), N.
template <class S>
S banded_surface_friction(const ContactParams& c, const S& p_n, const S& v_t_m_s, double band_m_s) {
  const S lim = c.mu_kinetic * p_n;
  if (std::abs(value(v_t_m_s)) < band_m_s) return (-1.0 / band_m_s) * (lim * v_t_m_s);
  return value(v_t_m_s) > 0 ? -lim : lim;
}

// Kinetic surface friction regularized smoothly (C∞, for the NLP): −μk·P·tanh(v/band), N.
template <class S>
S smooth_surface_friction(const ContactParams& c, const S& p_n, const S& v_t_m_s, double band_m_s) {
  using std::tanh;
  return -(c.mu_kinetic * p_n) * tanh(v_t_m_s / band_m_s);
}

// Equivalent tangential force of eq 6.10, N: [J^{-T}(τ - τ_f - N(q, q̇))]_y, the static tangential
// push of the arm on the wall (inertia neglected, as in the thesis), from the arm's terms at (q, q̇)
// and τ - τ_f. 0 at a kinematic singularity.
double equivalent_tangential_force(const ArmTerms<double>& t, const Vec2& tau_minus_friction_nm);
// Same from the state.
double equivalent_tangential_force(const ArmParams& p, const Vec2& q_rad, const Vec2& qd_rad_s,
                                   const Vec2& tau_minus_friction_nm);

// Static surface friction model of eq 6.9 for predictors: the tangential force the wall applies to
// the tip, N. Sliding (|ẏ| >= band): -μk·P·sgn(ẏ); sticking: -F_eq while |F_eq| < μs·P, else
// -μs·P·sgn(F_eq). (The plant itself enforces sticking as a constraint, see plant.h.)
double surface_friction(const ContactParams& c, double p_n, double y_dot_m_s, double f_eq_n);

}  // namespace foresight::plant
