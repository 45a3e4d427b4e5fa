// The registry of `foresight config --print-default KIND` (apps/config_kinds.h): every kind has a
// default, each default passes its component's check and prints to text that parses back to itself.
#include <gtest/gtest.h>

#include <string>

#include "config.h"
#include "config_kinds.h"
#include "estimator/estimator_config.h"
#include "mpc/controller.h"
#include "mpc/controller_config.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"
#include "recorder_config.h"

namespace foresight {
namespace {

TEST(ConfigKinds, EveryDefaultIsValid) {
  EXPECT_NO_THROW(validate(default_plant(), nullptr));
  EXPECT_NO_THROW(validate(default_planner(), nullptr));
  for (const auto& k : mpc::controller_kind_names()) EXPECT_NO_THROW(validate(default_controller(k), nullptr)) << k;
  EXPECT_NO_THROW(validate(thesis_scenario(), nullptr));
  EXPECT_NO_THROW(validate(default_force_estimator(), nullptr));
  EXPECT_NO_THROW(validate(default_rls(), nullptr));
  EXPECT_NO_THROW(validate(default_recorder(), nullptr));
  for (const auto& k : config_kinds()) EXPECT_NE(default_for(k), nullptr) << k;
}

TEST(ConfigKinds, EveryPrintedDefaultParsesBackToTheSame) {
  for (const auto& k : config_kinds()) {
    const auto m = default_for(k);
    auto back = default_for(k);
    back->Clear();
    merge_text(k, to_text(*m), back.get());
    EXPECT_EQ(to_text(*back), to_text(*m)) << k;
  }
}

TEST(ConfigKinds, UnknownKindNamesTheKnownOnes) {
  try {
    default_for("no-such-kind");
    FAIL() << "an unknown kind was accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    for (const auto& k : config_kinds()) EXPECT_NE(m.find(" " + k), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace foresight
