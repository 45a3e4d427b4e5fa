#include "arm.h"

#include <cmath>

namespace foresight::plant {

ArmParams arm_params(const config::ArmConfig& a) {
  ArmParams p;
  p.l1_m = a.l1_m();
  p.l2_m = a.l2_m();
  p.theta1_kgm2 = a.m1_kg() * a.r1_m() * a.r1_m() + a.m2_kg() * (a.l1_m() * a.l1_m() + a.r2_m() * a.r2_m()) +
                  a.i1_kgm2() + a.i2_kgm2();
  p.theta2_kgm2 = a.m2_kg() * a.r2_m() * a.r2_m() + a.i2_kgm2();
  p.theta3_kgm2 = a.m2_kg() * a.l1_m() * a.r2_m();
  return p;
}

ArmParams arm_params(const config::ArmConfig& a, double theta1, double theta2, double theta3) {
  ArmParams p;
  p.l1_m = a.l1_m();
  p.l2_m = a.l2_m();
  p.theta1_kgm2 = theta1;
  p.theta2_kgm2 = theta2;
  p.theta3_kgm2 = theta3;
  return p;
}

// The single quantities are the template's terms (plant/arm.h): the equations are not repeated.
Vec2 forward_kinematics(const ArmParams& p, const Vec2& q) {
  ArmTerms<double> t;
  arm_geometry(p, q[0], q[1], &t);
  return tip_position(t);
}

Mat2 jacobian(const ArmParams& p, const Vec2& q) {
  ArmTerms<double> t;
  arm_geometry(p, q[0], q[1], &t);
  return jacobian(t);
}

Vec2 jacobian_dot_qd(const ArmParams& p, const Vec2& q, const Vec2& qd) {
  ArmTerms<double> t;
  arm_geometry(p, q[0], q[1], &t);
  arm_jacobian_dot(p, qd[0], qd[1], &t);
  return jacobian_dot_qd(t);
}

Mat2 mass_matrix(const ArmParams& p, const Vec2& q) {
  ArmTerms<double> t;
  arm_inertia(p, q[1], &t);
  return mass_matrix(t);
}

Vec2 coriolis(const ArmParams& p, const Vec2& q, const Vec2& qd) {
  ArmTerms<double> t;
  arm_coriolis(p, q[1], qd[0], qd[1], &t);
  return coriolis(t);
}

double kinetic_energy(const ArmParams& p, const Vec2& q, const Vec2& qd) {
  return 0.5 * qd.dot(mass_matrix(p, q) * qd);
}

bool inverse_kinematics(const ArmParams& p, const Vec2& tip, Vec2* q) {
  const double r2 = tip.squaredNorm();
  const double c2 = (r2 - p.l1_m * p.l1_m - p.l2_m * p.l2_m) / (2.0 * p.l1_m * p.l2_m);
  if (c2 < -1.0 || c2 > 1.0) return false;
  const double q2 = std::acos(c2);
  const double q1 = std::atan2(tip[1], tip[0]) - std::atan2(p.l2_m * std::sin(q2), p.l1_m + p.l2_m * c2);
  *q = {q1, q2};
  return true;
}

namespace {
double sgn(double v) { return (v > 0) - (v < 0); }
}  // namespace

Eigen::Matrix<double, 2, 5> regressor(const Vec2& q, const Vec2& qd, const Vec2& qdd) {  // eq 6.13
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  Eigen::Matrix<double, 2, 5> phi;
  phi << qdd[0], qdd[1], (2.0 * qdd[0] + qdd[1]) * c2 - (2.0 * qd[0] * qd[1] + qd[1] * qd[1]) * s2, sgn(qd[0]), 0.0,
      0.0, qdd[0] + qdd[1], qdd[0] * c2 + qd[0] * qd[0] * s2, 0.0, sgn(qd[1]);
  return phi;
}

}  // namespace foresight::plant
