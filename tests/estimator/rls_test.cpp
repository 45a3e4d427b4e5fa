// RLS identification on synthetic data from known θ: recovery, tracking of a parameter step with
// forgetting, no wind-up without excitation, and the estimator's status (rls_convergence): converged
// after exciting data, not after data that does not excite or for an estimate that is no arm.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

#include "arm_sim.h"
#include "estimator/estimator_config.h"
#include "estimator/rls.h"

namespace foresight::estimator {
namespace {

using testing::ArmSim;
using testing::JointReference;
using testing::truth;
using Vec2 = Eigen::Vector2d;

config::RlsConfig rls_config(double forgetting, double actuator_hz) {
  config::RlsConfig c = default_rls();
  c.set_forgetting(forgetting);
  c.set_actuator_bandwidth_hz(actuator_hz);
  // Start away from the truth, so that recovery is not inherited from θ0.
  c.clear_theta0();
  for (double t : {0.5, 0.05, 0.05, 0.0, 0.0}) c.add_theta0(t);
  return c;
}

// Runs `seconds` of tracking; the applied command is quantized to steps of tau_lsb (0: none).
// The estimator sees the command plus white noise of σ tau_noise (if rng is given).
void run(ArmSim* sim, const JointReference& ref, const RlsModel& m, RlsData* d, double seconds,
         const Vec2& tau_lsb = Vec2::Zero(), const Vec2& tau_noise = Vec2::Zero(), std::mt19937_64* rng = nullptr) {
  const int n = static_cast<int>(std::lround(seconds / sim->period_s));
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    const Vec2 qm = sim->q_meas();
    const Vec2 u = testing::track(*sim, ref, qm, sim->qd);
    Vec2 seen = u;
    if (rng) seen += Vec2(tau_noise[0] * n01(*rng), tau_noise[1] * n01(*rng));
    rls_step(m, d, qm, seen);
    Vec2 applied = u;
    for (int j = 0; j < 2; ++j)
      if (tau_lsb[j] > 0) applied[j] = tau_lsb[j] * std::round(u[j] / tau_lsb[j]);
    sim->step(applied);
  }
}

TEST(Rls, RecoversThetaFromSyntheticData) {
  const RlsModel m = make_rls_model(rls_config(1.0, 0.0));
  RlsData d = make_rls_data(m);
  ArmSim sim;
  JointReference ref;
  run(&sim, ref, m, &d, 30.0);
  const Vec5 th = d.rls.theta, tr = truth();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(th[i], tr[i], 0.01 * tr[i]) << "theta" << i + 1;
  EXPECT_NEAR(th[4], tr[4], 0.10 * tr[4]) << "theta5";
  EXPECT_GT(d.rls.updates, 10000u);
}

TEST(Rls, RecoversThetaThroughAmplifierLagAndTorqueQuantization) {
  // The plant's 120 Hz amplifier and 8-bit command steps (0.70 N·m joint 1, 0.078 N·m joint 2).
  const RlsModel m = make_rls_model(rls_config(1.0, 120.0));
  RlsData d = make_rls_data(m);
  ArmSim sim;
  sim.actuator_hz = 120.0;
  JointReference ref;
  run(&sim, ref, m, &d, 60.0, Vec2(180.0 / 255.0, 20.0 / 255.0));
  const Vec5 th = d.rls.theta, tr = truth();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(th[i], tr[i], 0.01 * tr[i]) << "theta" << i + 1;
  EXPECT_NEAR(th[4], tr[4], 0.10 * tr[4]) << "theta5";
}

TEST(Rls, ForgettingTracksAStepChangeOfAParameter) {
  const RlsModel m = make_rls_model(rls_config(0.999, 0.0));
  RlsData d = make_rls_data(m);
  ArmSim sim;
  JointReference ref;
  run(&sim, ref, m, &d, 20.0);
  EXPECT_NEAR(d.rls.theta[0], 0.833, 0.01 * 0.833);
  // A payload: θ1 grows by 20 % (the feed-forward keeps the old model; the PD copes).
  const Vec5 before = sim.theta;
  sim.theta[0] *= 1.2;
  ref.q0 = sim.q;
  run(&sim, ref, m, &d, 10.0);
  EXPECT_NEAR(d.rls.theta[0], 1.2 * before[0], 0.02 * 1.2 * before[0]) << "θ1 follows the step";
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(d.rls.theta[i], before[i], 0.03 * before[i]) << "theta" << i + 1;
}

TEST(Rls, NoUpdateAndNoWindUpWithoutMotion) {
  const RlsModel m = make_rls_model(rls_config(0.999, 0.0));
  RlsData d = make_rls_data(m);
  ArmSim sim;
  JointReference ref;
  ref.scale = 0.0;  // hold still: friction holds, no joint moves
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int k = 0; k < 60000; ++k) rls_step(m, &d, sim.q_meas(), Vec2(noise(rng), 0.1 * noise(rng)));
  EXPECT_EQ(d.rls.updates, 0u);
  EXPECT_TRUE(d.rls.theta.isApprox(m.theta0));
  EXPECT_NEAR(d.rls.p.trace(), 5.0 * m.covariance_init, 1e-9);
}

