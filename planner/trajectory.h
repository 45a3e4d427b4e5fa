// Reference trajectories made of constant-velocity segments (thesis figure 6.7, docs/design.md §5).
// Pure: no DDS, no clock.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "config.pb.h"

namespace foresight::planner {

using Vec2 = Eigen::Vector2d;

// One sample of the reference: tip position (m), velocity (m/s), requested normal force (N).
struct RefSample {
  Vec2 pos_m = Vec2::Zero();
  Vec2 vel_m_s = Vec2::Zero();
  double force_n = 0.0;
};

// A piecewise constant-velocity trajectory; immutable after construction.
class Trajectory {
 public:
  // Builds the segments of a validated scenario (see validate(Scenario)).
  explicit Trajectory(const config::Scenario& s);
  // Reference at time t_s (held at the last point after the end).
  RefSample at(double t_s) const;
  // Whether the scenario expects contact at t_s (force biasing is off while true).
  bool contact_expected(double t_s) const;
  // Time at which the last segment ends, s.
  double duration_s() const { return seg_.empty() ? 0.0 : seg_.back().t1_s; }
  // Fills out[0..n) with the reference at t0_s + i·dt_s.
  void sample(double t0_s, double dt_s, int n, RefSample* out) const;

 private:
  struct Seg {
    double t0_s, t1_s;
    Vec2 from_m, to_m;
    double force_n, force_step_s;
    bool contact;
  };
  const Seg* find(double t_s) const;
  std::vector<Seg> seg_;
};

}  // namespace foresight::planner
