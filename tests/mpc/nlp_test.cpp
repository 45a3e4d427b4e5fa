// Facts of the full-horizon NLP (mpc/nlp.h, eq 5.34-5.36): the adjoint gradient is the objective's
// derivative, the solve improves on the zero torque and on the best constant torque (the mean-level
// law's feasible point), the torque bounds hold and bind, and a solve is deterministic.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "mpc/controller_config.h"
#include "mpc/nlp.h"

namespace foresight::mpc {
namespace {

NlpModel default_model() { return nlp_model(default_controller("empi")); }

// The problem of a tip at `tip` moving at `vel`, the reference starting at ref0 and moving at ref_vel
// with normal force ref_f (samples every 1 ms).
NlpProblem problem_at(const NlpModel& m, Vec2 tip, Vec2 vel, Vec2 ref0, Vec2 ref_vel, double ref_f) {
  Vec2 q;
  EXPECT_TRUE(plant::inverse_kinematics(m.arm, tip, &q));
  std::vector<RefSample> ref(200);
  for (size_t i = 0; i < ref.size(); ++i) {
    ref[i].pos_m = ref0 + ref_vel * (0.001 * static_cast<double>(i));
    ref[i].vel_m_s = ref_vel;
    ref[i].force_n = ref_f;
  }
  ControllerInput in;
  in.q_rad = q;
  in.qd_rad_s = plant::jacobian(m.arm, q).inverse() * vel;
  in.ref = ref.data();
  in.ref_count = static_cast<int>(ref.size());
  in.ref_period_s = 0.001;
  return nlp_problem(m, in);
}

// Free motion near A, moving down, the reference a few mm off.
NlpProblem free_problem(const NlpModel& m) {
  return problem_at(m, Vec2(0.30, 0.02), Vec2(0.0, -0.15), Vec2(0.302, 0.018), Vec2(0.0, -0.15), 0.0);
}
// Pressed 0.25 mm into the wall (x_wall − R = 0.39), sliding up along it, 10 N requested.
NlpProblem contact_problem(const NlpModel& m) {
  return problem_at(m, Vec2(0.39025, -0.02), Vec2(0.002, 0.075), Vec2(0.3903, -0.02), Vec2(0.0, 0.075), 10.0);
}
// Pressed 0.2 mm into the wall nearly at rest (the joints inside the friction's regularization
// band, where its tanh and Stribeck excess bend), 10 N requested, with a disturbance estimate.
NlpProblem hold_problem(const NlpModel& m) {
  NlpProblem p = problem_at(m, Vec2(0.3902, -0.05), Vec2(1e-4, 5e-4), Vec2(0.3902, -0.05), Vec2::Zero(), 10.0);
  set_disturbance(m, Vec2(0.4, -0.3), &p);
  return p;
}

// A seeded random sequence inside the bounds (a fraction of each limit).
std::vector<double> random_torques(const NlpModel& m, uint64_t seed, double fraction) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> t(static_cast<size_t>(2 * m.steps));
  for (size_t i = 0; i < t.size(); ++i) t[i] = fraction * m.limit_nm[static_cast<int>(i % 2)] * u(rng);
  return t;
}

// ‖g − g_fd‖ / ‖g‖ with central differences of step h.
double gradient_error(const NlpModel& m, const NlpProblem& p, std::vector<double> tau, double h) {
  std::vector<double> g(tau.size());
  nlp_objective(m, p, tau.data(), g.data());
  double num = 0.0, den = 0.0;
  for (size_t i = 0; i < tau.size(); ++i) {
    const double t0 = tau[i];
    tau[i] = t0 + h;
    const double fp = nlp_objective(m, p, tau.data(), nullptr);
    tau[i] = t0 - h;
    const double fm = nlp_objective(m, p, tau.data(), nullptr);
    tau[i] = t0;
    const double fd = (fp - fm) / (2.0 * h);
    num += (g[i] - fd) * (g[i] - fd);
    den += g[i] * g[i];
  }
  return std::sqrt(num / den);
}

std::vector<double> pressing_torques(const NlpModel& m, const NlpProblem& pc, double fraction = 0.002);

TEST(Nlp, GradientMatchesFiniteDifferencesInFreeMotionInContactAndNearRest) {
  const NlpModel m = default_model();
  ASSERT_EQ(m.steps, 20);
  const NlpProblem pf = free_problem(m), pc = contact_problem(m), ph = hold_problem(m);
  // In contact: the torque that holds about 12 N on the wall (Jᵀ f + the model's friction) plus a
  // small random part, so that the tip stays pressed over the horizon.
  const std::vector<double> tf = random_torques(m, 1, 0.05);
  const std::vector<double> tc = pressing_torques(m, pc), th = pressing_torques(m, ph, 0.01);
  NlpTrajectory tr;
  nlp_objective(m, pc, tc.data(), nullptr, &tr);
  ASSERT_GT(*std::min_element(tr.force_n.begin(), tr.force_n.end()), 1.0) << "the contact case left the wall";
  nlp_objective(m, ph, th.data(), nullptr, &tr);
  ASSERT_GT(*std::min_element(tr.force_n.begin(), tr.force_n.end()), 1.0) << "the hold case left the wall";
  // Near rest the joints stay inside the friction's regularization band for some of the horizon.
  double slowest = 1e9;
  for (const Vec2& qd : tr.qd_rad_s) slowest = std::min(slowest, qd.cwiseAbs().minCoeff());
  ASSERT_LT(slowest, m.friction_band_rad_s) << "the hold case never comes near rest";
  nlp_objective(m, pf, tf.data(), nullptr, &tr);
  ASSERT_EQ(*std::max_element(tr.force_n.begin(), tr.force_n.end()), 0.0) << "the free case touched the wall";
  EXPECT_LT(gradient_error(m, pf, tf, 1e-4), 1e-5);
  EXPECT_LT(gradient_error(m, pc, tc, 1e-4), 1e-5);
  EXPECT_LT(gradient_error(m, ph, th, 1e-4), 1e-5);
}

// The torque sequence that holds about 12 N on the wall in a contact problem (Jᵀ f and the model's
// joint friction at the start, less the disturbance torque), plus a random part of `fraction` of
// the limits.
std::vector<double> pressing_torques(const NlpModel& m, const NlpProblem& pc, double fraction) {
  std::vector<double> tc = random_torques(m, 2, fraction);
  Vec2 hold = plant::jacobian(m.arm, pc.q0_rad).transpose() * Vec2(12.0, 0.0) - pc.tau_held_nm;
  for (int i = 0; i < 2; ++i) hold[i] += plant::smooth_joint_friction(m.friction, i, pc.qd0_rad_s[i], m.friction_band_rad_s);
  for (size_t i = 0; i < tc.size(); ++i) tc[i] += hold[static_cast<int>(i % 2)];
  return tc;
}

// Ipopt's own derivative checker on the NLP's model (the plant's, regularized: joint friction with
// its Stribeck excess, the restitution law, surface friction, a disturbance torque), in free motion,
// sliding in contact and holding near rest.
TEST(Nlp, IpoptDerivativeCheckerFindsNoErrorInTheGradient) {
  const NlpModel m = default_model();
  const NlpProblem pf = free_problem(m), pc = contact_problem(m), ph = hold_problem(m);
  // Ipopt differences one-sided with a relative step of 1e-8: on this objective (curvature up to
  // ~1e5 per (N·m)², the last torques of the horizon in contact) that alone is ~5e-4 of truncation
  // error, so the checker's tolerance is 5e-3 (the central differences above hold the gradient to
  // 1e-5); a wrong term of the adjoint is off by far more.
  const NlpDerivativeCheck f = nlp_derivative_check(m, pf, random_torques(m, 1, 0.05), 5e-3);
  EXPECT_EQ(f.errors, 0) << f.log;
  const NlpDerivativeCheck c = nlp_derivative_check(m, pc, pressing_torques(m, pc), 5e-3);
  EXPECT_EQ(c.errors, 0) << c.log;
  const NlpDerivativeCheck h = nlp_derivative_check(m, ph, pressing_torques(m, ph, 0.01), 5e-3);
  EXPECT_EQ(h.errors, 0) << h.log;
  // The checker does compare: at a relative tolerance below what central differences can resolve,
  // it flags entries.
  EXPECT_GT(nlp_derivative_check(m, pc, pressing_torques(m, pc), 1e-13).errors, 0);
}

TEST(Nlp, GaussNewtonHessianIsTwoJtQJOfTheOutputs) {
  // H = 2 Σ_k (∂y_k/∂T)ᵀ Q1 (∂y_k/∂T) + 2 Q2 with ∂y/∂T by central differences of the outputs.
  const NlpModel m = default_model();
  const NlpProblem pc = contact_problem(m);
  std::vector<double> tau = pressing_torques(m, pc);
  Eigen::MatrixXd h;
  nlp_gauss_newton(m, pc, tau.data(), &h);
  const int nv = 2 * m.steps;
  ASSERT_EQ(h.rows(), nv);
  Eigen::MatrixXd jy = Eigen::MatrixXd::Zero(5 * m.steps, nv);
  const double d = 1e-6;
  for (int c = 0; c < nv; ++c) {
    NlpTrajectory tp, tm;
    const double t0 = tau[static_cast<size_t>(c)];
    tau[static_cast<size_t>(c)] = t0 + d;
    nlp_objective(m, pc, tau.data(), nullptr, &tp);
    tau[static_cast<size_t>(c)] = t0 - d;
    nlp_objective(m, pc, tau.data(), nullptr, &tm);
    tau[static_cast<size_t>(c)] = t0;
    for (int k = 0; k < m.steps; ++k) {
      const size_t i = static_cast<size_t>(k);
      const double yp[5] = {tp.tip_m[i][0], tp.tip_m[i][1], tp.tip_vel_m_s[i][0], tp.tip_vel_m_s[i][1], tp.force_n[i]};
      const double ym[5] = {tm.tip_m[i][0], tm.tip_m[i][1], tm.tip_vel_m_s[i][0], tm.tip_vel_m_s[i][1], tm.force_n[i]};
      for (int r = 0; r < 5; ++r) jy(5 * k + r, c) = (yp[r] - ym[r]) / (2 * d);
    }
  }
  Eigen::VectorXd wq(5 * m.steps);
  for (int k = 0; k < m.steps; ++k)
    for (int r = 0; r < 5; ++r) wq[5 * k + r] = 2.0 * m.q1[static_cast<size_t>(r)];
  Eigen::MatrixXd ref = jy.transpose() * wq.asDiagonal() * jy;
  for (int c = 0; c < nv; ++c) ref(c, c) += 2.0 * m.q2[c % 2];
  EXPECT_LT((h - ref).norm(), 1e-5 * ref.norm()) << "|H| = " << ref.norm();
  EXPECT_LT((h - h.transpose()).norm(), 1e-12 * h.norm());
}

TEST(Nlp, RecedingWarmStartNeedsFewerIterationsThanCold) {
  // Each problem starts one NLP step further along the previous prediction, the reference one step
  // later (the receding horizon of a controller): the warm start (shifted solution and bound
  // multipliers) reaches the same optimum as a cold solve in fewer Ipopt iterations.
  const NlpModel m = default_model();
  for (const bool contact : {false, true}) {
    NlpProblem p = contact ? contact_problem(m) : free_problem(m);
    NlpSolver warm(m), cold(m);
    NlpResult r = warm.solve(p);
    ASSERT_EQ(r.status, NlpStatus::kSuccess) << r.ipopt_status;
    uint32_t warm_iters = 0, cold_iters = 0;
    for (int i = 0; i < 5; ++i) {
      p.q0_rad = r.predicted.q_rad[0];
      p.qd0_rad_s = r.predicted.qd_rad_s[0];
      for (auto* v : {&p.rx, &p.ry, &p.rvx, &p.rvy, &p.rf}) {
        v->erase(v->begin());
        v->push_back(v->back() + (v->back() - (*v)[v->size() - 2]));
      }
      r = warm.solve(p, 1);
      cold.reset();
      const NlpResult c = cold.solve(p);
      ASSERT_EQ(r.status, NlpStatus::kSuccess) << r.ipopt_status;
      ASSERT_EQ(c.status, NlpStatus::kSuccess) << c.ipopt_status;
      EXPECT_NEAR(r.cost, c.cost, 1e-5 * (1.0 + c.cost)) << "contact " << contact << " step " << i;
      warm_iters += r.iterations;
      cold_iters += c.iterations;
    }
    EXPECT_LT(2 * warm_iters, cold_iters) << "contact " << contact;
  }
}

TEST(Nlp, TracksAReachableReferenceBetterThanZeroTorque) {
  NlpModel m = default_model();
  m.limit_nm = Vec2(1e3, 1e3);
  m.wall.x_wall_m = 10.0;  // no contact
  const NlpProblem p = problem_at(m, Vec2(0.30, 0.05), Vec2::Zero(), Vec2(0.30, 0.05), Vec2(0.1, -0.1), 0.0);
  const std::vector<double> zero(static_cast<size_t>(2 * m.steps), 0.0);
  const double f0 = nlp_objective(m, p, zero.data(), nullptr);
  NlpSolver s(m);
  const NlpResult r = s.solve(p);
  EXPECT_EQ(r.status, NlpStatus::kSuccess) << r.ipopt_status;
  EXPECT_GT(r.iterations, 0u);
  EXPECT_LT(r.cost, 0.1 * f0) << "zero torque costs " << f0;
  // The predicted tip ends near the reference's end (0.30 + 0.004, 0.05 − 0.004).
  EXPECT_NEAR(r.predicted.tip_m.back()[0], p.rx.back(), 5e-4);
  EXPECT_NEAR(r.predicted.tip_m.back()[1], p.ry.back(), 5e-4);
}

// Best constant torque over the horizon (the mean-level law's decision, eq 5.37-5.38), by a grid
// over the bounds and projected gradient descent with backtracking from its best point.
double best_constant_cost(const NlpModel& m, const NlpProblem& p, Vec2* best) {
  const int n = m.steps;
  std::vector<double> seq(static_cast<size_t>(2 * n)), g(seq.size());
  auto fill = [&](const Vec2& c) {
    for (int k = 0; k < n; ++k) {
      seq[static_cast<size_t>(2 * k)] = c[0];
      seq[static_cast<size_t>(2 * k + 1)] = c[1];
    }
  };
  auto cost = [&](const Vec2& c) {
    fill(c);
    return nlp_objective(m, p, seq.data(), nullptr);
  };
  Vec2 c = Vec2::Zero();
  double fc = cost(c);
  for (int i = -20; i <= 20; ++i)
    for (int j = -20; j <= 20; ++j) {
      const Vec2 t(m.limit_nm[0] * i / 20.0, m.limit_nm[1] * j / 20.0);
      const double f = cost(t);
      if (f < fc) { fc = f; c = t; }
    }
  double step = 1.0;
  for (int it = 0; it < 2000 && step > 1e-14; ++it) {
    fill(c);
    nlp_objective(m, p, seq.data(), g.data());
    Vec2 gc = Vec2::Zero();
    for (int k = 0; k < n; ++k) gc += Vec2(g[static_cast<size_t>(2 * k)], g[static_cast<size_t>(2 * k + 1)]);
    bool moved = false;
    for (int ls = 0; ls < 60; ++ls) {
      const Vec2 t = (c - step * gc).cwiseMax(-m.limit_nm).cwiseMin(m.limit_nm);
      const double f = cost(t);
      if (f < fc) { c = t; fc = f; step *= 2.0; moved = true; break; }
      step *= 0.5;
    }
    if (!moved) break;
  }
  *best = c;
  return fc;
}

TEST(Nlp, NoWorseThanTheBestConstantTorque) {
  const NlpModel m = default_model();
  for (const NlpProblem& p : {free_problem(m), contact_problem(m)}) {
    Vec2 c;
    const double fc = best_constant_cost(m, p, &c);
    NlpSolver s(m);
    const NlpResult r = s.solve(p);  // from zero torque
    EXPECT_EQ(r.status, NlpStatus::kSuccess) << r.ipopt_status;
    EXPECT_LE(r.cost, fc * (1.0 + 1e-9)) << "best constant torque (" << c.transpose() << ") costs " << fc;
    // The full horizon has 2N freedoms the mean level lacks: strictly better here.
    EXPECT_LT(r.cost, 0.99 * fc);
  }
}

TEST(Nlp, TorqueBoundsHoldAndBindForAFarReference) {
  const NlpModel m = default_model();
  const NlpProblem p = problem_at(m, Vec2(0.30, 0.0), Vec2::Zero(), Vec2(0.20, 0.15), Vec2(-1.0, 1.0), 0.0);
  NlpSolver s(m);
  const NlpResult r = s.solve(p);
  EXPECT_NE(r.status, NlpStatus::kFailure) << r.ipopt_status;
  ASSERT_EQ(static_cast<int>(r.tau_nm.size()), m.steps);
  double most[2] = {0.0, 0.0};
  for (const Vec2& t : r.tau_nm)
    for (int i = 0; i < 2; ++i) {
      EXPECT_LE(std::abs(t[i]), m.limit_nm[i]);
      most[i] = std::max(most[i], std::abs(t[i]));
    }
  EXPECT_TRUE(most[0] >= 0.999 * m.limit_nm[0] || most[1] >= 0.999 * m.limit_nm[1])
      << "largest |τ| " << most[0] << ", " << most[1];
}

TEST(Nlp, SolvesAreDeterministic) {
  const NlpModel m = default_model();
  const NlpProblem p = contact_problem(m);
  NlpSolver a(m), b(m);
  const NlpResult ra = a.solve(p), rb = b.solve(p);
  a.reset();
  const NlpResult rc = a.solve(p);
  ASSERT_EQ(ra.tau_nm.size(), rb.tau_nm.size());
  ASSERT_EQ(ra.tau_nm.size(), rc.tau_nm.size());
  for (size_t k = 0; k < ra.tau_nm.size(); ++k)
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(std::memcmp(&ra.tau_nm[k][i], &rb.tau_nm[k][i], sizeof(double)), 0) << k;
      EXPECT_EQ(std::memcmp(&ra.tau_nm[k][i], &rc.tau_nm[k][i], sizeof(double)), 0) << k;
    }
  EXPECT_EQ(ra.iterations, rb.iterations);
}

