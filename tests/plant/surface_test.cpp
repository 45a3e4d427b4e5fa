// Surface friction on the wall (eq 6.9-6.10): under a normal load P, a tangential push below μs·P
// sticks (the tip does not move along the wall); above μs·P the tip slides against μk·P.
#include <gtest/gtest.h>

#include <cmath>

#include "plant_fixture.h"

namespace foresight::plant {
namespace {

constexpr double kNormalN = 10.0;

struct Pressed {
  PlantModel m;
  Vec2 q0;
};

// Frictionless joints, μk = 0.2 < μs = 0.3; the tip starts at rest at the penetration that
// balances kNormalN.
Pressed pressed() {
  config::PlantConfig c = testing::quiet_config();
  c.mutable_friction()->set_model(config::NONE);
  c.mutable_environment()->set_mu_kinetic(0.2);
  c.mutable_environment()->set_mu_static(0.3);
  Pressed p{make_plant_model(c), Vec2::Zero()};
  const ContactParams& cp = p.m.contact;
  p.q0 = testing::ik(p.m, Vec2{cp.x_wall_m - cp.radius_m + kNormalN / cp.stiffness_n_m, -0.05});
  return p;
}

// Torque that pushes on the wall with (normal, tangential) at the arm's start configuration.
Vec2 push(const Pressed& p, double tangential_n) {
  return jacobian(p.m.arm, p.q0).transpose() * Vec2{kNormalN, tangential_n};
}

TEST(SurfaceFriction, PushBelowStaticLimitSticks) {
  const Pressed p = pressed();
  for (const double ratio : {0.1, 0.25, -0.28}) {  // μk < 0.25 < μs: stiction, not kinetic friction, holds it
    PlantData d;
    reset_to(p.m, &d, p.q0, Vec2::Zero());
    const double y0 = outputs(d).tip_m[1];
    const auto out = testing::run(p.m, &d, push(p, ratio * kNormalN), 1000);
    for (const auto& o : out) {
      ASSERT_TRUE(o.surface_stuck) << "ratio " << ratio << " t " << o.t_s;
      ASSERT_NEAR(o.tip_m[1], y0, 1e-10) << "ratio " << ratio;
    }
    EXPECT_NEAR(out.back().contact_force_n[0], kNormalN, 1e-6);
    EXPECT_NEAR(out.back().contact_force_n[1], ratio * kNormalN, 1e-6) << "the wall holds the whole push";
  }
}

TEST(SurfaceFriction, PushAboveStaticLimitSlidesAgainstKineticFriction) {
  const Pressed p = pressed();
  for (const double ratio : {0.35, -0.5}) {
    PlantData d;
    reset_to(p.m, &d, p.q0, Vec2::Zero());
    const double y0 = outputs(d).tip_m[1];
    const auto out = testing::run(p.m, &d, push(p, ratio * kNormalN), 200);
    for (size_t k = 5; k < out.size(); ++k) {
      const auto& o = out[k];
      ASSERT_FALSE(o.surface_stuck) << "t " << o.t_s;
      ASSERT_GT(o.contact_force_n[0], 0.0);
      // the friction force on the wall is μk P along the motion
      ASSERT_NEAR(o.contact_force_n[1], 0.2 * o.contact_force_n[0] * std::copysign(1.0, ratio), 1e-9);
      ASSERT_GT(o.tip_vel_m_s[1] * ratio, 0.0);
    }
    EXPECT_GT((out.back().tip_m[1] - y0) * ratio, 1e-3) << "slid along the push";
  }
}

// Sliding that is stopped by a reversed push smaller than μs P: sticks once, and stays.
TEST(SurfaceFriction, SlidingTipStopsAndSticksWithoutChatter) {
  const Pressed p = pressed();
  PlantData d;
  const ContactParams& cp = p.m.contact;
  const Mat2 j = jacobian(p.m.arm, p.q0);
  reset_to(p.m, &d, p.q0, j.inverse() * Vec2{0.0, 0.02});  // sliding at 2 cm/s along +y
  const auto out = testing::run(p.m, &d, push(p, 0.0), 400);
  int transitions = 0;
  for (size_t k = 1; k < out.size(); ++k) transitions += out[k].surface_stuck != out[k - 1].surface_stuck;
  EXPECT_TRUE(out.back().surface_stuck);
  EXPECT_EQ(transitions, 1);
  EXPECT_NEAR(out.back().tip_vel_m_s[1], 0.0, cp.surface_stick_band_m_s);
  EXPECT_NEAR(out.back().tip_m[1], out[out.size() - 100].tip_m[1], 1e-10) << "no creep once stuck";
}

// eq 6.10 as a pure function: at rest, J^{-T} τ is the Cartesian push.
TEST(SurfaceFriction, EquivalentForceOfEq610) {
  const Pressed p = pressed();
  const double f = equivalent_tangential_force(p.m.arm, p.q0, Vec2::Zero(), push(p, 1.7));
  EXPECT_NEAR(f, 1.7, 1e-12);
  const ContactParams& cp = p.m.contact;
  EXPECT_DOUBLE_EQ(surface_friction(cp, 10.0, 0.0, 1.7), -1.7);     // sticks: the wall cancels it
  EXPECT_DOUBLE_EQ(surface_friction(cp, 10.0, 0.0, 4.0), -3.0);     // beyond μs P
  EXPECT_DOUBLE_EQ(surface_friction(cp, 10.0, 0.1, 0.0), -2.0);     // sliding: μk P against ẏ
}

}  // namespace
}  // namespace foresight::plant

