// Contact law (eq 2.31/5.15, 2.32, 2.26): values of the law, and the rebound speed ratio it
// implies, for a point mass and for the arm.
#include <gtest/gtest.h>

#include <cmath>

#include "plant_fixture.h"

namespace foresight::plant {
namespace {

ContactParams params(double e, double band) {
  config::EnvironmentConfig env = default_environment();
  env.set_restitution(e);
  env.set_unload_band_m_s(band);
  return contact_params(env);
}

TEST(ContactLaw, LoadingUnloadingAndSeparation) {
  const ContactParams c = params(0.5, 0.002);
  const double k = c.stiffness_n_m;
  EXPECT_EQ(normal_force(c, -1e-4, 0.1, 0.5), 0.0);
  EXPECT_EQ(normal_force(c, 0.0, 0.1, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(normal_force(c, 2e-4, 0.05, 0.5), k * 2e-4);   // loading: K d
  EXPECT_DOUBLE_EQ(normal_force(c, 2e-4, 0.0, 0.5), k * 2e-4);    // at rest: loading branch
  EXPECT_DOUBLE_EQ(normal_force(c, 2e-4, -0.01, 0.5), 0.5 * k * 2e-4);  // unloading: e K d
  // the band blends continuously (no jump for the integrator to chatter on)
  double prev = normal_force(c, 2e-4, 0.0, 0.5);
  for (int i = 1; i <= 200; ++i) {
    const double f = normal_force(c, 2e-4, -0.002 * i / 200.0, 0.5);
    EXPECT_LE(f, prev);
    EXPECT_LT(prev - f, 0.02 * k * 2e-4);
    prev = f;
  }
  EXPECT_DOUBLE_EQ(prev, 0.5 * k * 2e-4);
}

TEST(ContactLaw, SpeedDependentRestitutionFollowsEq232) {
  config::EnvironmentConfig env = default_environment();
  env.set_law(config::SPEED_RESTITUTION);
  env.set_restitution(0.8);
  env.set_restitution_min(0.2);
  env.set_restitution_critical_speed_m_s(0.05);
  env.set_restitution_speed_m_s(0.5);
  const ContactParams c = contact_params(env);
  EXPECT_DOUBLE_EQ(restitution_at(c, 0.01), 0.8);
  EXPECT_DOUBLE_EQ(restitution_at(c, 0.05), 0.8);
  EXPECT_NEAR(restitution_at(c, 0.5), 0.5, 1e-12);
  EXPECT_NEAR(restitution_at(c, 5.0), 0.2, 1e-6);
  double prev = 1;
  for (double v = 0.0; v < 2.0; v += 0.01) {
    EXPECT_LE(restitution_at(c, v), prev);
    prev = restitution_at(c, v);
  }
}

TEST(ContactLaw, SmoothLawIsContinuousAndTendsToLinear) {
  config::EnvironmentConfig env = default_environment();
  env.set_law(config::SMOOTH);
  const ContactParams c = contact_params(env);
  const double k = c.stiffness_n_m, eps = c.smooth_width_m;
  EXPECT_EQ(normal_force(c, 0.0, 0.1, 1.0), 0.0);
  EXPECT_LT(normal_force(c, 0.01 * eps, 0.1, 1.0), 1e-3 * k * 0.01 * eps);  // C1 onset: ~K d³/ε²
  EXPECT_NEAR(normal_force(c, 5 * eps, 0.1, 1.0), k * 5 * eps, 1e-9 * k * eps);
  // slope continuity at 0: difference quotients shrink toward 0
  EXPECT_LT(normal_force(c, 1e-9, 0.1, 1.0) / 1e-9, 1e-3 * k);
}

// Point mass m on the wall law: exit/entry speed ratio. With P = K d loading and e K d unloading,
// ½ m v_in² = ½ K d_max² and ½ m v_out² = ½ e K d_max², so v_out / v_in = sqrt(e).
double point_mass_ratio(const ContactParams& c, double mass, double v_in, double e) {
  double x = 0, v = v_in;  // x = penetration d
  const double h = 1e-6;
  auto acc = [&](double xx, double vv) { return -normal_force(c, xx, vv, e) / mass; };
  for (int k = 0; k < 1000000; ++k) {
    const double a1 = acc(x, v), b1 = v;
    const double a2 = acc(x + 0.5 * h * b1, v + 0.5 * h * a1), b2 = v + 0.5 * h * a1;
    const double a3 = acc(x + 0.5 * h * b2, v + 0.5 * h * a2), b3 = v + 0.5 * h * a2;
    const double a4 = acc(x + h * b3, v + h * a3), b4 = v + h * a3;
    const double xn = x + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4), vn = v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    if (k > 10 && xn <= 0) return -vn / v_in;
    x = xn;
    v = vn;
  }
  return NAN;
}

TEST(ContactLaw, PointMassReboundsWithSqrtE) {
  for (const double e : {0.5, 0.8, 1.0}) {
    const ContactParams c = params(e, 1e-6);
    EXPECT_NEAR(point_mass_ratio(c, 2.0, 0.1, e), std::sqrt(e), 1e-4) << "e " << e;
  }
  // with the default regularizing band (2 mm/s) at 0.1 m/s the ratio moves by well under 1 %
  const ContactParams c = params(0.5, 0.002);
  EXPECT_NEAR(point_mass_ratio(c, 2.0, 0.1, 0.5), std::sqrt(0.5), 0.01 * std::sqrt(0.5));
  // eq 2.32: the ratio follows e(v_imp)
  config::EnvironmentConfig env = default_environment();
  env.set_law(config::SPEED_RESTITUTION);
  env.set_restitution(0.8);
  env.set_restitution_min(0.2);
  env.set_restitution_speed_m_s(0.5);
  env.set_unload_band_m_s(1e-6);
  const ContactParams cs = contact_params(env);
  EXPECT_NEAR(point_mass_ratio(cs, 2.0, 0.5, restitution_at(cs, 0.5)), std::sqrt(0.5), 1e-4);
}

// The arm (frictionless joints and wall) hitting the wall. Over the short impact the arm acts
// along n as its effective mass 1 / (J M⁻¹ Jᵀ)_xx, so the tip's normal speed ratio is sqrt(e); the
// arm's own velocity terms (∝ v², against the wall's ∝ v·ω) add a bias that grows linearly with the
// impact speed, so the ratio measured at v and 2v is extrapolated to v → 0 (2 r(v) - r(2v)).
double arm_ratio(const PlantModel& m, double v) {
  const Vec2 q0 = testing::ik(m, Vec2{m.contact.x_wall_m - m.contact.radius_m - 5e-4, -0.05});
  const Vec2 qd0 = jacobian(m.arm, q0).inverse() * Vec2{v, 0.0};
  PlantData d;
  reset_to(m, &d, q0, qd0);
  double v_in = 0;
  bool hit = false;
  for (int k = 0; k < 500; ++k) {
    step_control_period(m, &d, Vec2::Zero());
    const PlantOutputs& o = outputs(d);
    if (!hit && o.penetration_m <= 0) v_in = o.tip_vel_m_s[0];
    if (o.penetration_m > 0) hit = true;
    if (hit && o.penetration_m <= 0) return -o.tip_vel_m_s[0] / v_in;
  }
  return NAN;
}

TEST(ContactLaw, ArmImpactReboundsWithSqrtE) {
  for (const double e : {0.5, 0.8}) {
    config::PlantConfig c = testing::quiet_config();
    c.mutable_friction()->set_model(config::NONE);
    auto* env = c.mutable_environment();
    env->set_mu_kinetic(0.0);
    env->set_mu_static(0.0);
    env->set_restitution(e);
    env->set_unload_band_m_s(1e-5);
    const PlantModel m = make_plant_model(c);
    const double r1 = arm_ratio(m, 0.01), r2 = arm_ratio(m, 0.02);
    ASSERT_TRUE(std::isfinite(r1) && std::isfinite(r2)) << "the tip must leave the wall again";
    EXPECT_NEAR(r1, std::sqrt(e), 0.01 * std::sqrt(e)) << "e " << e;
    EXPECT_NEAR(2.0 * r1 - r2, std::sqrt(e), 2e-4) << "e " << e << ": r(0.01) " << r1 << " r(0.02) " << r2;
  }
}

// eq 2.32 on the arm: the episode's e is taken from the normal speed at the onset.
TEST(ContactLaw, ArmImpactFollowsSpeedDependentRestitution) {
  config::PlantConfig c = testing::quiet_config();
  c.mutable_friction()->set_model(config::NONE);
  auto* env = c.mutable_environment();
  env->set_mu_kinetic(0.0);
  env->set_mu_static(0.0);
  env->set_law(config::SPEED_RESTITUTION);
  env->set_restitution(0.8);
  env->set_restitution_min(0.2);
  env->set_restitution_speed_m_s(0.015);
  env->set_unload_band_m_s(1e-5);
  const PlantModel m = make_plant_model(c);
  const double r = arm_ratio(m, 0.015);  // e(0.015) = 0.5
  EXPECT_NEAR(r, std::sqrt(0.5), 0.01);
  EXPECT_LT(r, std::sqrt(0.6));
}

}  // namespace
}  // namespace foresight::plant

namespace foresight::plant {
namespace {

// Kinetic energy after an elastic (e = 1) frictionless impact, relative to before.
double elastic_energy_error(bool locate, double gap_m) {
  config::PlantConfig c = testing::quiet_config();
  c.mutable_friction()->set_model(config::NONE);
  auto* env = c.mutable_environment();
  env->set_mu_kinetic(0.0);
  env->set_mu_static(0.0);
  env->set_restitution(1.0);
  c.mutable_integrator()->set_locate_onset(locate);
  const PlantModel m = make_plant_model(c);
  const Vec2 q0 = testing::ik(m, Vec2{m.contact.x_wall_m - m.contact.radius_m - gap_m, -0.05});
  PlantData d;
  reset_to(m, &d, q0, jacobian(m.arm, q0).inverse() * Vec2{0.3, 0.0});
  const double e0 = mechanical_energy(m, d);
  bool hit = false;
  for (int k = 0; k < 500; ++k) {
    step_control_period(m, &d, Vec2::Zero());
    if (outputs(d).penetration_m > 0) hit = true;
    if (hit && outputs(d).penetration_m < 0) return std::abs(mechanical_energy(m, d) - e0) / e0;
  }
  return NAN;
}

// The contact onset (and loss) is located inside the plant step: the elastic impact conserves
// energy to integrator accuracy whatever the phase of the onset against the 0.5 ms step grid;
// stepping over the kink at d = 0 instead costs orders of magnitude more.
TEST(ContactLaw, OnsetLocatedInsideTheStep) {
  double worst_located = 0, worst_missed = 0;
  for (const double gap : {1.0e-4, 1.37e-4, 1.71e-4, 2.03e-4}) {
    worst_located = std::max(worst_located, elastic_energy_error(true, gap));
    worst_missed = std::max(worst_missed, elastic_energy_error(false, gap));
  }
  EXPECT_LT(worst_located, 1e-8);
  EXPECT_GT(worst_missed, 100 * worst_located);
  std::printf("elastic impact energy error: located %.2g, not located %.2g\n", worst_located, worst_missed);
}

}  // namespace
}  // namespace foresight::plant