TEST(Nlp, WarmStartFromTheShiftedSolutionConverges) {
  const NlpModel m = default_model();
  const NlpProblem p = free_problem(m);
  NlpSolver s(m);
  const NlpResult cold = s.solve(p);
  const NlpResult warm = s.solve(p, 0);  // unshifted: starts at the optimum
  EXPECT_EQ(warm.status, NlpStatus::kSuccess) << warm.ipopt_status;
  EXPECT_LE(warm.iterations, cold.iterations);
  EXPECT_NEAR(warm.cost, cold.cost, 1e-6 * (1.0 + cold.cost));
}

TEST(Nlp, LimitedMemoryHessianReachesTheSameOptimumInFreeMotion) {
  NlpModel m = default_model();
  const NlpProblem p = free_problem(m);
  NlpSolver gn(m);
  const NlpResult a = gn.solve(p);
  m.hessian = NlpHessian::kLimitedMemory;
  m.max_iterations = 300;
  NlpSolver lbfgs(m);
  const NlpResult b = lbfgs.solve(p);
  EXPECT_EQ(a.status, NlpStatus::kSuccess) << a.ipopt_status;
  EXPECT_NE(b.status, NlpStatus::kFailure) << b.ipopt_status;
  EXPECT_NEAR(b.cost, a.cost, 1e-4 * a.cost);
}

