// Rigid two-link planar arm, horizontal (G = 0): kinematics and dynamics of eq 6.1 with the
// thesis's misprints corrected (docs/design.md §3). The equations are written once, here, as
// templates over the scalar (double for the plant and the predictors' costs, the dual numbers of
// plant/dual.h for the predictors' and the NLP's derivatives); every consumer evaluates them once
// per state into an ArmTerms and reads what it needs there. Pure functions; no allocation.
#pragma once

#include <Eigen/Core>

#include <cmath>

#include "config.pb.h"

namespace foresight::plant {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

// Dynamic parameters in the grouped form of eq 6.12: θ1..θ3 in kg·m², plus link lengths in m.
struct ArmParams {
  double l1_m = 0.2195;
  double l2_m = 0.271;
  double theta1_kgm2 = 0.833;   // m1 r1² + m2 (l1² + r2²) + I1 + I2
  double theta2_kgm2 = 0.1084;  // m2 r2² + I2
  double theta3_kgm2 = 0.1156;  // m2 l1 r2
};

// Grouped parameters from the physical ones of Table 6.1.
ArmParams arm_params(const config::ArmConfig& a);
// Grouped parameters with θ1..θ3 given (identified values), lengths from `a`.
ArmParams arm_params(const config::ArmConfig& a, double theta1, double theta2, double theta3);

// Everything one evaluation of the arm at a joint state computes (the model's data, as MuJoCo's
// mjData): arm_kinematics fills the position terms (geometry and inertia), arm_terms every term.
// A field the called functions do not fill keeps its value.
template <class S>
struct ArmTerms {
  S s1{}, c1{}, s2{}, c2{}, s12{}, c12{};  // sin, cos of q1, q2 and q1 + q2
  S tip[2]{};        // tip position (x, y) in the base frame, m
  S J[2][2]{};       // planar Jacobian d(x, y)/dq, m/rad
  S M[2][2]{};       // joint-space inertia M(q), kg·m²
  S M_det{};         // det M, kg²·m⁴
  S M_inv[2][2]{};   // M(q)⁻¹, 1/(kg·m²) (arm_terms, arm_inverse_inertia)
  S tip_vel[2]{};    // J q̇, m/s (arm_terms only)
  S N[2]{};          // Coriolis and centrifugal torques N(q, q̇), N·m (arm_terms only)
  S Jdot_qd[2]{};    // J̇ q̇, m/s² (arm_terms only)
};

// The pieces below take the trigonometric values they need (sin_cos: s1, c1, s12, c12; inertia: c2;
// coriolis: s2) so that an evaluation computes each once, side by side (which lets the compiler
// pair sin and cos of one angle into one call).

// Geometry from s1, c1 (of q1) and s12, c12 (of q1 + q2): the tip and J (docs/design.md §3).
template <class S>
void arm_geometry_from(const ArmParams& p, const S& s1, const S& c1, const S& s12, const S& c12, ArmTerms<S>* t) {
  t->s1 = s1;
  t->c1 = c1;
  t->s12 = s12;
  t->c12 = c12;
  t->tip[0] = p.l1_m * c1 + p.l2_m * c12;
  t->tip[1] = p.l1_m * s1 + p.l2_m * s12;
  t->J[0][0] = -p.l1_m * s1 - p.l2_m * s12;
  t->J[0][1] = -p.l2_m * s12;
  t->J[1][0] = p.l1_m * c1 + p.l2_m * c12;
  t->J[1][1] = p.l2_m * c12;
}

// Inertia from c2 = cos q2: M(q) (eq 6.1 with θ1 corrected) and det M.
template <class S>
void arm_inertia_from(const ArmParams& p, const S& c2, ArmTerms<S>* t) {
  t->c2 = c2;
  const S m00 = p.theta1_kgm2 + 2.0 * p.theta3_kgm2 * c2, m01 = p.theta2_kgm2 + p.theta3_kgm2 * c2;
  const S m11(p.theta2_kgm2);
  t->M[0][0] = m00;
  t->M[0][1] = m01;
  t->M[1][0] = m01;
  t->M[1][1] = m11;
  t->M_det = m00 * m11 - m01 * m01;
}

// M⁻¹ (cofactors over det M), after the inertia.
template <class S>
void arm_inverse_inertia(ArmTerms<S>* t) {
  t->M_inv[0][0] = t->M[1][1] / t->M_det;
  t->M_inv[0][1] = -t->M[0][1] / t->M_det;
  t->M_inv[1][0] = -t->M[0][1] / t->M_det;
  t->M_inv[1][1] = t->M[0][0] / t->M_det;
}

// Coriolis and centrifugal torques from s2 = sin q2 at (q̇1, q̇2): N = (−θ3 s2 (2 q̇1 q̇2 + q̇2²),
// θ3 s2 q̇1²) (eq 6.1 corrected).
template <class S>
void arm_coriolis_from(const ArmParams& p, const S& s2, const S& qd1, const S& qd2, ArmTerms<S>* t) {
  t->s2 = s2;
  t->N[0] = -p.theta3_kgm2 * s2 * (2.0 * qd1 * qd2 + qd2 * qd2);
  t->N[1] = p.theta3_kgm2 * s2 * qd1 * qd1;
}

// Tip velocity J q̇ at q̇ = (q̇1, q̇2), after the geometry.
template <class S>
void arm_velocity(const S& qd1, const S& qd2, ArmTerms<S>* t) {
  t->tip_vel[0] = t->J[0][0] * qd1 + t->J[0][1] * qd2;
  t->tip_vel[1] = t->J[1][0] * qd1 + t->J[1][1] * qd2;
}

// J̇ q̇ at q̇ = (q̇1, q̇2), after the geometry.
template <class S>
void arm_jacobian_dot(const ArmParams& p, const S& qd1, const S& qd2, ArmTerms<S>* t) {
  const S w1 = qd1, w12 = qd1 + qd2;
  t->Jdot_qd[0] = -p.l1_m * t->c1 * w1 * w1 - p.l2_m * t->c12 * w12 * w12;
  t->Jdot_qd[1] = -p.l1_m * t->s1 * w1 * w1 - p.l2_m * t->s12 * w12 * w12;
}

// Geometry at q = (q1, q2) rad: the tip and J.
template <class S>
void arm_geometry(const ArmParams& p, const S& q1, const S& q2, ArmTerms<S>* t) {
  using std::cos;
  using std::sin;
  const S s1 = sin(q1), c1 = cos(q1);
  const S q12 = q1 + q2;
  const S s12 = sin(q12), c12 = cos(q12);
  arm_geometry_from(p, s1, c1, s12, c12, t);
}

// Inertia at the elbow angle q2 rad: M and det M (M⁻¹: arm_inverse_inertia, or solve_inertia).
template <class S>
void arm_inertia(const ArmParams& p, const S& q2, ArmTerms<S>* t) {
  using std::cos;
  arm_inertia_from(p, S(cos(q2)), t);
}

// Coriolis and centrifugal torques at (q2, q̇1, q̇2).
template <class S>
void arm_coriolis(const ArmParams& p, const S& q2, const S& qd1, const S& qd2, ArmTerms<S>* t) {
  using std::sin;
  arm_coriolis_from(p, S(sin(q2)), qd1, qd2, t);
}

// Position terms at q: geometry and inertia (M, det M; not M⁻¹).
template <class S>
void arm_kinematics(const ArmParams& p, const S& q1, const S& q2, ArmTerms<S>* t) {
  arm_geometry(p, q1, q2, t);
  arm_inertia(p, q2, t);
}

// Every term at (q, q̇) = (q1, q2, q̇1, q̇2), M⁻¹ and J̇ q̇ included.
template <class S>
void arm_terms(const ArmParams& p, const S& q1, const S& q2, const S& qd1, const S& qd2, ArmTerms<S>* t) {
  using std::cos;
  using std::sin;
  const S s1 = sin(q1), c1 = cos(q1), s2 = sin(q2), c2 = cos(q2);
  const S q12 = q1 + q2;
  const S s12 = sin(q12), c12 = cos(q12);
  arm_geometry_from(p, s1, c1, s12, c12, t);
  arm_inertia_from(p, c2, t);
  arm_inverse_inertia(t);
  arm_coriolis_from(p, s2, qd1, qd2, t);
  arm_velocity(qd1, qd2, t);
  arm_jacobian_dot(p, qd1, qd2, t);
}

// a = M⁻¹ r (joint accelerations for the net torque r) by Cramer's rule on M and det M.
template <class S>
void solve_inertia(const ArmTerms<S>& t, const S r[2], S a[2]) {
  a[0] = (t.M[1][1] * r[0] - t.M[0][1] * r[1]) / t.M_det;
  a[1] = (t.M[0][0] * r[1] - t.M[1][0] * r[0]) / t.M_det;
}

// Operational-space inverse inertia M_x⁻¹ = J M⁻¹ Jᵀ at the terms' q (J adj(M) Jᵀ / det M), 1/kg
// (eq 5.58).
template <class S>
void op_space_inverse_inertia(const ArmTerms<S>& t, S out[2][2]) {
  const S adj[2][2] = {{t.M[1][1], -t.M[0][1]}, {-t.M[1][0], t.M[0][0]}};
  S ja[2][2];  // J adj(M)
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) ja[r][c] = t.J[r][0] * adj[0][c] + t.J[r][1] * adj[1][c];
  const S inv_det = 1.0 / t.M_det;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) out[r][c] = (ja[r][0] * t.J[c][0] + ja[r][1] * t.J[c][1]) * inv_det;
}

