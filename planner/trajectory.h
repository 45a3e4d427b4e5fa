// Reference trajectories made of constant-velocity segments (thesis figure 6.7, docs/design.md §5),
// re-timed where a guarded approach slows them (approach.h). Pure: no DDS, no clock.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "approach.h"
#include "config.pb.h"

namespace foresight::planner {

using Vec2 = Eigen::Vector2d;

// One sample of the reference: tip position (m), velocity (m/s), requested normal force (N).
struct RefSample {
  Vec2 pos_m = Vec2::Zero();
  Vec2 vel_m_s = Vec2::Zero();
  double force_n = 0.0;
};

// A piecewise trajectory (constant velocity, and constant acceleration where a guard re-times an
// approach); immutable after construction.
class Trajectory {
 public:
  // Builds the segments of a validated scenario (see validate(Scenario)). With an active `guard`
  // a segment whose normal (+x) motion crosses the guard's band is re-timed: its speed slowed
  // (at guard.decel_m_s2) to the guard's normal speed inside the band and restored after it, and
  // every later segment and force step delayed by the time that takes.
  explicit Trajectory(const config::Scenario& s, const ApproachGuard& guard = ApproachGuard{});
  // Reference at time t_s (held at the last point after the end).
  RefSample at(double t_s) const;
  // Whether the scenario expects contact at t_s (force biasing is off while true).
  bool contact_expected(double t_s) const;
  // Time at which the last segment ends, s.
  double duration_s() const { return seg_.empty() ? 0.0 : seg_.back().t1_s; }
  // Time the guard added to the scenario, s (0 without one).
  double guard_delay_s() const { return delay_s_; }
  // Fills out[0..n) with the reference at t0_s + i·dt_s.
  void sample(double t0_s, double dt_s, int n, RefSample* out) const;

 private:
  struct Seg {
    double t0_s, t1_s;
    Vec2 from_m, to_m;
    double v0_m_s, v1_m_s;  // path speed at the segment's start and end (equal: constant velocity)
    double force_n, force_step_s;
    bool contact;
  };
  const Seg* find(double t_s) const;
  std::vector<Seg> seg_;
  double delay_s_ = 0.0;
};

// How long the planner of configuration `p` takes to run scenario `s`, its guarded approach
// included, s.
double planned_duration_s(const config::PlannerConfig& p, const config::Scenario& s);

}  // namespace foresight::planner