TEST(Nlp, ModelFromTheConfiguration) {
  config::ControllerConfig c = default_controller("empi");
  const NlpModel m = nlp_model(c);
  EXPECT_EQ(m.steps, 20);  // 0.04 s / 0.002 s
  EXPECT_DOUBLE_EQ(m.limit_nm[0], 90.0);
  EXPECT_DOUBLE_EQ(m.limit_nm[1], 10.0);
  EXPECT_DOUBLE_EQ(m.q1[1], 1e6);
  EXPECT_EQ(m.max_iterations, 100u);
  EXPECT_EQ(m.hessian, NlpHessian::kGaussNewton);
  // The plant's joint friction law with the identified kinetic levels and the static ratio.
  EXPECT_EQ(m.friction.model, config::STRIBECK);
  EXPECT_DOUBLE_EQ(m.friction.kinetic_nm[0], c.model().theta(3));
  EXPECT_DOUBLE_EQ(m.friction.static_nm[1], 1.1 * c.model().theta(4));
  EXPECT_DOUBLE_EQ(m.friction_band_rad_s, 0.02);
  EXPECT_TRUE(m.joint_friction);
  c.mutable_nlp()->set_hessian("limited-memory");
  EXPECT_EQ(nlp_model(c).hessian, NlpHessian::kLimitedMemory);
  c.mutable_nlp()->set_hessian("newton");
  EXPECT_THROW(nlp_model(c), std::invalid_argument);
  c.mutable_nlp()->set_hessian("");
  c.mutable_nlp()->set_step_s(0.0);
  EXPECT_THROW(nlp_model(c), std::invalid_argument);
  c.mutable_nlp()->set_step_s(0.002);
  c.mutable_nlp()->set_static_friction_ratio(0.9);  // static friction below the kinetic
  EXPECT_THROW(nlp_model(c), std::invalid_argument);
}

}  // namespace
}  // namespace foresight::mpc
