// Unit facts of the controllers: every kind is built, respects its torque limits, and the improved
// law's reference capping.
#include <gtest/gtest.h>

#include <iterator>
#include <string>
#include <vector>

#include "mpc/controller.h"
#include "mpc/controller_config.h"
#include "mpc/empi.h"
#include "planner/trajectory.h"

namespace foresight::mpc {
namespace {

const char* const kKinds[] = {"stiffness", "impedance", "hybrid", "reduced", "empi", "empi-thesis", "pi", "joint-sd", "bfgs"};

TEST(Controllers, EveryKindIsBuiltAndNamed) {
  for (const char* k : kKinds) {
    config::ControllerConfig c = default_controller(k);
    validate(c, nullptr);
    auto ctrl = make_controller(c);
    ASSERT_TRUE(ctrl) << k;
    EXPECT_STREQ(ctrl->name(), k);
  }
  EXPECT_THROW(make_controller(default_controller("no-such-kind")), std::invalid_argument);
}

// One table of kinds: the configuration check accepts exactly what the factory builds (the test's
// list above included), and refuses a kind the factory would throw on (`nlp` is not a loop
// controller yet).
TEST(Controllers, TheCheckAcceptsExactlyTheKindsTheFactoryBuilds) {
  ASSERT_EQ(controller_kinds().size(), std::size(kKinds));
  for (const auto& k : controller_kinds()) {
    EXPECT_NE(std::string(k.help), "") << k.name;
    config::ControllerConfig c = default_controller(k.name);
    EXPECT_NO_THROW(validate(c, nullptr)) << k.name;
    auto ctrl = make_controller(c);
    ASSERT_TRUE(ctrl) << k.name;
    EXPECT_STREQ(ctrl->name(), k.name);
  }
  for (const char* k : {"nlp", "no-such-kind"}) {
    const config::ControllerConfig c = default_controller(k);
    EXPECT_THROW(validate(c, nullptr), ConfigError) << k;
    EXPECT_THROW(make_controller(c), std::invalid_argument) << k;
  }
}

// A reference 10 cm away, running away at 1.4 m/s, asks for more than the amplifiers give: every
// command stays inside the limits.
TEST(Controllers, RespectTheTorqueLimits) {
  std::vector<RefSample> ref(161);
  for (auto& r : ref) {
    r.pos_m = Vec2(0.20, 0.15);
    r.vel_m_s = Vec2(-1.0, 1.0);
    r.force_n = 0.0;
  }
  for (const char* k : kKinds) {
    config::ControllerConfig c = default_controller(k);
    auto ctrl = make_controller(c);
    const plant::ArmParams arm = model_params(c);
    Vec2 q;
    ASSERT_TRUE(plant::inverse_kinematics(arm, Vec2(0.30, 0.05), &q));
    ControllerInput in;
    in.q_rad = q;
    in.qd_rad_s = Vec2(0.5, -0.8);
    in.force_valid = true;
    in.ref = ref.data();
    in.ref_count = 161;
    in.ref_period_s = 0.0005;
    ControllerOutput out;
    for (int s = 0; s < 5; ++s) {
      ctrl->step(in, &out);
      EXPECT_LE(std::abs(out.tau_nm[0]), c.torque_limit_nm(0) + 1e-12) << k;
      EXPECT_LE(std::abs(out.tau_nm[1]), c.torque_limit_nm(1) + 1e-12) << k;
      EXPECT_TRUE(std::isfinite(out.tau_nm[0]) && std::isfinite(out.tau_nm[1])) << k;
    }
  }
}

TEST(ReferenceCapping, CapsAtTheDepthTheForceNeeds) {
  WallModel w;  // wall 0.40, R 0.01, K 5e4
  RefSample r;
  r.pos_m = Vec2(0.395, -0.05);
  r.vel_m_s = Vec2(0.095, 0.0);
  r.force_n = 10.0;
  const RefSample c = capped_reference(w, r, 0.5, 0.0);
  EXPECT_NEAR(c.pos_m[0], 0.39 + 10.0 / 5e4, 1e-12);
  EXPECT_EQ(c.vel_m_s[0], 0.0);
  EXPECT_EQ(c.pos_m[1], -0.05);
  EXPECT_EQ(c.force_n, 10.0);
  // Into the wall with no force: a light touch (the preload) at its depth.
  r.force_n = 0.0;
  const RefSample t = capped_reference(w, r, 0.5, 0.0);
  EXPECT_NEAR(t.force_n, 0.5, 1e-12);
  EXPECT_NEAR(t.pos_m[0], 0.39 + 0.5 / 5e4, 1e-12);
  // In free space nothing changes.
  r.pos_m = Vec2(0.30, 0.1);
  const RefSample f = capped_reference(w, r, 0.5, 0.0);
  EXPECT_EQ(f.pos_m, r.pos_m);
  EXPECT_EQ(f.vel_m_s, r.vel_m_s);
  EXPECT_EQ(f.force_n, 0.0);
}

// The wall follows the force estimator: an onset 1 mm beyond the model wall moves it there.
TEST(WallEstimate, FollowsTheContactOnset) {
  config::ControllerConfig c = default_controller("empi");
  EmpiController ctrl(c, EmpiController::Mode::kImproved);
  const plant::ArmParams arm = model_params(c);
  std::vector<RefSample> ref(161);
  for (auto& r : ref) r.pos_m = Vec2(0.391, -0.05);
  Vec2 q;
  ASSERT_TRUE(plant::inverse_kinematics(arm, Vec2(0.391, -0.05), &q));
  ControllerInput in;
  in.q_rad = q;
  in.force_valid = true;
  in.in_contact = true;
  in.contact_event = true;
  in.onset_tip_m = Vec2(0.391, -0.05);
  in.force_n = Vec2(0.0, 0.0);
  in.ref = ref.data();
  in.ref_count = 161;
  in.ref_period_s = 0.0005;
  ControllerOutput out;
  ctrl.step(in, &out);
  EXPECT_NEAR(out.wall_x_m, 0.401, 1e-4);
}

}  // namespace
}  // namespace foresight::mpc
