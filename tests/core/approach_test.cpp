// The guarded approach of a scenario unsure of its wall (planner/approach.h, docs/controllers.md).
#include <gtest/gtest.h>

#include <cmath>

#include "planner/approach.h"
#include "planner/planner_config.h"
#include "planner/trajectory.h"
#include "plant/plant_config.h"

namespace foresight::planner {
namespace {

config::Scenario unsure(double u_m, double force_n = 10.0) {
  config::Scenario s = thesis_scenario();
  s.set_wall_uncertainty_m(u_m);
  for (auto& g : *s.mutable_segment())
    if (g.force_n() > 0) g.set_force_n(force_n);
  return s;
}

// The speed bound is the force goal over the larger of the impact's √(K·m_x) and the push through
// the sensing lag, K·lag: at K = 5·10⁴ N/m, lag 12 ms the push (600 N per m/s) sets it.
TEST(ApproachGuard, SpeedIsTheForceGoalOverTheLargerOfImpactAndLag) {
  EXPECT_NEAR(unseen_wall_speed_m_s(15.0, 5e4, 5.6, 0.012), 15.0 / 600.0, 1e-15);
  EXPECT_NEAR(unseen_wall_speed_m_s(15.0, 5e4, 5.6, 0.001), 15.0 / std::sqrt(5e4 * 5.6), 1e-15);
  // The guard of the thesis scenario unsure by 1 mm at 10 N and at 5 N.
  const config::PlannerConfig p = default_planner();
  for (double f : {10.0, 5.0}) {
    const ApproachGuard g = approach_guard(p, unsure(1e-3, f));
    ASSERT_TRUE(g.active());
    EXPECT_NEAR(g.band_lo_m, 0.389, 1e-12);
    EXPECT_NEAR(g.band_hi_m, 0.391, 1e-12);
    const double tip[2] = {0.389, -0.05};
    const double m = normal_inertia_kg(p.approach().arm(), tip);
    EXPECT_NEAR(g.speed_m_s, 1.5 * f / std::max(std::sqrt(5e4 * m), 5e4 * 0.012), 1e-12) << f;
  }
  EXPECT_FALSE(approach_guard(p, unsure(0.0)).active());  // a sure wall: no bound
}

// The arm's inertia along x at the thesis contact pose is the m_eff ≈ 5.6 kg of docs/design.md §4,
// and it is what a unit force along x accelerates: 1 / (J M⁻¹ Jᵀ)(0, 0).
TEST(ApproachGuard, NormalInertiaAtTheContactPose) {
  const double tip[2] = {0.39, -0.05};
  const double m = normal_inertia_kg(default_plant().arm(), tip);
  EXPECT_GT(m, 4.0);
  EXPECT_LT(m, 7.0);
  const double far[2] = {0.6, 0.0};
  EXPECT_THROW(normal_inertia_kg(default_plant().arm(), far), std::invalid_argument);
}

// The re-timed reference stays inside the bound across the band, is continuous in position and
// speed at every piece's end, ends where the scenario said, and delays what follows by the time
// the slower crossing takes: at 10 N and ±1 mm under 100 ms.
TEST(ApproachGuard, ReferenceRespectsTheBoundAndDelaysTheRest) {
  const config::PlannerConfig p = default_planner();
  const config::Scenario s = unsure(1e-3);
  const ApproachGuard g = approach_guard(p, s);
  const Trajectory plain(s), guarded(s, g);
  EXPECT_GT(guarded.guard_delay_s(), 0.0);
  EXPECT_LT(guarded.guard_delay_s(), 0.1);
  EXPECT_NEAR(guarded.duration_s(), plain.duration_s() + guarded.guard_delay_s(), 1e-12);
  double peak_in_band = 0.0;
  RefSample prev = guarded.at(2.0);
  for (double t = 2.0; t < 3.5; t += 1e-4) {
    const RefSample r = guarded.at(t);
    if (r.pos_m[0] >= g.band_lo_m && r.pos_m[0] <= g.band_hi_m) peak_in_band = std::max(peak_in_band, r.vel_m_s[0]);
    EXPECT_LT((r.pos_m - prev.pos_m).norm(), 0.1 * 1e-4 + 1e-9) << t;  // no jump (speeds ≤ 0.1 m/s)
    // No speed step but the scenario's own corners (the approach segment starts at 2 s and ends
    // at 3 s plus the delay).
    if (t > 2.001 && t < 2.999 + guarded.guard_delay_s()) {
      EXPECT_LT(std::abs(r.vel_m_s[0] - prev.vel_m_s[0]), g.decel_m_s2 * 1e-4 + 1e-9) << t;
    }
    prev = r;
  }
  EXPECT_LE(peak_in_band, g.speed_m_s * (1 + 1e-9));
  EXPECT_GT(peak_in_band, 0.99 * g.speed_m_s);
  const double d = guarded.guard_delay_s();
  EXPECT_NEAR(guarded.at(3.0 + d).pos_m[0], 0.395, 1e-12);
  EXPECT_DOUBLE_EQ(guarded.at(3.2 + d - 1e-6).force_n, 0.0);  // the force step moved with it
  EXPECT_DOUBLE_EQ(guarded.at(3.2 + d + 1e-6).force_n, 10.0);
  EXPECT_NEAR(guarded.at(5.0 + d).pos_m[1], plain.at(5.0).pos_m[1], 1e-12);  // the slide, delayed
}

// A scenario longer than any run there is (the sim's 600 s) is refused where its segment ends.
TEST(Scenario, TheCheckRefusesARunLongerThanTheLongest) {
  config::Scenario s = thesis_scenario();
  ConfigSource src("long.textproto", "segment {\n  t_end_s: 1e9\n}\n");
  merge_text(src.file(), src.text(), &s, &src);
  try {
    validate(s, &src);
    FAIL() << "a scenario of 1e9 s was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("long.textproto:1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("600"), std::string::npos) << e.what();
  }
}

TEST(ApproachGuard, TheCheckRefusesAnUncertaintyPastThePressDepth) {
  config::Scenario s = unsure(0.05);
  EXPECT_THROW(validate(s, nullptr), ConfigError);
  s.set_wall_uncertainty_m(-1e-3);
  EXPECT_THROW(validate(s, nullptr), ConfigError);
}

}  // namespace
}  // namespace foresight::planner
