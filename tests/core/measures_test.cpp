// The measures of docs/design.md §6 on synthetic series whose answers are known.
#include <gtest/gtest.h>

#include <cmath>

#include "measures.h"
#include "series.h"

namespace foresight {
namespace {

// A run shaped like the thesis scenario: free motion with a constant 1 mm error in y, contact at
// 3.0 s, force request at 3.2 s, slide 4.5-6.5 s, retreat at 6.5 s.
RunSeries synthetic(double force_err_n, int bounces) {
  RunSeries s;
  for (int k = 0; k < 8000; ++k) {
    const double t = k * 1e-3;
    double fn = 0, fd = 0, vyd = 0, yd = 0.0, y = 0.001;
    if (t >= 3.0 && t < 6.5) fn = 10.0;
    if (t >= 3.2 && t < 6.5) fd = 10.0;
    if (t >= 4.5 && t < 6.5) vyd = 0.075;
    if (t >= 3.0) y = yd;  // no tangential error in contact
    if (t >= 3.3 && t < 6.5) fn = fd + ((k % 2) ? force_err_n : -force_err_n);
    for (int b = 0; b < bounces; ++b)
      if (t >= 3.05 + 0.01 * b && t < 3.055 + 0.01 * b) fn = 0;  // separations
    s.push(t, 0.3, y, fn, 0.3, yd, vyd, fd);
    s.step_us.push_back(k % 50 == 0 ? 50.0 : 2.0);  // 2 % of steps are slow
  }
  return s;
}

TEST(Measures, ASeriesThatEndsBeforeThePlantsLastStepLostItsTail) {
  RunSeries s = synthetic(0.0, 0);  // steps 0..7999
  EXPECT_EQ(tail_lost(s, 7999, 1e-3), 0u);
  EXPECT_EQ(tail_lost(s, 8000, 1e-3), 1u);
  // The monitor of issue 25 that stopped at step 6667 of a run of 8001 steps (0..8000).
  RunSeries early;
  for (int k = 0; k <= 6667; ++k) early.push(k * 1e-3, 0.3, 0.1, 0, 0.3, 0.1, 0, 0);
  EXPECT_EQ(tail_lost(early, 8000, 1e-3), 1333u);
  EXPECT_EQ(tail_lost(RunSeries{}, 8000, 1e-3), 8001u);
}

TEST(Measures, AMeasureNotComputedIsNullNeverZero) {
  // A run refused before its first step, and one whose series is empty: every key null.
  for (const Measures& m : {Measures{}, compute_measures(RunSeries{})}) {
    EXPECT_FALSE(m.computed);
    const std::string j = measures_json(m);
    for (const char* key : {"free_rms_mm", "impact_peak_n", "bounces", "hold_force_rms_n", "step_us_p50", "deadline_misses",
                            "lost_samples", "max_force_n", "contact_lost_s", "torque_limit_steps", "max_torque_step_nm"})
      EXPECT_NE(j.find(std::string("\"") + key + "\": null"), std::string::npos) << key << " in " << j;
    EXPECT_EQ(j.find(": 0"), std::string::npos) << "a number for a measure never computed: " << j;
  }
  // A computed run keeps its counts, zeros included.
  const Measures c = compute_measures(synthetic(0.0, 0));
  EXPECT_TRUE(c.computed);
  EXPECT_NE(measures_json(c).find("\"bounces\": 0"), std::string::npos);
  EXPECT_NE(measures_json(c).find("\"lost_samples\": 0"), std::string::npos);
}

TEST(Measures, FreeMotionRmsIsTheConstantError) {
  const Measures m = compute_measures(synthetic(0.0, 0));
  EXPECT_NEAR(m.free_rms_mm, 1.0, 1e-9);
  EXPECT_NEAR(m.t_contact_s, 3.0, 1e-9);
  EXPECT_NEAR(m.t_force_s, 3.2, 1e-9);
  EXPECT_NEAR(m.t_slide_s, 4.5, 1e-9);
  EXPECT_NEAR(m.t_retreat_s, 6.5, 1e-9);
}

TEST(Measures, ForceRmsAndPeak) {
  const Measures m = compute_measures(synthetic(0.25, 0));
  EXPECT_NEAR(m.hold_force_rms_n, 0.25, 1e-9);
  EXPECT_NEAR(m.slide_force_rms_n, 0.25, 1e-9);
  EXPECT_NEAR(m.impact_peak_n, 10.0, 1e-9);
  EXPECT_NEAR(m.slide_track_rms_mm, 0.0, 1e-9);
  EXPECT_EQ(m.bounces, 0);
}

TEST(Measures, CountsSeparationsAsBounces) {
  EXPECT_EQ(compute_measures(synthetic(0.0, 3)).bounces, 3);
}

TEST(Measures, PercentilesOfComputeTime) {
  const Measures m = compute_measures(synthetic(0.0, 0));
  EXPECT_DOUBLE_EQ(m.step_us_p50, 2.0);
  EXPECT_DOUBLE_EQ(m.step_us_p99, 50.0);
}

TEST(Measures, NoContactLeavesContactMeasuresUndefined) {
  RunSeries s;
  for (int k = 0; k < 1000; ++k) s.push(k * 1e-3, 0.3, 0.1, 0.0, 0.3, 0.1, 0.0, 0.0);
  const Measures m = compute_measures(s);
  EXPECT_TRUE(std::isnan(m.impact_peak_n));
  EXPECT_TRUE(std::isnan(m.hold_force_rms_n));
  EXPECT_NEAR(m.free_rms_mm, 0.0, 1e-12);
  const std::string j = measures_json(m);
  EXPECT_NE(j.find("\"impact_peak_n\": null"), std::string::npos) << j;
  for (const char* key : {"free_rms_mm", "impact_peak_n", "impact_slip_mm", "bounces", "hold_force_rms_n",
                          "slide_force_rms_n", "slide_track_rms_mm", "step_us_p50", "step_us_p99",
                          "deadline_misses", "lost_samples", "step_overshoot_pct", "slide_start_err_n",
                          "max_force_n", "contact_lost_s", "retreat_rms_mm", "retreat_lag_s",
                          "torque_limit_steps", "max_torque_step_nm"})
    EXPECT_NE(j.find(std::string("\"") + key + "\""), std::string::npos) << key;
}

// A retreat whose answers are known: the force request ends at 1.0 s with the tip on the wall at
// x = 0.39 m (10 N); the force falls to zero at 1.02 s; from 1.02 s the tip leaves at 0.1 m/s,
// 2 mm behind a reference that left at 1.0 s at the same speed, so it is 1 mm off the wall at
// 1.03 s (lag 0.03 s). Commands: 1 N·m, one step of 30 N·m on joint 2 at 1.5 s (back at 1.501 s),
// joint 1 at its 90 N·m limit for 5 steps inside the 10 ms after the touch at 0.5 s (not counted)
// and for 3 steps at 1.8 s (counted).
RunSeries retreat_run() {
  RunSeries s;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    const double fd = t >= 0.4 && t < 1.0 ? 10.0 : 0.0;
    const double fn = t >= 0.5 && t < 1.02 ? 10.0 : 0.0;
    const double xd = t < 1.0 ? 0.39 : 0.39 - 0.1 * (t - 1.0);
    const double x = t < 1.02 ? 0.39 : 0.39 - 0.1 * (t - 1.02);
    s.push(t, x, 0.0, fn, xd, 0.0, 0.0, fd);
    double tau1 = 1.0, tau2 = 1.0;
    if (k >= 500 && k < 505) tau1 = 90.0;
    if (k >= 1800 && k < 1803) tau1 = -90.0;
    if (k == 1500) tau2 = 31.0;
    s.push_command(tau1, tau2);
  }
  s.torque_limit_nm[0] = 90.0;
  s.torque_limit_nm[1] = 10.0;
  return s;
}

TEST(Measures, RetreatTrackingAndLag) {
  const Measures m = compute_measures(retreat_run());
  EXPECT_NEAR(m.t_retreat_s, 1.0, 1e-9);
  // 1 - 1.02 s: the error grows from 0 to 2 mm; after it, 2 mm. RMS over 1.0 - 2.0 s.
  double acc = 0;
  for (int k = 1000; k < 2000; ++k) {
    const double t = k * 1e-3;
    const double e = t < 1.02 ? 0.1 * (t - 1.0) : 0.002;
    acc += e * e;
  }
  EXPECT_NEAR(m.retreat_rms_mm, 1e3 * std::sqrt(acc / 1000.0), 1e-6);
  EXPECT_NEAR(m.retreat_lag_s, 0.03, 1.5e-3);
}

TEST(Measures, TorqueLimitStepsAndLargestTorqueStep) {
  const Measures m = compute_measures(retreat_run());
  EXPECT_EQ(m.torque_limit_steps, 3 + 1);  // 3 at joint 1's limit, and joint 2's 31 N·m is past its 10
  EXPECT_NEAR(m.max_torque_step_nm, 91.0, 1e-9);  // 1 → −90 at 1.8 s
  RunSeries s = retreat_run();
  s.torque_limit_nm[0] = 0.0;  // no limits known: not counted
  EXPECT_EQ(compute_measures(s).torque_limit_steps, -1);
  EXPECT_NE(measures_json(compute_measures(s)).find("\"torque_limit_steps\": null"), std::string::npos);
}

TEST(Measures, ARetreatThatNeverLeavesTheWallHasNoLag) {
  RunSeries s;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    s.push(t, 0.39, 0.0, t >= 0.5 ? 10.0 : 0.0, t < 1.0 ? 0.39 : 0.30, 0.0, 0.0, t >= 0.4 && t < 1.0 ? 10.0 : 0.0);
  }
  const Measures m = compute_measures(s);
  EXPECT_TRUE(std::isnan(m.retreat_lag_s));
  EXPECT_NEAR(m.retreat_rms_mm, 90.0, 1e-9);
  EXPECT_TRUE(std::isnan(m.max_torque_step_nm));  // no commands recorded
}

