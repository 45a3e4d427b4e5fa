// Closed-loop facts against the measures of DESIGN.md §6, on the in-process loop
// (tests/fixtures/closed_loop.h): sim plant with nominal parameters and every sensor and actuator
// effect, force estimator, controllers with the identified parameters.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "fixtures/closed_loop.h"

namespace foresight {
namespace {

// One run per (kind, wall offset, stiffness scale), cached across the tests of this file.
const fixtures::ClosedLoopResult& run(const std::string& kind, double wall_offset_m = 0.0, double k_scale = 1.0) {
  static std::map<std::string, fixtures::ClosedLoopResult> cache;
  const std::string key = kind + "/" + std::to_string(wall_offset_m) + "/" + std::to_string(k_scale);
  auto it = cache.find(key);
  if (it == cache.end()) {
    fixtures::ClosedLoopOptions o;
    o.controller = fixtures::controller_config(kind);
    o.wall_offset_m = wall_offset_m;
    o.stiffness_scale = k_scale;
    it = cache.emplace(key, fixtures::run_closed_loop(o)).first;
  }
  return it->second;
}

// The goals of issue 4 for `empi` on the thesis scenario.
TEST(EmpiClosedLoop, MeetsTheImpactAndTrackingGoals) {
  const auto& r = run("empi");
  ASSERT_TRUE(r.finite);
  const Measures& m = r.measures;
  SCOPED_TRACE(fixtures::measures_line(m));
  EXPECT_EQ(m.bounces, 0);
  EXPECT_LE(m.impact_peak_n, 8.0);
  EXPECT_LE(m.impact_slip_mm, 3.0);
  EXPECT_LT(m.free_rms_mm, 0.2);
}

TEST(EmpiClosedLoop, MeetsTheForceGoals) {
  const auto& r = run("empi");
  const Measures& m = r.measures;
  SCOPED_TRACE(fixtures::measures_line(m));
  EXPECT_LT(m.hold_force_rms_n, 0.3);
  EXPECT_LT(m.slide_force_rms_n, 0.2);
  EXPECT_LT(m.slide_track_rms_mm, 0.5);
}

// No switching law beats the predictive one at the impact.
TEST(EmpiClosedLoop, BeatsEverySwitchingBaselineOnImpactPeakAndBounces) {
  const Measures& e = run("empi").measures;
  for (const char* k : {"stiffness", "impedance", "hybrid", "reduced"}) {
    const Measures& b = run(k).measures;
    SCOPED_TRACE(std::string(k) + ": " + fixtures::measures_line(b));
    EXPECT_LT(e.impact_peak_n, b.impact_peak_n);
    EXPECT_LE(e.bounces, b.bounces);
  }
}

// The wall where the controller does not expect it, and a stiffer or softer wall.
TEST(EmpiClosedLoop, StaysInContactWithTheWallOffAndTheStiffnessChanged) {
  const struct { double off, scale; } cases[] = {{0.0005, 1.0}, {0.001, 1.0}, {0.0, 4.0}, {0.0, 0.2}};
  for (const auto& c : cases) {
    const auto& r = run("empi", c.off, c.scale);
    const Measures& m = r.measures;
    SCOPED_TRACE("wall +" + std::to_string(c.off) + " m, K ×" + std::to_string(c.scale) + ": " +
                 fixtures::measures_line(m));
    EXPECT_TRUE(r.finite);
    EXPECT_EQ(m.bounces, 0);
    EXPECT_LT(m.hold_force_rms_n, 1.5);
  }
}

// The literal thesis law is weaker in contact, as DESIGN.md §4 predicts: it slips along the wall.
TEST(EmpiThesisClosedLoop, SlipsAlongTheWallAtTheImpact) {
  const Measures& t = run("empi-thesis").measures;
  const Measures& e = run("empi").measures;
  EXPECT_GT(t.impact_slip_mm, 5.0);
  EXPECT_LT(e.impact_slip_mm, t.impact_slip_mm);
}

}  // namespace
}  // namespace foresight
