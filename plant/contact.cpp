#include "contact.h"

#include <cmath>

namespace foresight::plant {

ContactParams contact_params(const config::EnvironmentConfig& env) {
  ContactParams c;
  c.x_wall_m = env.wall_x_m();
  c.radius_m = env.tip_radius_m();
  c.stiffness_n_m = env.stiffness_n_m();
  c.restitution = env.restitution();
  c.mu_kinetic = env.mu_kinetic();
  c.mu_static = env.mu_static();
  c.law = env.law();
  c.unload_band_m_s = env.unload_band_m_s();
  c.restitution_min = env.restitution_min();
  c.restitution_critical_speed_m_s = env.restitution_critical_speed_m_s();
  c.restitution_half_speed_m_s = env.restitution_speed_m_s();
  c.restitution_exponent = env.restitution_exponent();
  c.smooth_width_m = env.smooth_width_m();
  c.smooth_exponent = env.smooth_exponent();
  c.surface_stick_band_m_s = env.surface_stick_band_m_s();
  return c;
}

double restitution_at(const ContactParams& c, double v_imp) {
  if (c.law != config::SPEED_RESTITUTION) return c.restitution;
  const double vc = c.restitution_critical_speed_m_s;
  if (v_imp <= vc) return c.restitution;
  // eq 2.32 with β chosen so that e(v_half) is half-way between e_max and e_min.
  const double span = c.restitution_half_speed_m_s - vc;
  if (!(span > 0)) return c.restitution_min;
  const double u = (v_imp - vc) / span;
  return c.restitution_min +
         (c.restitution - c.restitution_min) * std::exp(-std::log(2.0) * std::pow(u, c.restitution_exponent));
}

double normal_force(const ContactParams& c, double d, double d_dot, double e) { return normal_load(c, d, d_dot, e); }

double normal_force(const config::EnvironmentConfig& env, double d, double d_dot, double v_imp) {
  const ContactParams c = contact_params(env);
  return normal_force(c, d, d_dot, restitution_at(c, v_imp));
}

double equivalent_tangential_force(const ArmTerms<double>& t, const Vec2& tau_net) {
  const double det = t.J[0][0] * t.J[1][1] - t.J[0][1] * t.J[1][0];
  if (std::abs(det) < 1e-12) return 0.0;
  const Vec2 rhs = tau_net - coriolis(t);  // eq 6.10, G = 0
  // F = J^{-T} rhs; y component by Cramer's rule on Jᵀ F = rhs.
  return (t.J[0][0] * rhs[1] - t.J[0][1] * rhs[0]) / det;
}

double equivalent_tangential_force(const ArmParams& p, const Vec2& q, const Vec2& qd, const Vec2& tau_net) {
  return equivalent_tangential_force(arm_terms(p, q, qd), tau_net);
}

double surface_friction(const ContactParams& c, double p_n, double y_dot, double f_eq) {
  if (!(p_n > 0.0)) return 0.0;
  if (std::abs(y_dot) >= c.surface_stick_band_m_s) return -c.mu_kinetic * p_n * (y_dot > 0 ? 1.0 : -1.0);
  if (std::abs(f_eq) < c.mu_static * p_n) return -f_eq;
  return -c.mu_static * p_n * (f_eq > 0 ? 1.0 : -1.0);
}

}  // namespace foresight::plant