// The measures off the nominal case (issue 13) on a run whose force is shaped by hand: after the
// 3.2 s step the force rises to 13 N at 3.25 s (30 % over the 10 N level) and settles; the contact
// is lost for 50 ms at 4.0 s; the slide starts with a 2.5 N dip; a 40 N spike at the impact is the
// largest force before the retreat, one of 60 N after the retreat is not counted.
RunSeries shaped() {
  RunSeries s = synthetic(0.0, 0);
  for (size_t i = 0; i < s.size(); ++i) {
    const double t = s.t_s[i];
    if (t >= 3.0 && t < 3.001) s.fn_n[i] = 40.0;
    if (t >= 3.2 && t < 3.3) s.fn_n[i] = (t >= 3.249 && t < 3.251) ? 13.0 : 10.0;
    if (t >= 3.6 && t < 3.601) s.fn_n[i] = 15.0;  // past the 0.3 s window: not an overshoot
    if (t >= 4.0 && t < 4.05 - 1e-9) s.fn_n[i] = 0.0;
    if (t >= 4.5 && t < 4.6) s.fn_n[i] = 7.5;
    if (t >= 4.8 && t < 4.801) s.fn_n[i] = 5.0;  // after the first 0.2 s of the slide
    if (t >= 6.6 && t < 6.601) s.fn_n[i] = 60.0;
  }
  return s;
}