// Identified first, then both joints at constant speed: q̈ ≈ 0, so θ1 and θ2 are no longer
// excited; fast forgetting (0.2 s memory) would inflate their covariance. White torque noise. (The
// amplifier's unmeasured torque steps are not used here: at constant speed they drive a limit cycle
// whose accelerations they cause, an errors-in-variables bias no covariance bound can remove.)
struct PoorExcitationRun {
  Vec5 identified, lo, hi;
  double max_trace = 0;
  uint64_t updates_during = 0;
  explicit PoorExcitationRun(const config::RlsConfig& c) {
    const RlsModel m = make_rls_model(c);
    RlsData d = make_rls_data(m);
    ArmSim sim;
    JointReference ref;
    const Vec2 noise(0.2, 0.02);
    std::mt19937_64 rng(11);
    run(&sim, ref, m, &d, 20.0, Vec2::Zero(), noise, &rng);
    identified = lo = hi = d.rls.theta;
    ref.scale = 0.0;
    ref.w = Vec2(0.4, -0.6);
    ref.q0 = sim.q - ref.w * sim.t_s;
    const uint64_t before = d.rls.updates;
    for (int s = 0; s < 60; ++s) {
      run(&sim, ref, m, &d, 1.0, Vec2::Zero(), noise, &rng);
      max_trace = std::max(max_trace, d.rls.p.trace());
      lo = lo.cwiseMin(d.rls.theta);
      hi = hi.cwiseMax(d.rls.theta);
      EXPECT_TRUE(d.rls.p.allFinite());
      Eigen::SelfAdjointEigenSolver<Mat5> es(d.rls.p);
      EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "P stays positive definite";
    }
    updates_during = d.rls.updates - before;
  }
};

TEST(Rls, PoorExcitationDoesNotWindUp) {
  const config::RlsConfig c = rls_config(0.995, 0.0);
  const PoorExcitationRun r(c);
  EXPECT_LE(r.max_trace, c.covariance_max() * (1 + 1e-9));
  const Vec5 tr = truth();
 for (int i = 0; i < 5; ++i) {
    EXPECT_LT(r.hi[i] - r.lo[i], (i < 4 ? 0.01 : 0.1) * tr[i]) << "theta" << i + 1 << " drifted over [" << r.lo[i] << ", " << r.hi[i] << "]";
  }
}

TEST(Rls, CovarianceStaysBoundedEvenWithoutTheExcitationGate) {
  // Gate off: every sample with both joints moving updates, with forgetting. P tends to
  // covariance_max/5 along θ1, θ2 and never exceeds the trace bound (the estimate does drift then:
  // the gate is what stops that).
  config::RlsConfig c = rls_config(0.995, 0.0);
  c.set_min_accel_rad_s2(0.0);
  const PoorExcitationRun r(c);
  EXPECT_GT(r.updates_during, 50000u);
  EXPECT_LE(r.max_trace, c.covariance_max() * (1 + 1e-9));
  EXPECT_GT(r.max_trace, 0.3 * c.covariance_max()) << "forgetting did inflate P towards the bound";
}

TEST(RlsConvergence, ExcitingDataConverges) {
  const RlsModel m = make_rls_model(rls_config(1.0, 0.0));
  RlsData d = make_rls_data(m);
  ArmSim sim;
  JointReference ref;
  run(&sim, ref, m, &d, 30.0);
  const RlsConvergence c = rls_convergence(m, d.rls.theta, d.rls.p, d.rls.updates);
  EXPECT_TRUE(c.converged) << c.detail;
  EXPECT_EQ(c.detail, "converged");
}

