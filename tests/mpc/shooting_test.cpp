// The thesis's variational formulation solved by shooting (mpc/shooting.h, eq 5.39, Algorithm 5.1),
// closed around the model itself at 200 Hz as in §6.3.1: it tracks the free-motion segments of the
// thesis scenario, and once the impact enters its 0.05 s horizon the shooting breaks down; the
// divergence test of step 6 reports that in the status instead of a command.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "mpc/controller_config.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"
#include "config.h"
#include "mpc/shooting.h"
#include "planner/trajectory.h"

namespace foresight::mpc {
namespace {

// The model closed around the shooting solution: every period_s a solve from the model's state
// (warm-started with the previous λ0), its first command (step 8) held over the period while the
// model (RK4, 0.5 ms) moves on. Stops at the first solve that does not converge.
struct ModelLoop {
  double t_end_s = 0.0;           // time reached
  double rms_mm = 0.0;            // tip tracking error over the converged steps, mm
  int solves = 0;
  ShootingResult failed;          // the first solve that did not converge (if any)
  bool stopped = false;
  double stop_t_s = 0.0;
  bool contact_in_horizon_before = false;  // some converged solve already predicted contact
};

ModelLoop run_model(const ShootingModel& m, double t0_s, double t1_s, double period_s = 0.005) {
  const planner::Trajectory traj(thesis_scenario());
  Vec4 w = Vec4::Zero();
  Vec2 q;
  EXPECT_TRUE(plant::inverse_kinematics(m.nlp.arm, traj.at(t0_s).pos_m, &q));
  w.head<2>() = q;
  std::vector<RefSample> ref(200);
  Vec4 lam = Vec4::Zero();
  ModelLoop out;
  double se = 0.0;
  int n = 0;
  for (double t = t0_s; t < t1_s - 1e-9; t += period_s) {
    traj.sample(t, 0.0005, static_cast<int>(ref.size()), ref.data());
    ControllerInput in;
    in.q_rad = w.head<2>();
    in.qd_rad_s = w.tail<2>();
    in.ref = ref.data();
    in.ref_count = static_cast<int>(ref.size());
    in.ref_period_s = 0.0005;
    const ShootingProblem p = shooting_problem(m, in);
    const ShootingResult r = solve_shooting(m, p, lam);
    ++out.solves;
    out.t_end_s = t;
    if (r.status != ShootingStatus::kConverged) {
      out.failed = r;
      out.stopped = true;
      out.stop_t_s = t;
      break;
    }
    out.contact_in_horizon_before = out.contact_in_horizon_before || r.contact_predicted;
    lam = r.lambda0;
    const double e = (r.tip_m[0] - ref[0].pos_m).norm();
    se += e * e;
    ++n;
    // The model moves on under the held command.
    const int sub = 10;
    const double h = period_s / sub;
    auto f = [&](const Vec4& x) {
      Vec4 d;
      nlp_dynamics(m.nlp, -p.tau_friction_nm, x.data(), r.tau0_nm.data(), d.data());
      return d;
    };
    for (int i = 0; i < sub; ++i) {
      const Vec4 k1 = f(w), k2 = f(w + 0.5 * h * k1), k3 = f(w + 0.5 * h * k2), k4 = f(w + h * k3);
      w += (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  out.rms_mm = n > 0 ? 1e3 * std::sqrt(se / n) : 0.0;
  return out;
}

TEST(Shooting, TracksTheFreeMotionOfTheThesisScenario) {
  // 0.8-2.0 s: the hold at A and the constant-velocity segment A → B (0.15 m/s). With the thesis's
  // weights (eq 6.27) the torque penalty Q2 = 0.03 leaves a lag of a few mm at 0.15 m/s; a ten times
  // lighter Q2 tracks to a fraction of a millimetre. Every solve converges either way.
  ShootingModel m = thesis_shooting_model(default_controller("empi"));
  const ModelLoop thesis = run_model(m, 0.8, 2.0);
  m.nlp.q2 = Vec2(0.003, 0.003);
  const ModelLoop light = run_model(m, 0.8, 2.0);
  std::printf("free motion: %d solves, tracking RMS %.3f mm (Q2 = 0.03), %.3f mm (Q2 = 0.003)\n", thesis.solves,
              thesis.rms_mm, light.rms_mm);
  for (const ModelLoop* l : {&thesis, &light}) {
    EXPECT_FALSE(l->stopped) << "at t = " << l->stop_t_s << ": " << shooting_status_name(l->failed.status) << ", "
                             << l->failed.reason;
    EXPECT_EQ(l->solves, 240);
  }
  EXPECT_LT(thesis.rms_mm, 5.0);
  EXPECT_LT(light.rms_mm, 0.5);
}

TEST(Shooting, BreaksDownOnceTheImpactEntersTheHorizonAndSaysSo) {
  const ShootingModel m = thesis_shooting_model(default_controller("empi"));
  // 2.0-3.2 s: the approach at 0.095 m/s; the ball reaches the wall (x = 0.39) near 2.95 s, so the
  // impact enters the 0.05 s horizon near 2.9 s.
  const ModelLoop l = run_model(m, 2.0, 3.2);
  std::printf("approach: %d solves, stopped %d at t = %.3f s: %s (%s), %u corrections, residuals", l.solves,
              l.stopped, l.stop_t_s, shooting_status_name(l.failed.status), l.failed.reason.c_str(),
              l.failed.iterations);
  for (double x : l.failed.residual_history) std::printf(" %.3g", x);
  std::printf("\n");
  ASSERT_TRUE(l.stopped);
  EXPECT_NE(l.failed.status, ShootingStatus::kConverged);
  EXPECT_FALSE(l.failed.reason.empty());
  EXPECT_GT(l.stop_t_s, 2.8);  // free approach first: tracked
  EXPECT_LT(l.stop_t_s, 3.0);
  EXPECT_TRUE(l.failed.contact_predicted);  // the shot that broke saw the wall
  // No garbage: a solve that did not converge carries no command and no trajectory.
  EXPECT_EQ(l.failed.tau0_nm, Vec2::Zero());
  EXPECT_TRUE(l.failed.tip_m.empty());
}

TEST(Shooting, ConvergesInAFewNewtonCorrectionsInFreeMotion) {
  // Newton on λ0 (Algorithm 5.1, steps 4-5) from λ0 = 0, the tip 1 mm off the reference.
  const ShootingModel m = thesis_shooting_model(default_controller("empi"));
  const planner::Trajectory traj(thesis_scenario());
  std::vector<RefSample> ref(200);
  traj.sample(1.5, 0.0005, 200, ref.data());
  Vec2 q;
  ASSERT_TRUE(plant::inverse_kinematics(m.nlp.arm, ref[0].pos_m + Vec2(0.001, 0.0), &q));
  ControllerInput in;
  in.q_rad = q;
  in.ref = ref.data();
  in.ref_count = 200;
  in.ref_period_s = 0.0005;
  const ShootingResult r = solve_shooting(m, shooting_problem(m, in), Vec4::Zero());
  ASSERT_EQ(r.status, ShootingStatus::kConverged) << r.reason;
  ASSERT_GE(r.residual_history.size(), 2u);
  EXPECT_LT(r.residual, m.tolerance);
  EXPECT_LE(r.iterations, 6u);
  EXPECT_TRUE(std::isfinite(r.cost));
  EXPECT_FALSE(r.contact_predicted);
}

}  // namespace
}  // namespace foresight::mpc
