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

Vec2 forward_kinematics(const ArmParams& p, const Vec2& q) {
  const double q12 = q[0] + q[1];
  return {p.l1_m * std::cos(q[0]) + p.l2_m * std::cos(q12), p.l1_m * std::sin(q[0]) + p.l2_m * std::sin(q12)};
}

Mat2 jacobian(const ArmParams& p, const Vec2& q) {
  const double s1 = std::sin(q[0]), c1 = std::cos(q[0]);
  const double s12 = std::sin(q[0] + q[1]), c12 = std::cos(q[0] + q[1]);
  Mat2 j;
  j << -p.l1_m * s1 - p.l2_m * s12, -p.l2_m * s12,  //
      p.l1_m * c1 + p.l2_m * c12, p.l2_m * c12;
  return j;
}

Vec2 jacobian_dot_qd(const ArmParams& p, const Vec2& q, const Vec2& qd) {
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  const double c12 = std::cos(q[0] + q[1]), s12 = std::sin(q[0] + q[1]);
  const double w1 = qd[0], w12 = qd[0] + qd[1];
  return {-p.l1_m * c1 * w1 * w1 - p.l2_m * c12 * w12 * w12, -p.l1_m * s1 * w1 * w1 - p.l2_m * s12 * w12 * w12};
}

Mat2 mass_matrix(const ArmParams& p, const Vec2& q) {
  const double c2 = std::cos(q[1]);
  Mat2 m;
  m << p.theta1_kgm2 + 2.0 * p.theta3_kgm2 * c2, p.theta2_kgm2 + p.theta3_kgm2 * c2,  //
      p.theta2_kgm2 + p.theta3_kgm2 * c2, p.theta2_kgm2;
  return m;
}

Vec2 coriolis(const ArmParams& p, const Vec2& q, const Vec2& qd) {
  const double s2 = std::sin(q[1]);
  return {-p.theta3_kgm2 * s2 * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), p.theta3_kgm2 * s2 * qd[0] * qd[0]};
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
