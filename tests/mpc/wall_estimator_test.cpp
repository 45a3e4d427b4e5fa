// The wall estimator (mpc/wall_estimator.h): stiffness and position from
// quasi-static pairs of tip position and measured force.
#include "mpc/wall_estimator.h"

#include <gtest/gtest.h>

#include <cmath>

namespace foresight::mpc {
namespace {

WallEstimatorParams params() {
  WallEstimatorParams p;
  p.prior_stiffness_n_m = 5e4;
  p.radius_m = 0.01;
  p.delay_s = 0.012;
  p.period_s = 0.001;
  p.forgetting = 0.9995;
  p.stiffness_sigma = 4.0;
  p.wall_sigma_m = 2e-5;
  return p;
}

// Holds the tip at depth_m into a wall of stiffness k at wall_x for `steps`
// steps (force exact).
void hold(WallEstimator* e, double wall_x, double k, double depth_m, int steps) {
  const double x = wall_x - 0.01 + depth_m;
  for (int i = 0; i < steps; ++i) e->update(x, 0.0, k * depth_m, true);
}

TEST(WallEstimator, FindsStiffnessAndWallFromTwoForceLevels) {
  // True wall 0.3 mm beyond and 4× stiffer than believed.
  const double wall = 0.4003, k = 2e5;
  WallEstimator e(params());
  e.reset(0.40);
  e.restart(0.40025);                // the onset, 50 µm short of the truth
  hold(&e, wall, k, 1.0 / k, 300);   // 1 N preload
  hold(&e, wall, k, 10.0 / k, 300);  // 10 N hold
  EXPECT_NEAR(e.stiffness_n_m(), k, 0.02 * k);
  EXPECT_NEAR(e.wall_x_m(), wall, 2e-6);
  EXPECT_GT(e.updates(), 500u);
  EXPECT_EQ(e.bounded(), 0u);
}

TEST(WallEstimator, OneForceLevelMovesTheEstimateToExplainTheForce) {
  // Whatever split between K and the wall one level allows, the model must
  // reproduce that force.
  const double wall = 0.40, k = 2e5, depth = 5.0 / k;
  WallEstimator e(params());
  e.reset(wall);
  e.restart(wall);
  hold(&e, wall, k, depth, 300);
  const double predicted = e.stiffness_n_m() * (wall - 0.01 + depth + 0.01 - e.wall_x_m());
  EXPECT_NEAR(predicted, 5.0, 0.05);
  EXPECT_GT(e.stiffness_n_m(),
            5e4);  // the stiffer-wall explanation takes its share
}

TEST(WallEstimator, IgnoresTransientsAndFreeMotion) {
  WallEstimator e(params());
  e.reset(0.40);
  // Force rising 0.1 N per step: never quasi-static.
  for (int i = 0; i < 200; ++i) e.update(0.39001, 0.0, 1.0 + 0.1 * i, true);
  EXPECT_EQ(e.updates(), 0u);
  // Steady, but the force estimator reports no contact, or the force is below
  // the floor.
  for (int i = 0; i < 200; ++i) e.update(0.39001, 0.0, 5.0, false);
  for (int i = 0; i < 200; ++i) e.update(0.39001, 0.0, 0.5, true);
  // Steady, but the tip leaves the wall (unloading branch of the restitution
  // law).
  for (int i = 0; i < 200; ++i) e.update(0.39001, -0.01, 5.0, true);
  EXPECT_EQ(e.updates(), 0u);
  EXPECT_DOUBLE_EQ(e.stiffness_n_m(), 5e4);
  EXPECT_DOUBLE_EQ(e.wall_x_m(), 0.40);
}

// A stiff wall (K ×10) held at steady forces while the computed tip position jitters by 8 µm (two
// encoder counts, as while the tip slides): the gate 0.3 N / K̂ is 6 µm at the prior and 0.6 µm at
// the true K, so without a floor no pair passes and K̂ stays at the prior; with the 10 µm floor
// the fit takes the pairs and finds the stiffness.
TEST(WallEstimator, TheGateFloorFeedsTheFitOnAStiffWallWhileTheTipJitters) {
  const double wall = 0.40, k = 5e5, depth = 5.0 / k;
  for (double floor_m : {0.0, 1e-5}) {
    WallEstimatorParams p = params();
    p.steady_floor_m = floor_m;
    WallEstimator e(p);
    e.reset(wall);
    e.restart(wall);
    const double x = wall - 0.01 + depth;
    // One level first, then a second: two force levels tell K from the wall.
    for (int i = 0; i < 600; ++i) e.update(x + ((i / 3) % 2 ? 8e-6 : 0.0), 0.0, 5.0, true);
    for (int i = 0; i < 600; ++i) e.update(x + 1e-5 + ((i / 3) % 2 ? 8e-6 : 0.0), 0.0, 5.0 + k * 1e-5, true);
    SCOPED_TRACE("floor " + std::to_string(floor_m));
    if (floor_m == 0.0) {
      EXPECT_EQ(e.updates(), 0u);
      EXPECT_DOUBLE_EQ(e.stiffness_n_m(), 5e4);
    } else {
      EXPECT_GT(e.updates(), 100u);
      EXPECT_GT(e.stiffness_n_m(), 2.5e5);  // moved most of the way from 5·10⁴ to 5·10⁵
    }
  }
}

TEST(WallEstimator, OneStraySampleCannotCollapseTheStiffness) {
  WallEstimatorParams p = params();
  p.steady_n = 1e9;  // let every sample through the gate
  WallEstimator e(p);
  e.reset(0.40);
  const double k0 = e.stiffness_n_m();
  // A tip 0.5 mm deep reading almost no force: the data say "much softer".
  for (int i = 0; i < 13; ++i) e.update(0.3905, 0.0, 1.0, true);
  EXPECT_GE(e.stiffness_n_m(), k0 * std::exp(-p.max_log_step) * (1 - 1e-12));
  EXPECT_GT(e.limited(), 0u);
}

TEST(WallEstimator, KnowsTheDeepestRecentTipPosition) {
  WallEstimator e(params());
  e.reset(0.40);
  for (int i = 0; i < 20; ++i) e.update(0.380 + 1e-4 * i, 0.0, 0.0, true);  // moving in
  EXPECT_DOUBLE_EQ(e.max_recent_x_m(1), 0.380 + 1e-4 * 19);
  for (int i = 0; i < 5; ++i) e.update(0.381, 0.0, 0.0, true);  // backed off
  EXPECT_DOUBLE_EQ(e.max_recent_x_m(5), 0.381);
  EXPECT_DOUBLE_EQ(e.max_recent_x_m(13), 0.380 + 1e-4 * 19);
}

TEST(WallEstimator, AnUncertainRestartFindsAWallNearerThanBelieved) {
  // The wall 0.3 mm nearer than the restart puts it, the stiffness as believed, the tip held 15 N
  // deep: restarted with the position uncertain to 0.6 mm the fit moves the wall, keeps K.
  const double wall = 0.3997, k = 5e4, depth = 15.0 / k;
  WallEstimator e(params());
  e.reset(0.40);
  e.restart(0.40, 6e-4);
  hold(&e, wall, k, depth, 300);
  EXPECT_GT(e.updates(), 200u);
  EXPECT_NEAR(e.stiffness_n_m(), k, 0.2 * k);
  EXPECT_NEAR(e.wall_x_m(), wall, 2e-5);
}

}  // namespace
}  // namespace foresight::mpc
