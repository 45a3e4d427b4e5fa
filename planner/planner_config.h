// The planner's configuration beside it: the thesis scenario, the planner's defaults and the checks
// of Scenario and PlannerConfig.
#pragma once

#include "config.h"
#include "config.pb.h"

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

}  // namespace foresight