// The terms of a double evaluation as Eigen objects (for the double consumers).
inline Vec2 tip_position(const ArmTerms<double>& t) { return {t.tip[0], t.tip[1]}; }
inline Vec2 tip_velocity(const ArmTerms<double>& t) { return {t.tip_vel[0], t.tip_vel[1]}; }
inline Mat2 jacobian(const ArmTerms<double>& t) { return (Mat2() << t.J[0][0], t.J[0][1], t.J[1][0], t.J[1][1]).finished(); }
inline Mat2 mass_matrix(const ArmTerms<double>& t) { return (Mat2() << t.M[0][0], t.M[0][1], t.M[1][0], t.M[1][1]).finished(); }
inline Mat2 inverse_mass_matrix(const ArmTerms<double>& t) {
  return (Mat2() << t.M_inv[0][0], t.M_inv[0][1], t.M_inv[1][0], t.M_inv[1][1]).finished();
}
inline Vec2 coriolis(const ArmTerms<double>& t) { return {t.N[0], t.N[1]}; }
inline Vec2 jacobian_dot_qd(const ArmTerms<double>& t) { return {t.Jdot_qd[0], t.Jdot_qd[1]}; }
inline Mat2 op_space_inverse_inertia(const ArmTerms<double>& t) {
  double o[2][2];
  op_space_inverse_inertia(t, o);
  return (Mat2() << o[0][0], o[0][1], o[1][0], o[1][1]).finished();
}

