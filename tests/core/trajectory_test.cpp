// The thesis scenario's reference (docs/design.md §5).
#include <gtest/gtest.h>

#include "planner/planner_config.h"
#include "planner/trajectory.h"

namespace foresight::planner {
namespace {

TEST(Trajectory, ThesisScenarioPassesThroughItsPoints) {
  const Trajectory t(thesis_scenario());
  EXPECT_NEAR(t.at(0.5).pos_m[0], 0.30, 1e-12);
  EXPECT_NEAR(t.at(0.5).pos_m[1], 0.10, 1e-12);
  EXPECT_NEAR(t.at(1.5).pos_m[1], 0.025, 1e-12);     // halfway A -> B
  EXPECT_NEAR(t.at(1.5).vel_m_s[1], -0.15, 1e-12);   // 0.15 m in 1 s
  EXPECT_NEAR(t.at(2.5).pos_m[0], 0.3475, 1e-12);
  EXPECT_NEAR(t.at(3.5).pos_m[0], 0.395, 1e-12);
  EXPECT_DOUBLE_EQ(t.at(3.1).force_n, 0.0);           // step at 3.2 s
  EXPECT_DOUBLE_EQ(t.at(3.3).force_n, 10.0);
  EXPECT_NEAR(t.at(5.5).pos_m[1], 0.025, 1e-12);     // sliding
  EXPECT_DOUBLE_EQ(t.at(5.5).force_n, 10.0);
  EXPECT_DOUBLE_EQ(t.at(6.7).force_n, 0.0);
  EXPECT_NEAR(t.at(7.5).pos_m[0], 0.30, 1e-12);
  EXPECT_DOUBLE_EQ(t.duration_s(), 8.0);
}

TEST(Trajectory, PositionIsContinuousAtSegmentEnds) {
  const Trajectory t(thesis_scenario());
  for (double te : {1.0, 2.0, 3.0, 4.5, 6.5, 7.0}) {
    EXPECT_NEAR((t.at(te - 1e-9).pos_m - t.at(te).pos_m).norm(), 0.0, 1e-6) << te;
  }
}

TEST(Trajectory, HorizonSamplesAreSpacedInTime) {
  const Trajectory t(thesis_scenario());
  RefSample h[5];
  t.sample(1.0, 0.01, 5, h);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(h[i].pos_m[1], t.at(1.0 + 0.01 * i).pos_m[1], 1e-12);
}

}  // namespace
}  // namespace foresight::planner