TEST(Measures, OvershootOfTheForceStepInItsFirst300Ms) {
  const Measures m = compute_measures(shaped());
  EXPECT_NEAR(m.t_level_s, 3.2, 1e-9);
  EXPECT_NEAR(m.step_overshoot_pct, 30.0, 1e-9);
  // A force that never passes the reference overshoots by 0.
  RunSeries s = synthetic(0.0, 0);
  for (size_t i = 0; i < s.size(); ++i)
    if (s.fd_n[i] > 0) s.fn_n[i] = 9.0;
  EXPECT_NEAR(compute_measures(s).step_overshoot_pct, 0.0, 1e-12);
}

TEST(Measures, SlideStartErrorIsTheLargestOverTheFirst200Ms) {
  EXPECT_NEAR(compute_measures(shaped()).slide_start_err_n, 2.5, 1e-9);
}

TEST(Measures, MaxForceCountsTheImpactButNotTheRetreat) {
  EXPECT_NEAR(compute_measures(shaped()).max_force_n, 40.0, 1e-9);
}

TEST(Measures, ContactLostIsTheTimeWithoutForceWhileOneIsRequested) {
  EXPECT_NEAR(compute_measures(shaped()).contact_lost_s, 0.05, 1.5e-3);
  EXPECT_NEAR(compute_measures(synthetic(0.0, 0)).contact_lost_s, 0.0, 1e-12);
  // Bounces before the force request are not contact lost.
  EXPECT_NEAR(compute_measures(synthetic(0.0, 3)).contact_lost_s, 0.0, 1e-12);
}

