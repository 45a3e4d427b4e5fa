// The planner's configuration beside it: the thesis scenario, the planner's defaults and the checks
// of Scenario and PlannerConfig.
#pragma once

#include "config.h"
#include "config.pb.h"
#include "plant/plant_config.h"

namespace foresight {

// The scenario of figure 6.7 (docs/design.md §5): hold, approach, 10 N hold with a force step, slide, retreat.
config::Scenario thesis_scenario();
// The full default of the planner: the thesis scenario, 161 samples of 0.5 ms ahead.
config::PlannerConfig default_planner();

// Checks a scenario (segments in time order, start, environment); throws ConfigError.
void validate(const config::Scenario& c, const ConfigSource* src);
// Checks a planner configuration (and its inline scenario); throws ConfigError.
void validate(const config::PlannerConfig& c, const ConfigSource* src);

// Checks a scenario against the arm it drives: validate() above, then the start and every target
// inside the annulus |l1 - l2| <= |p| <= l1 + l2 (m), the start clear of the wall (x + R < x_wall),
// every segment that neither requests force nor expects contact clear of it, and no target more
// than kMaxPressDepthM past the contact point. Throws ConfigError naming `src`'s file and line.
void validate(const config::Scenario& s, const config::ArmConfig& arm, const ConfigSource* src);
// Deepest commanded penetration a scenario may ask for past the contact point x_wall - R, m.
inline constexpr double kMaxPressDepthM = 0.02;

// Reads a scenario file: its segments replace the default's (a file without any is refused, never
// filled in from the thesis scenario); an empty file or a directory is refused; checked against
// `arm` as above. Throws ConfigError naming the file.
config::Scenario load_scenario(const std::string& path, const config::ArmConfig& arm);

// The scenario a planner configuration read from `config_path` runs: its scenario_file (relative
// to the configuration's folder) or its inline scenario, checked against `arm`. A missing or bad
// scenario file is refused with the configuration's file:line:col of scenario_file.
config::Scenario planner_scenario(const config::PlannerConfig& p, const std::string& config_path,
                                  const ConfigSource* src, const config::ArmConfig& arm);

// How the true world of a run differs from the scenario the controller is given: the cases of
// `foresight run --wall-offset / --stiffness-scale` and of the in-process closed loop's tests.
struct PlantVariant {
  double wall_offset_m = 0.0;    // true wall this far beyond the scenario's (the controller's belief), m
  double stiffness_scale = 1.0;  // true contact stiffness = scale × the scenario's
  double friction_scale = 1.0;   // true surface friction μk, μs = scale × the scenario's
  double restitution = -1.0;     // true restitution e (< 0: the scenario's)
};

// The sim plant a scenario runs against: `base` (arm, joint friction, sensors, actuators, runtime)
// with the scenario's environment made true by `v`, static joint friction the scenario's ratio of
// the kinetic levels, and the arm at rest at the scenario's start (start_tip_m; q0_rad cleared).
config::PlantConfig plant_config_for(const config::Scenario& s, const PlantVariant& v = {},
                                     config::PlantConfig base = default_plant());

}  // namespace foresight
