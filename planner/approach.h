// The guarded approach (docs/controllers.md, "A wall the scenario is unsure of"): where a scenario
// declares its wall uncertain by ±u, the reference's normal speed inside the band
// x_touch ± u is bounded to a speed at which a wall met anywhere in it, unseen, is taken within the
// force goal, and the reference slows to it before the band. Pure: no DDS, no clock.
#pragma once

#include "config.pb.h"

namespace foresight::planner {

// The bound of one scenario's approach, from its wall belief and the planner's settings; inactive
// (speed_m_s ≤ 0) when the scenario is sure of its wall or asks for no force.
struct ApproachGuard {
  double band_lo_m = 0.0, band_hi_m = 0.0;  // the band of x where the wall may be met (ball centre), m
  double speed_m_s = 0.0;                   // largest normal speed inside it, m/s (≤ 0: no bound)
  double decel_m_s2 = 5.0;                  // slowing into and speeding out of the band, m/s²
  bool active() const { return speed_m_s > 0.0 && band_hi_m > band_lo_m; }
};

// Largest speed v at which an unseen wall of stiffness K (N/m), met by a tip of inertia m_x along
// its normal (kg), peaks at no more than `peak_n` (N), when the controller learns of the touch only
// after `lag_s` (s): the peak is at least the larger of the impact's v·√(K·m_x) and the push
// through the lag K·v·lag, so v = peak / max(√(K·m_x), K·lag).
double unseen_wall_speed_m_s(double peak_n, double stiffness_n_m, double mass_kg, double lag_s);

// The arm's inertia along the wall normal (−x) at tip position `tip_m` (m): 1 / (nᵀ J M⁻¹ Jᵀ n), kg.
// Throws std::invalid_argument if the tip is out of the arm's reach.
double normal_inertia_kg(const config::ArmConfig& arm, const double tip_m[2]);

// The guard a planner configuration puts on a scenario (its wall_uncertainty_m, its environment,
// its smallest force request, the arm of `p.approach`).
ApproachGuard approach_guard(const config::PlannerConfig& p, const config::Scenario& s);

}  // namespace foresight::planner