// A ramp to its level: the level is the last value before the slide, reached at the ramp's end.
TEST(Measures, ForceLevelOfARampIsReachedAtItsEnd) {
  RunSeries s;
  for (int k = 0; k < 8000; ++k) {
    const double t = k * 1e-3;
    const double fd = t < 3.2 || t >= 6.5 ? 0.0 : std::min(20.0, 20.0 * (t - 3.2) / 0.5);
    s.push(t, 0.3, 0.0, fd > 0 ? fd + 1.0 : 0.0, 0.3, 0.0, t >= 4.5 && t < 6.5 ? 0.075 : 0.0, fd);
  }
  const Measures m = compute_measures(s);
  EXPECT_NEAR(m.t_level_s, 3.7, 1.5e-3);
  EXPECT_NEAR(m.step_overshoot_pct, 5.0, 1e-9);
  EXPECT_NEAR(m.max_force_n, 21.0, 1e-9);
}

// A measured run (no truth): the force estimator declares contact only once its filtered force
// passes its threshold, here 2 N at step 60, while the touch began at step 40 (the force left the
// noise there). The series dates the contact from step 40, so the free-motion window ends there.
TEST(SeriesBuilder, AMeasuredContactStartsWhereTheForceRoseNotAtTheEstimatorsOnset) {
  SeriesBuilder sb([](const double q[2], double tip[2]) {
    tip[0] = q[0];
    tip[1] = q[1];
  });
  foresight_msg_ReferenceSample now{};
  for (uint64_t k = 0; k < 100; ++k) {
    foresight_msg_Reference ref{};
    ref.seq = k;
    ref.horizon._length = 1;
    ref.horizon._buffer = &now;
    sb.on_reference(ref);
    foresight_msg_JointState js{};
    js.seq = k;
    js.stamp_ns = static_cast<int64_t>(k) * 1000000;
    sb.on_joint_state(js);
    foresight_msg_FilteredWrench fw{};
    fw.seq = k;
    // Noise around zero (step 39 below it), then a ramp of 0.1 N a step from step 40: 2 N at step 60.
    fw.force_n[0] = k < 40 ? ((k % 2) ? -0.03 : 0.03) : 0.1 * static_cast<double>(k - 39);
    fw.in_contact = k >= 60;
    sb.on_filtered_wrench(fw);
  }
  const RunSeries s = sb.series();
  ASSERT_EQ(s.size(), 100u);
  EXPECT_FALSE(s.from_truth);
  size_t first = s.size();
  for (size_t i = 0; i < s.size(); ++i)
    if (s.fn_n[i] > 0) { first = i; break; }
  EXPECT_EQ(first, 40u);
  EXPECT_DOUBLE_EQ(s.fn_n[50], 1.1);
  for (size_t i = 0; i < 40; ++i) EXPECT_EQ(s.fn_n[i], 0.0) << "step " << i << ": noise before the touch is no contact";
}

}  // namespace
}  // namespace foresight
