// Unit facts of the predictors and the scalar/two-variable minimizers (mpc/predictor.h, brent.h,
// bfgs_min.h, joint_predictor.h).
#include <gtest/gtest.h>

#include <cmath>

#include "mpc/bfgs_min.h"
#include "mpc/brent.h"
#include "mpc/joint_predictor.h"
#include "mpc/predictor.h"
#include "plant/contact.h"

namespace foresight::mpc {
namespace {

PredictorProblem free_problem(int steps) {
  PredictorProblem p;
  p.steps = steps;
  p.step_s = 0.0005;
  p.x0_m = Vec2(0.30, -0.05);
  p.v0_m_s = Vec2(0.1, -0.2);
  p.mx_inv << 0.5, 0.2, 0.2, 1.5;
  p.wall.x_wall_m = 10.0;  // far away: free flight
  p.q1 = {1, 1, 1, 1, 1};
  return p;
}

// Free flight with a constant command: the semi-implicit Euler predictor is exactly
// v_k = v0 + k h c, x_k = x0 + k h v0 + h² c k(k+1)/2, and within ½ h t |c| of the analytic
// x0 + v0 t + ½ c t² (a first-order method).
TEST(CartesianPredictor, FreeFlightMatchesTheDiscreteAndAnalyticSolutions) {
  const int n = 40;
  const PredictorProblem p = free_problem(n);
  const Vec2 c(3.0, -7.0);
  RolloutInfo info;
  rollout_cost(p, c, &info);
  const double h = p.step_s, t = n * h;
  const Vec2 x_disc = p.x0_m + n * h * p.v0_m_s + h * h * c * (n * (n + 1) / 2.0);
  const Vec2 x_exact = p.x0_m + p.v0_m_s * t + 0.5 * c * t * t;
  EXPECT_NEAR((info.x_end_m - x_disc).norm(), 0.0, 1e-13);
  EXPECT_NEAR((info.v_end_m_s - (p.v0_m_s + c * t)).norm(), 0.0, 1e-13);
  EXPECT_LE((info.x_end_m - x_exact).norm(), 0.5 * h * t * c.norm() * (1 + 1e-9));
  EXPECT_FALSE(info.contact);
}

// The Gauss-Newton sensitivities (forward-mode duals) agree with central differences of the cost,
// in free flight and through the contact law and surface friction.
TEST(CartesianPredictor, SensitivitiesMatchFiniteDifferences) {
  for (double wall : {10.0, 0.3105}) {
    PredictorProblem p = free_problem(40);
    p.wall.x_wall_m = wall;
    p.v0_m_s = Vec2(0.05, 0.02);
    p.q1 = {2e5, 2e5, 200, 200, 50};
    for (int i = 0; i < p.steps; ++i) {
      p.rx[i] = 0.3002;
      p.ry[i] = -0.05;
      p.rf[i] = 5.0;
    }
    const Vec2 c(2.0, 1.0);
    Mat2 hm;
    Vec2 g;
    RolloutInfo info;
    const double f0 = rollout_gauss_newton(p, c, &hm, &g, &info);
    EXPECT_NEAR(f0, rollout_cost(p, c, nullptr), 1e-9 * (1 + f0));
    for (int k = 0; k < 2; ++k) {
      const double e = 1e-6;
      Vec2 a = c, b = c;
      a[k] += e;
      b[k] -= e;
      const double fd = (rollout_cost(p, a, nullptr) - rollout_cost(p, b, nullptr)) / (2 * e);
      EXPECT_NEAR(2 * g[k], fd, 1e-4 * (1 + std::abs(fd))) << "wall " << wall << " k " << k;
    }
    if (wall < 1) {
      EXPECT_TRUE(info.contact);
    }
  }
}

// The predictor's normal load is the plant's contact law (plant/contact.h), loading and unloading,
// in the rollout's Dual2 as in double.
TEST(CartesianPredictor, NormalLoadIsThePlantContactLaw) {
  const WallModel w;
  for (double d : {-1e-4, 0.0, 1e-5, 2e-4}) {
    for (double vd : {0.01, 0.0, -0.0005, -0.0015, -0.01}) {
      const double x = w.x_wall_m - w.radius_m + d;
      const double plant_n = plant::normal_force(w, plant::penetration(w, x), vd, w.restitution);
      EXPECT_EQ(plant::tip_normal_load(w, x, vd), plant_n) << d << " " << vd;
      EXPECT_EQ(value(plant::tip_normal_load(w, Dual2(x, 1.0, 0.0), Dual2(vd, 0.0, 1.0))), plant_n) << d << " " << vd;
    }
  }
}

// A contact inside the horizon shows in the zero-command response: a tip moving at 0.1 m/s towards
// a wall 1 mm away is pushed back (ends with a positive load or moving away).
TEST(CartesianPredictor, SeesTheImpactInsideTheHorizon) {
  PredictorProblem p = free_problem(40);
  p.x0_m = Vec2(0.389, 0.0);
  p.v0_m_s = Vec2(0.1, 0.0);
  p.wall.x_wall_m = 0.40;
  RolloutInfo info;
  rollout_cost(p, Vec2::Zero(), &info);
  EXPECT_TRUE(info.contact);
  EXPECT_LT(info.v_end_m_s[0], 0.1);
}

TEST(Brent, FindsAKnownMinimum) {
  int calls = 0;
  auto f = [&](double x) {
    ++calls;
    return (x - 1.3) * (x - 1.3) + 2.0 + 0.1 * std::pow(x - 1.3, 4);
  };
  const ScalarMin m = brent_minimize(f, -5.0, 5.0, 1e-8, 100);
  EXPECT_NEAR(m.x, 1.3, 1e-6);
  EXPECT_NEAR(m.f, 2.0, 1e-10);
  EXPECT_EQ(static_cast<int>(m.evaluations), calls);
  EXPECT_LT(m.evaluations, 30u);
}

TEST(Brent, StopsAtTheBoundWhenTheMinimumIsOutside) {
  const ScalarMin m = brent_minimize([](double x) { return (x - 7.0) * (x - 7.0); }, -2.0, 3.0, 1e-7, 100);
  EXPECT_NEAR(m.x, 3.0, 1e-5);
}

TEST(Bfgs, MinimizesAQuadratic) {
  Mat2 a;
  a << 4.0, 1.0, 1.0, 3.0;
  const Vec2 b(1.0, 2.0);
  auto f = [&](const Vec2& x) { return 0.5 * x.dot(a * x) - b.dot(x) + 3.0; };
  const Vec2 xs = a.inverse() * b;
  const BfgsResult r = bfgs_minimize(f, Vec2(5.0, -4.0), Vec2(-10, -10), Vec2(10, 10), 50, 1e-12);
  EXPECT_NEAR((r.x - xs).norm(), 0.0, 1e-5);
  EXPECT_NEAR(r.f, f(xs), 1e-9);
}

TEST(Bfgs, RespectsTheBox) {
  auto f = [](const Vec2& x) { return (x - Vec2(3.0, -3.0)).squaredNorm(); };
  const BfgsResult r = bfgs_minimize(f, Vec2::Zero(), Vec2(-1, -1), Vec2(1, 1), 50, 1e-12);
  EXPECT_NEAR(r.x[0], 1.0, 1e-9);
  EXPECT_NEAR(r.x[1], -1.0, 1e-9);
}

// Joint-space and Cartesian predictors agree in free flight for a short horizon when the joint
// torque corresponds to the same Cartesian acceleration (eq 5.45 vs 5.58 with N compensated).
TEST(JointPredictor, AgreesWithTheCartesianPredictorInFreeFlight) {
  JointProblem jp;
  jp.steps = 10;
  jp.q0_rad = Vec2(-0.3, 1.6);
  jp.qd0_rad_s = Vec2::Zero();
  jp.wall.x_wall_m = 10.0;
  jp.q1 = {1, 1, 0, 0, 0};
  PredictorProblem cp;
  cp.steps = 10;
  cp.x0_m = plant::forward_kinematics(jp.arm, jp.q0_rad);
  const Mat2 j = plant::jacobian(jp.arm, jp.q0_rad);
  const Mat2 m = plant::mass_matrix(jp.arm, jp.q0_rad);
  cp.mx_inv = j * m.inverse() * j.transpose();
  cp.wall.x_wall_m = 10.0;
  cp.q1 = {1, 1, 0, 0, 0};
  const Vec2 c(1.0, 0.5);
  const Vec2 tau = m * j.inverse() * c;  // q̇0 = 0: J̇q̇ = 0
  // Both costs measure the displacement from the start: Σ |x_k − x0|².
  for (int i = 0; i < 10; ++i) {
    cp.rx[i] = jp.rx[i] = cp.x0_m[0];
    cp.ry[i] = jp.ry[i] = cp.x0_m[1];
  }
  const double cost_c = rollout_cost(cp, c, nullptr);
  const double cost_j = joint_rollout_cost(jp, tau);
  EXPECT_GT(cost_c, 0);
  EXPECT_NEAR(cost_j / cost_c, 1.0, 0.02);
}

}  // namespace
}  // namespace foresight::mpc
