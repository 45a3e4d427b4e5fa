// Frictional unilateral contact of the ball tip with the flat wall x = wall_x_m, normal n = (-1, 0)
// (eq 6.5-6.10, 2.26, 2.31, 2.32). Pure functions shared by the sim plant and the controllers'
// predictors. Sign convention (docs/design.md §3): d > 0 is penetration; P >= 0 is the normal load; the
// force the tip applies TO the wall is (+P, F_t) with +x pushing into the wall.
#pragma once

#include "arm.h"
#include "config.pb.h"

namespace foresight::plant {

// Contact-law parameters, taken once from an EnvironmentConfig (units in the field names).
struct ContactParams {
  double wall_x_m = 0.40;
  double tip_radius_m = 0.01;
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

// Penetration d = x_tip + R - x_wall (eq 6.7), m; positive when the ball is pressed into the wall.
double penetration(const ContactParams& c, const Vec2& tip_m);

// Coefficient of restitution for an impact at normal speed v_imp >= 0 (eq 2.32 for the
// SPEED_RESTITUTION law, the constant e otherwise).
double restitution_at(const ContactParams& c, double impact_speed_m_s);

// Loading/unloading factor of the regularized eq 2.31: 1 while loading (ḋ >= 0), e once unloading
// faster than the band (ḋ <= -band), a C1 smoothstep between (so the switch cannot chatter).
double unload_factor(double e, double d_dot_m_s, double band_m_s);

// Normal load P >= 0 (N) the wall exerts for penetration d (m) and penetration rate ḋ (m/s):
// K·d loading, e·K·d unloading (eq 2.31/5.15), with the smoothed onset of eq 2.26 for the SMOOTH
// law; 0 for d <= 0. `e` is the episode's restitution (restitution_at of the impact speed).
double normal_force(const ContactParams& c, double d_m, double d_dot_m_s, double e);
// Same, straight from the configuration (e from the impact speed for SPEED_RESTITUTION).
double normal_force(const config::EnvironmentConfig& env, double d_m, double d_dot_m_s, double impact_speed_m_s);

// Equivalent tangential force of eq 6.10, N: [J^{-T}(τ - τ_f - N(q, q̇))]_y, the static tangential
// push of the arm on the wall (inertia neglected, as in the thesis). 0 at a kinematic singularity.
double equivalent_tangential_force(const ArmParams& p, const Vec2& q_rad, const Vec2& qd_rad_s,
                                   const Vec2& tau_minus_friction_nm);

// Static surface friction model of eq 6.9 for predictors: the tangential force the wall applies to
// the tip, N. Sliding (|ẏ| >= band): -μk·P·sgn(ẏ); sticking: -F_eq while |F_eq| < μs·P, else
// -μs·P·sgn(F_eq). (The plant itself enforces sticking as a constraint, see plant.h.)
double surface_friction(const ContactParams& c, double p_n, double y_dot_m_s, double f_eq_n);

}  // namespace foresight::plant