// The arm's terms at (q, q̇) in double.
inline ArmTerms<double> arm_terms(const ArmParams& p, const Vec2& q_rad, const Vec2& qd_rad_s) {
  ArmTerms<double> t;
  arm_terms(p, q_rad[0], q_rad[1], qd_rad_s[0], qd_rad_s[1], &t);
  return t;
}
// The arm's position terms at q in double.
inline ArmTerms<double> arm_kinematics(const ArmParams& p, const Vec2& q_rad) {
  ArmTerms<double> t;
  arm_kinematics(p, q_rad[0], q_rad[1], &t);
  return t;
}

// Single quantities (each one evaluation of the terms above; a consumer that needs several
// evaluates the terms once instead).
// Tip position (x, y) in the base frame, m.
Vec2 forward_kinematics(const ArmParams& p, const Vec2& q_rad);
// Planar Jacobian d(x, y)/dq, m/rad.
Mat2 jacobian(const ArmParams& p, const Vec2& q_rad);
// Time derivative of the Jacobian times q̇ (J̇ q̇), m/s².
Vec2 jacobian_dot_qd(const ArmParams& p, const Vec2& q_rad, const Vec2& qd_rad_s);
// Joint-space inertia matrix M(q), kg·m².
Mat2 mass_matrix(const ArmParams& p, const Vec2& q_rad);
// Coriolis and centrifugal torques N(q, q̇), N·m.
Vec2 coriolis(const ArmParams& p, const Vec2& q_rad, const Vec2& qd_rad_s);
// Kinetic energy ½ q̇ᵀ M q̇, J.
double kinetic_energy(const ArmParams& p, const Vec2& q_rad, const Vec2& qd_rad_s);
// Joint angles for a tip position, elbow angle positive (q2 > 0); false if unreachable.
bool inverse_kinematics(const ArmParams& p, const Vec2& tip_m, Vec2* q_rad);

// Regressor Φ of eq 6.13 (corrected): τ = Φ θ with θ = (θ1, θ2, θ3, τk1, τk2).
Eigen::Matrix<double, 2, 5> regressor(const Vec2& q_rad, const Vec2& qd_rad_s, const Vec2& qdd_rad_s2);

}  // namespace foresight::plant