namespace foresight::plant {
namespace {

// Resting on the wall under a constant push, with the default joint stiction: the modes settle
// once (no stick/slip chatter at the integrator rate) and the normal force holds the push.
TEST(SurfaceFriction, RestingOnWallWithJointStictionDoesNotChatter) {
  config::PlantConfig c = testing::quiet_config();
  const PlantModel m = make_plant_model(c);
  const ContactParams& cp = m.contact;
  const Vec2 q0 = testing::ik(m, Vec2{cp.x_wall_m - cp.radius_m + kNormalN / cp.stiffness_n_m, -0.05});
  PlantData d;
  reset_to(m, &d, q0, Vec2::Zero());
  const Vec2 tau = jacobian(m.arm, q0).transpose() * Vec2{kNormalN, 0.5};
  testing::run(m, &d, tau, 100);
  const uint64_t switches = d.mode_switches, events = d.events;
  const auto out = testing::run(m, &d, tau, 1000);
  EXPECT_EQ(d.mode_switches, switches) << "no mode switch once settled";
  EXPECT_EQ(d.events, events);
  for (const auto& o : out) ASSERT_NEAR(o.contact_force_n[0], out.front().contact_force_n[0], 1e-9);
  EXPECT_NEAR(out.back().contact_force_n[0], kNormalN, 0.1);
  EXPECT_LE(switches, 4u);
}

// The loading/unloading switch of eq 2.31 is regularized over unload_band_m_s: a tip resting on a
// wall after a normal disturbance settles to the push instead of chattering on ḋ = 0.
TEST(SurfaceFriction, RestitutionSwitchDoesNotChatterWhileResting) {
  config::PlantConfig c = testing::quiet_config();
  c.mutable_friction()->set_model(config::NONE);  // the wall's stiction keeps the tip from sliding
  const PlantModel m = make_plant_model(c);
  const ContactParams& cp = m.contact;
  const Vec2 q0 = testing::ik(m, Vec2{cp.x_wall_m - cp.radius_m + kNormalN / cp.stiffness_n_m, -0.05});
  PlantData d;
  reset_to(m, &d, q0, jacobian(m.arm, q0).inverse() * Vec2{0.003, 0.0});  // a small knock
  const Vec2 tau = jacobian(m.arm, q0).transpose() * Vec2{kNormalN, 0.0};
  const auto out = testing::run(m, &d, tau, 1500);
  double worst_jump = 0;
  for (size_t k = 1000; k < out.size(); ++k)
    worst_jump = std::max(worst_jump, std::abs(out[k].contact_force_n[0] - out[k - 1].contact_force_n[0]));
  EXPECT_LT(worst_jump, 1e-3) << "N per period";
  EXPECT_NEAR(out.back().contact_force_n[0], kNormalN, 0.05);
  for (const auto& o : out) ASSERT_GT(o.contact_force_n[0], 0.0) << "never leaves the wall";
}

}  // namespace
}  // namespace foresight::plant

namespace foresight::plant {
namespace {

// Closed loop with a Cartesian stiffness law on the measured signals (all plant effects on):
// pressing into the wall settles into a stuck state with no mode chatter and no event overflow.
TEST(SurfaceFriction, StiffnessControlledPushSettlesWithoutChatter) {
  config::PlantConfig c = default_plant();
  c.clear_start_tip_m();
  c.add_start_tip_m(0.38);
  c.add_start_tip_m(-0.05);
  const PlantModel m = make_plant_model(c);
  PlantData d;
  reset(m, &d);
  uint64_t switches_at_1s = 0;
  double fmax = 0;
  for (int k = 0; k < 2000; ++k) {
    const PlantOutputs& o = outputs(d);
    const Vec2 xd{std::min(0.402, 0.38 + 0.04 * o.t_s), -0.05};  // past the wall: joint 1 stiction eats ~11 N
    const Vec2 x = forward_kinematics(m.arm, o.q_meas_rad);
    const Mat2 j = jacobian(m.arm, o.q_meas_rad);
    const Vec2 f = 2000.0 * (xd - x) - 80.0 * (j * o.qd_meas_rad_s);
    step_control_period(m, &d, j.transpose() * f);
    if (k == 1000) switches_at_1s = d.mode_switches;
    fmax = std::max(fmax, outputs(d).contact_force_n[0]);
  }
  EXPECT_GT(fmax, 2.0) << "must press on the wall";
  EXPECT_EQ(d.event_overflows, 0u);
  EXPECT_LE(d.mode_switches - switches_at_1s, 2u) << "stick/slip chatter while holding";
  const PlantOutputs& o = outputs(d);
  EXPECT_LE(std::abs(o.contact_force_n[1]), m.contact.mu_static * o.contact_force_n[0] + 1e-9);
}

}  // namespace
}  // namespace foresight::plant
