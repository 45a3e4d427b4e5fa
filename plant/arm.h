// Rigid two-link planar arm, horizontal (G = 0): kinematics and dynamics of eq 6.1 with the
// thesis's misprints corrected (docs/design.md §3). Pure functions; no allocation.
#pragma once

#include <Eigen/Core>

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
