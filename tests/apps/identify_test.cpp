// The identification experiment (thesis §6.2.2) in the sim, truth known: after 60 s of excitation
// θ1..θ4 within 3 % of the plant's values and θ5 within 30 %, with the sensor and actuator effects
// on and off; the tip stays off the wall; the estimator says it converged; the run is deterministic.
#include <gtest/gtest.h>

#include "apps/identify/identify.h"
#include "config.h"

namespace foresight::estimator {
namespace {

void expect_quality(const IdentifyResult& r, const char* what) {
  for (int i = 0; i < 4; ++i) EXPECT_LT(std::abs(r.error_pct(i)), 3.0) << what << ": theta" << i + 1 << " " << r.theta[i];
  EXPECT_LT(std::abs(r.error_pct(4)), 30.0) << what << ": theta5 " << r.theta[4];
  EXPECT_FALSE(r.contact) << what;
  EXPECT_GT(r.updates, r.steps / 4) << what << ": too few valid samples";
  EXPECT_TRUE(r.convergence.converged) << what << ": the estimator's status: " << r.convergence.detail;
}

TEST(Identify, SixtySecondsWithSensorAndActuatorEffects) {
  config::IdentifyConfig c = default_identify();
  validate_identify(c);
  expect_quality(run_identify(c), "sensor effects on");
}

TEST(Identify, SixtySecondsWithoutSensorEffects) {
  config::IdentifyConfig c = without_sensor_effects(default_identify());
  validate_identify(c);
  expect_quality(run_identify(c), "sensor effects off");
}

TEST(Identify, StartingFarFromTheTruthConverges) {
  config::IdentifyConfig c = default_identify();
  c.mutable_rls()->clear_theta0();
  for (double t : {0.4, 0.05, 0.05, 1.0, 0.0}) c.mutable_rls()->add_theta0(t);
  c.set_duration_s(30.0);
  expect_quality(run_identify(c), "theta0 far off");
}

TEST(Identify, SameConfigurationSameResultOtherSeedOtherPath) {
  config::IdentifyConfig c = default_identify();
  c.set_duration_s(5.0);
  const IdentifyResult a = run_identify(c), b = run_identify(c);
  EXPECT_EQ(a.theta, b.theta);
  c.mutable_excitation()->set_seed(2);
  const IdentifyResult d = run_identify(c);
  EXPECT_NE(a.theta, d.theta);
}

}  // namespace
}  // namespace foresight::estimator