TEST(RlsConvergence, AStillArmIsNotConvergedThoughThetaZeroIsTheTruth) {
  config::RlsConfig cfg = rls_config(1.0, 0.0);
  cfg.clear_theta0();
  for (int i = 0; i < 5; ++i) cfg.add_theta0(truth()[i]);
  const RlsModel m = make_rls_model(cfg);
  RlsData d = make_rls_data(m);
  ArmSim sim;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int k = 0; k < 20000; ++k) rls_step(m, &d, sim.q_meas(), Vec2(noise(rng), 0.1 * noise(rng)));
  ASSERT_EQ(d.rls.updates, 0u);
  const RlsConvergence c = rls_convergence(m, d.rls.theta, d.rls.p, d.rls.updates);
  EXPECT_FALSE(c.converged);
  EXPECT_NE(c.detail.find("0 updates"), std::string::npos) << c.detail;
}

TEST(RlsConvergence, ConstantSpeedWithForgettingLeavesTheInertiasUnknown) {
  // Identified, then a minute at constant joint speed with the gate off: every sample updates, but
  // none excites θ1, θ2 (q̈ ≈ 0), and forgetting lets their covariance grow to its bound.
  config::RlsConfig cfg = rls_config(0.995, 0.0);
  cfg.set_min_accel_rad_s2(0.0);
  const RlsModel m = make_rls_model(cfg);
  RlsData d = make_rls_data(m);
  ArmSim sim;
  JointReference ref;
  const Vec2 noise(0.2, 0.02);
  std::mt19937_64 rng(11);
  run(&sim, ref, m, &d, 20.0, Vec2::Zero(), noise, &rng);
  const RlsConvergence identified = rls_convergence(m, d.rls.theta, d.rls.p, d.rls.updates);
  EXPECT_TRUE(identified.converged) << identified.detail;
  ref.scale = 0.0;
  ref.w = Vec2(0.4, -0.6);
  ref.q0 = sim.q - ref.w * sim.t_s;
  run(&sim, ref, m, &d, 60.0, Vec2::Zero(), noise, &rng);
  const RlsConvergence c = rls_convergence(m, d.rls.theta, d.rls.p, d.rls.updates);
  EXPECT_FALSE(c.converged) << "theta " << d.rls.theta.transpose();
  // The covariance alone says so: the same P at the true θ still fails on a standard deviation.
  const RlsConvergence at_truth = rls_convergence(m, truth(), d.rls.p, d.rls.updates);
  EXPECT_FALSE(at_truth.converged);
  EXPECT_NE(at_truth.detail.find("sd(theta"), std::string::npos) << at_truth.detail;
}

TEST(RlsConvergence, AnEstimateThatIsNoArmIsNotConvergedHoweverSmallItsCovariance) {
  const RlsModel m = make_rls_model(default_rls());
  const Mat5 p = Mat5::Identity() * 1e-10;
  Vec5 nonsense;  // a real-time run's end (issue 26): mass matrix indefinite, friction below zero
  nonsense << 0.258, 0.071, 0.19, 3.92, -0.02;
  RlsConvergence c = rls_convergence(m, nonsense, p, 100000);
  EXPECT_FALSE(c.converged);
  EXPECT_NE(c.detail.find("no arm"), std::string::npos) << c.detail;
  Vec5 negative_friction = truth();
  negative_friction[4] = -0.02;
  c = rls_convergence(m, negative_friction, p, 100000);
  EXPECT_FALSE(c.converged);
  EXPECT_NE(c.detail.find("theta5"), std::string::npos) << c.detail;
  c = rls_convergence(m, truth(), p, 100000);
  EXPECT_TRUE(c.converged) << c.detail;
  c = rls_convergence(m, truth(), p, 10);
  EXPECT_FALSE(c.converged) << "10 updates are too few";
  Vec5 nan = truth();
  nan[2] = NAN;
  EXPECT_FALSE(rls_convergence(m, nan, p, 100000).converged);
}

}  // namespace
}  // namespace foresight::estimator
