// Joint friction (eq 6.2-6.4, Stribeck eq 2.13, LuGre eq 2.14-2.15, viscous): sticking, break-away,
// sliding to rest without chatter, the kinetic level while sliding.
#include <gtest/gtest.h>

#include <cmath>

#include "plant_fixture.h"

namespace foresight::plant {
namespace {

using testing::quiet_config;
using testing::set_friction;

const Vec2 kQ0{0.4, 1.2};

// Quiet plant without a wall; joint `locked` gets friction so high that it never moves.
PlantModel model_with_locked(int locked, config::FrictionModel fm = config::COULOMB_STICTION) {
  config::PlantConfig c = quiet_config();
  c.set_contact_off(true);
  c.mutable_friction()->set_model(fm);
  const config::PlantConfig dp = default_plant();
  const auto& f = dp.friction();
  if (locked == 1) set_friction(&c, f.kinetic_nm(0), f.static_nm(0), 1000.0, 1000.0);
  if (locked == 0) set_friction(&c, 1000.0, 1000.0, f.kinetic_nm(1), f.static_nm(1));
  return make_plant_model(c);
}

TEST(JointFriction, BelowStaticTorqueStaysExactlyStill) {
  const PlantModel m = make_plant_model([] {
    auto c = quiet_config();
    c.set_contact_off(true);
    return c;
  }());
  const double ts1 = m.friction.static_nm[0], ts2 = m.friction.static_nm[1];
  for (const Vec2& tau : {Vec2{0.95 * ts1, 0.0}, Vec2{-0.95 * ts1, 0.9 * ts2}, Vec2{0.0, -0.95 * ts2}}) {
    PlantData d;
    reset_to(m, &d, kQ0, Vec2::Zero());
    const auto out = testing::run(m, &d, tau, 2000);
    for (const auto& o : out) {
      ASSERT_EQ(o.q_rad[0], kQ0[0]) << "t " << o.t_s;  // bit for bit: no drift at all
      ASSERT_EQ(o.q_rad[1], kQ0[1]) << "t " << o.t_s;
      ASSERT_EQ(o.qd_rad_s[0], 0.0);
      ASSERT_TRUE(o.joint_stuck[0] && o.joint_stuck[1]);
    }
  }
}

// A sinusoidal torque that never reaches τs: still stuck, exactly.
TEST(JointFriction, OscillatingTorqueBelowStaticStaysStill) {
  const PlantModel m = model_with_locked(1);
  PlantData d;
  reset_to(m, &d, kQ0, Vec2::Zero());
  for (int k = 0; k < 2000; ++k) {
    step_control_period(m, &d, Vec2{0.99 * m.friction.static_nm[0] * std::sin(6.0 * 1e-3 * k), 0.0});
    ASSERT_EQ(outputs(d).q_rad[0], kQ0[0]);
  }
}

// Above τs the joint breaks away and slides against the kinetic level τk:
// q1(t) = q1(0) + ½ (τ - τk sgn τ) / M11 · t² with joint 2 held by its own stiction.
TEST(JointFriction, AboveStaticTorqueBreaksAwayAgainstKineticLevel) {
  for (int joint = 0; joint < 2; ++joint) {
    const PlantModel m = model_with_locked(1 - joint);
    for (const double sign : {1.0, -1.0}) {
      PlantData d;
      reset_to(m, &d, kQ0, Vec2::Zero());
      Vec2 tau = Vec2::Zero();
      tau[joint] = sign * 1.05 * m.friction.static_nm[joint];
      const auto out = testing::run(m, &d, tau, 500);
      const double mii = mass_matrix(m.arm, kQ0)(joint, joint);
      const double a = (tau[joint] - sign * m.friction.kinetic_nm[joint]) / mii;
      const double t = out.back().t_s;
      EXPECT_NEAR(out.back().q_rad[joint] - kQ0[joint], 0.5 * a * t * t, 1e-9 * std::abs(a)) << "joint " << joint;
      EXPECT_NEAR(out.back().qd_rad_s[joint], a * t, 1e-9 * std::abs(a)) << "joint " << joint;
      EXPECT_EQ(out.back().q_rad[1 - joint], kQ0[1 - joint]) << "the held joint must not move at all";
      EXPECT_FALSE(out.back().joint_stuck[joint]);
    }
  }
}

// Sliding to rest under kinetic friction: stops where ½ M11 v0² / τk says, then stays stuck,
// with a single stick transition (no chatter at the integrator rate).
TEST(JointFriction, SlidesToRestThenStaysStuckWithoutChatter) {
  const PlantModel m = model_with_locked(1);
  const double v0 = 0.5, mii = mass_matrix(m.arm, kQ0)(0, 0), tk = m.friction.kinetic_nm[0];
  struct Case {
    double tau;       // held torque (opposing the motion)
    bool reverses;    // whether it exceeds τs once stopped
  };
  for (const Case cs : {Case{0.0, false}, Case{-4.6, false}, Case{-5.0, true}}) {
    PlantData d;
    reset_to(m, &d, kQ0, Vec2{v0, 0.0});
    const auto out = testing::run(m, &d, Vec2{cs.tau, 0.0}, 1000);
    const double decel = (tk - cs.tau) / mii;  // τ < 0 adds to the friction
    const double stop_q = kQ0[0] + 0.5 * v0 * v0 / decel, stop_t = v0 / decel;
    int transitions = 0;
    for (size_t k = 1; k < out.size(); ++k) transitions += out[k].joint_stuck[0] != out[k - 1].joint_stuck[0];
    if (!cs.reverses) {
      EXPECT_NEAR(out.back().q_rad[0], stop_q, 1e-10) << "tau " << cs.tau;
      EXPECT_EQ(out.back().qd_rad_s[0], 0.0);
      EXPECT_TRUE(out.back().joint_stuck[0]);
      EXPECT_EQ(transitions, 1) << "tau " << cs.tau;
      // the stop happened when the kinetic deceleration says
      size_t first = 0;
      while (first < out.size() && !out[first].joint_stuck[0]) ++first;
      EXPECT_NEAR(out[first].t_s, stop_t, 1.0e-3);
    } else {
      // Beyond τs it does not stick: it comes back with (|τ| - τk) / M11.
      const double back = (cs.tau + tk) / mii;
      const double t = out.back().t_s - stop_t;
      EXPECT_NEAR(out.back().qd_rad_s[0], back * t, 1e-9);
      EXPECT_NEAR(out.back().q_rad[0], stop_q + 0.5 * back * t * t, 1e-9);
      EXPECT_LE(transitions, 2);
    }
    EXPECT_LE(d.mode_switches, 3u);
  }
}

// Coulomb + viscous: the steady speed under a constant torque is (τ - τk) / f_v.
TEST(JointFriction, ViscousTermGivesSteadySpeed) {
  config::PlantConfig c = quiet_config();
  c.set_contact_off(true);
  const config::PlantConfig dp = default_plant();
  const auto& f = dp.friction();
  set_friction(&c, f.kinetic_nm(0), f.static_nm(0), 1000.0, 1000.0);
  c.mutable_friction()->clear_viscous_nm_s_rad();
  c.mutable_friction()->add_viscous_nm_s_rad(2.0);
  c.mutable_friction()->add_viscous_nm_s_rad(0.0);
  const PlantModel m = make_plant_model(c);
  PlantData d;
  reset_to(m, &d, kQ0, Vec2::Zero());
  // time constant M11 / f_v ~ 0.46 s; the arm turns ~4 rad in 6 s (M11 varies with q2 only)
  const auto out = testing::run(m, &d, Vec2{6.0, 0.0}, 6000);
  EXPECT_NEAR(out.back().qd_rad_s[0], (6.0 - m.friction.kinetic_nm[0]) / 2.0, 1e-4);
}

// Stribeck (eq 2.13): the same break-away at τs; far above the Stribeck speed the level is τk.
TEST(JointFriction, StribeckBreaksAwayAtStaticAndSlidesAtKinetic) {
  const PlantModel m = model_with_locked(1, config::STRIBECK);
  PlantData d;
  reset_to(m, &d, kQ0, Vec2::Zero());
  auto out = testing::run(m, &d, Vec2{0.97 * m.friction.static_nm[0], 0.0}, 300);
  EXPECT_EQ(out.back().q_rad[0], kQ0[0]);
  reset_to(m, &d, kQ0, Vec2::Zero());
  const double tau = 1.05 * m.friction.static_nm[0];
  out = testing::run(m, &d, Vec2{tau, 0.0}, 1000);
  const double mii = mass_matrix(m.arm, kQ0)(0, 0);
  // late acceleration (speeds ≫ 0.01 rad/s): (τ - τk) / M11
  const double acc = (out[999].qd_rad_s[0] - out[899].qd_rad_s[0]) / 0.1;
  EXPECT_NEAR(acc, (tau - m.friction.kinetic_nm[0]) / mii, 1e-6);
  EXPECT_GT(out.back().q_rad[0], kQ0[0]);
}

// LuGre (eq 2.14-2.15): below τs only the bristles deflect (presliding ~ τ/σ0); above, gross sliding.
TEST(JointFriction, LugrePreslidingBelowStaticGrossSlidingAbove) {
  const PlantModel m = model_with_locked(1, config::LUGRE);
  PlantData d;
  reset_to(m, &d, kQ0, Vec2::Zero());
  const double tau = 0.5 * m.friction.static_nm[0];
  auto out = testing::run(m, &d, Vec2{tau, 0.0}, 1000);
  // presliding: of order τs/σ0 (the lightly damped bristle overshoots, and dq = dz / (1 - σ0 z/g))
  EXPECT_LT(std::abs(out.back().q_rad[0] - kQ0[0]), 5.0 * m.friction.static_nm[0] / m.friction.lugre_sigma0_nm_rad);
  EXPECT_LT(std::abs(out[999].q_rad[0] - out[899].q_rad[0]), 1e-5) << "no gross sliding";
  EXPECT_LT(std::abs(out.back().qd_rad_s[0]), 1e-3);
  reset_to(m, &d, kQ0, Vec2::Zero());
  out = testing::run(m, &d, Vec2{2.0 * m.friction.static_nm[0], 0.0}, 500);
  EXPECT_GT(out.back().q_rad[0] - kQ0[0], 0.5);
  const double mii = mass_matrix(m.arm, kQ0)(0, 0);
  const double acc = (out[499].qd_rad_s[0] - out[399].qd_rad_s[0]) / 0.1;
  EXPECT_NEAR(acc, (2.0 * m.friction.static_nm[0] - m.friction.kinetic_nm[0]) / mii, 0.02 * acc);
}

}  // namespace
}  // namespace foresight::plant
