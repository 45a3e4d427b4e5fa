// Helpers shared by the plant tests: quiet configurations and small runners.
#pragma once

#include <Eigen/LU>
#include <vector>

#include "plant/plant_config.h"
#include "plant.h"

namespace foresight::plant::testing {

// Default plant with every sensor and actuator effect off (true torques, true measurements).
inline config::PlantConfig quiet_config() {
  config::PlantConfig c = default_plant();
  c.mutable_actuators()->set_enabled(false);
  c.mutable_encoders()->set_enabled(false);
  c.mutable_force_sensor()->set_enabled(false);
  c.mutable_force_sensor()->set_platform_modes(false);
  return c;
}

// Sets both joints' kinetic and static friction levels, N·m.
inline void set_friction(config::PlantConfig* c, double k1, double s1, double k2, double s2) {
  auto* f = c->mutable_friction();
  f->clear_kinetic_nm();
  f->add_kinetic_nm(k1);
  f->add_kinetic_nm(k2);
  f->clear_static_nm();
  f->add_static_nm(s1);
  f->add_static_nm(s2);
}

// Joint angles (elbow positive) for a tip position; fails the test's expectations if unreachable.
inline Vec2 ik(const PlantModel& m, const Vec2& tip) {
  Vec2 q = Vec2::Zero();
  inverse_kinematics(m.arm, tip, &q);
  return q;
}

// Runs n control periods under a constant torque and returns every period's outputs.
inline std::vector<PlantOutputs> run(const PlantModel& m, PlantData* d, const Vec2& tau, int n) {
  std::vector<PlantOutputs> out;
  out.reserve(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    step_control_period(m, d, tau);
    out.push_back(outputs(*d));
  }
  return out;
}

}  // namespace foresight::plant::testing
