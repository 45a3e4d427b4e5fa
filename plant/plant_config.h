// The sim plant's configuration beside it: defaults (thesis values) and checks of PlantConfig and
// of its arm and environment sections, which the controller's and estimators' models share.
#pragma once

#include <string>

#include "config.h"
#include "config.pb.h"

namespace foresight {

// The arm of Table 6.1 (lengths m, centres of mass m, masses kg, inertias kg·m²).
config::ArmConfig default_arm();
// The wall of docs/design.md §5 (x 0.40 m, 5e4 N/m, restitution 0.5, μ 0.2).
config::EnvironmentConfig default_environment();
// The full default of the sim plant (thesis arm, friction of Table 6.2, sensors and actuators on).
config::PlantConfig default_plant();

// Checks the EnvironmentConfig fields under `path` ("environment", "model_environment", ...).
void check_environment(Checker& c, const std::string& path);
// Checks the ArmConfig fields under `path` ("arm", "model.arm", ...): every length, mass, inertia > 0.
void check_arm(Checker& c, const std::string& path);

// Checks a plant configuration; throws ConfigError with every problem found.
void validate(const config::PlantConfig& c, const ConfigSource* src);

}  // namespace foresight
