#include "approach.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

#include "plant/arm.h"

namespace foresight::planner {

double unseen_wall_speed_m_s(double peak_n, double stiffness_n_m, double mass_kg, double lag_s) {
  const double per_speed = std::max(std::sqrt(stiffness_n_m * mass_kg), stiffness_n_m * lag_s);  // N per m/s
  return per_speed > 0 ? peak_n / per_speed : 0.0;
}

double normal_inertia_kg(const config::ArmConfig& arm, const double tip_m[2]) {
  const plant::ArmParams a = plant::arm_params(arm);
  plant::Vec2 q;
  if (!plant::inverse_kinematics(a, plant::Vec2(tip_m[0], tip_m[1]), &q))
    throw std::invalid_argument("the approach's touch point is out of the arm's reach");
  const plant::Mat2 j = plant::jacobian(a, q);
  const plant::Mat2 lambda_inv = j * plant::mass_matrix(a, q).inverse() * j.transpose();
  return 1.0 / lambda_inv(0, 0);  // n = (−1, 0): nᵀ Λ⁻¹ n = Λ⁻¹(0, 0)
}

ApproachGuard approach_guard(const config::PlannerConfig& p, const config::Scenario& s) {
  ApproachGuard g;
  const double u = s.wall_uncertainty_m();
  if (!(u > 0)) return g;
  // The smallest force the scenario asks for sets the goal (the largest force at most ratio × it).
  double force_n = 0.0;
  for (const auto& seg : s.segment())
    if (seg.force_n() > 0) force_n = force_n > 0 ? std::min(force_n, seg.force_n()) : seg.force_n();
  if (!(force_n > 0)) return g;
  const auto& a = p.approach();
  const auto& env = s.environment();
  const double touch = env.wall_x_m() - env.tip_radius_m();
  g.band_lo_m = touch - u;
  g.band_hi_m = touch + u;
  g.decel_m_s2 = a.decel_m_s2();
  // The inertia where the nearest wall would be met: the band's near edge, at the y where the
  // scenario's approach crosses it (the first segment whose x passes it; else the start's y).
  double y = s.start_m(1), x0 = s.start_m(0);
  for (const auto& seg : s.segment()) {
    if (seg.to_m_size() != 2) continue;
    const double x1 = seg.to_m(0), y1 = seg.to_m(1);
    if (x0 < g.band_lo_m && x1 >= g.band_lo_m) {
      y = y + (y1 - y) * (g.band_lo_m - x0) / (x1 - x0);
      break;
    }
    x0 = x1;
    y = y1;
  }
  const double tip[2] = {g.band_lo_m, y};
  g.speed_m_s = unseen_wall_speed_m_s(a.force_ratio() * force_n, env.stiffness_n_m(), normal_inertia_kg(a.arm(), tip),
                                      a.sensing_lag_s());
  return g;
}

}  // namespace foresight::planner
