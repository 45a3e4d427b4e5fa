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

}  // namespace foresight
