// The measures of DESIGN.md §6 on synthetic series whose answers are known.
#include <gtest/gtest.h>

#include <cmath>

#include "measures.h"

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
                          "deadline_misses", "lost_samples"})
    EXPECT_NE(j.find(std::string("\"") + key + "\""), std::string::npos) << key;
}

}  // namespace
}  // namespace foresight
