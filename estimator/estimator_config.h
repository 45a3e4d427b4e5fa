// The estimators' configurations beside them: defaults and checks of the force estimator
// (ForceEstimatorConfig) and of the RLS parameter estimator (RlsConfig).
#pragma once

#include "config.h"
#include "config.pb.h"

namespace foresight {

// The full default of the force estimator (1 s bias window, 50 Hz Butterworth, 25/30 Hz notches).
config::ForceEstimatorConfig default_force_estimator();
// The full default of the RLS estimator (θ0 of eq 6.14, forgetting 0.9995).
config::RlsConfig default_rls();

// Checks a force estimator configuration; throws ConfigError with every problem found.
void validate(const config::ForceEstimatorConfig& c, const ConfigSource* src);
// Checks an RLS estimator configuration; throws ConfigError with every problem found.
void validate(const config::RlsConfig& c, const ConfigSource* src);

}  // namespace foresight
