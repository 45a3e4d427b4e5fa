// Every controller's view of the model against the plant's (issue 24): at random states (seeded
// std::mt19937_64) the Cartesian predictor of the EMPI family (its double cost rollout and its Dual2
// Gauss-Newton rollout, M_x frozen or re-evaluated), the joint-space predictor of joint-sd and bfgs,
// and the NLP (its Dual<6> dynamics, Dual<4> outputs and the rollout the optimality gap evaluates)
// see the tip, the normal load, the surface friction and the accelerations the sim plant integrates
// (plant::sliding_rhs), to 1e-12.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <random>

#include "mpc/controller_config.h"
#include "mpc/joint_predictor.h"
#include "mpc/nlp.h"
#include "mpc/predictor.h"
#include "plant/plant.h"
#include "plant/plant_config.h"

namespace foresight::mpc {
namespace {

// A random state whose tip is at a random depth (−0.5 to 2 mm) in a wall placed for it, moving
// along the wall at 0.05 m/s or more, faster than every regularization band (so that every regularized friction is the
// plant's kinetic law there), with a random torque.
struct Case {
  Vec2 q, qd, tau;
  plant::PlantModel plant;
  plant::ArmTerms<double> at;
};

class Cases {
 public:
  explicit Cases(const config::PlantConfig& cfg) : m0_(plant::make_plant_model(cfg)) {}
  Case next() {
    for (;;) {
      Case c{Vec2(q1_(rng_), q2_(rng_)), Vec2(qd_(rng_), qd_(rng_)), Vec2(tau_(rng_), 0.1 * tau_(rng_)), m0_, {}};
      c.at = plant::arm_terms(m0_.arm, c.q, c.qd);
      const double vn = c.at.tip_vel[0], vt = c.at.tip_vel[1];
      // Away from the laws' switching points: ḋ = 0, ḋ = −band, v_t = 0, q̇_i = 0.
      if (std::abs(vt) < 0.05 || std::abs(vn) < 1e-3 || std::abs(vn + m0_.contact.unload_band_m_s) < 1e-3) continue;
      if (std::abs(c.qd[0]) < 0.05 || std::abs(c.qd[1]) < 0.05) continue;
      c.plant.contact.x_wall_m = c.at.tip[0] + m0_.contact.radius_m - depth_(rng_);
      return c;
    }
  }

 private:
  plant::PlantModel m0_;
  std::mt19937_64 rng_{424242};
  std::uniform_real_distribution<double> q1_{-1.2, 1.2}, q2_{0.4, 2.6}, qd_{-2.0, 2.0}, tau_{-20.0, 20.0},
      depth_{-5e-4, 2e-3};
};

config::PlantConfig frictionless_plant() {
  config::PlantConfig cfg = default_plant();
  cfg.mutable_friction()->set_model(config::NONE);
  return cfg;
}

// The plant with Stribeck joint friction (τs = 1.1 τk decaying over 0.01 rad/s), the law the NLP
// regularizes.
config::PlantConfig stribeck_plant() {
  config::PlantConfig cfg = default_plant();
  cfg.mutable_friction()->set_model(config::STRIBECK);
  return cfg;
}

// The tip acceleration the Cartesian predictor integrates: c + M_x⁻¹ f_tip, f_tip the plant's wall
// reaction (−P, F_t) at that state.
Vec2 plant_tip_accel(const Case& c, const Vec2& cmd) {
  const plant::SlidingRhs r = plant::sliding_rhs(c.plant, c.q, c.qd, Vec2::Zero(), c.plant.contact.restitution);
  const Mat2 j = plant::jacobian(c.at);
  const Mat2 mx_inv = j * plant::mass_matrix(c.at).inverse() * j.transpose();
  return cmd + mx_inv * Vec2(-r.normal_n, r.tangential_n);
}

TEST(ModelViews, CartesianPredictorSeesThePlantsContactAndInertia) {
  Cases cases(frictionless_plant());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  int in_contact = 0;
  for (int n = 0; n < 300; ++n) {
    const Case c = cases.next();
    const Vec2 cmd(u(rng), u(rng));
    PredictorProblem p;
    p.step_s = 1e-5;  // one step moves the tangential speed far less than the cases' 0.05 m/s
    p.x0_m = plant::tip_position(c.at);
    p.v0_m_s = plant::tip_velocity(c.at);
    p.mx_inv = plant::op_space_inverse_inertia(c.at);
    p.wall = c.plant.contact;
    p.surface_band_m_s = 1e-9;
    p.q1 = {1, 1, 1, 1, 1};
    p.arm = c.plant.arm;
    p.q0_rad = c.q;
    // Its normal load at the state (a rollout of no steps reports the load where it starts).
    p.steps = 0;
    RolloutInfo i0;
    rollout_cost(p, cmd, &i0);
    const plant::SlidingRhs r = plant::sliding_rhs(c.plant, c.q, c.qd, Vec2::Zero(), c.plant.contact.restitution);
    EXPECT_EQ(i0.f_end_n, r.normal_n);
    in_contact += r.normal_n > 0;
    // Its acceleration over one step, M_x frozen (empi, empi-thesis) and re-evaluated (pi), in the
    // double rollout and in the Dual2 Gauss-Newton rollout.
    p.steps = 1;
    const Vec2 want = plant_tip_accel(c, cmd);
    for (bool reevaluate : {false, true}) {
      p.reevaluate = reevaluate;
      if (reevaluate) p.mx_inv.setZero();  // must come from the arm's terms at q0
      RolloutInfo i1, ig;
      rollout_cost(p, cmd, &i1);
      const Vec2 a = (i1.v_end_m_s - p.v0_m_s) / p.step_s;
      // 1e-12, plus what the difference of two speeds resolves of an acceleration.
      const double resolution = 4e-16 * (p.v0_m_s.norm() + i1.v_end_m_s.norm()) / p.step_s;
      EXPECT_LT((a - want).norm(), 1e-12 * (1.0 + want.norm()) + resolution) << "reevaluate " << reevaluate;
      Mat2 h;
      Vec2 g;
      rollout_gauss_newton(p, cmd, &h, &g, &ig);
      EXPECT_LT((ig.v_end_m_s - i1.v_end_m_s).norm(), 1e-12 * (1.0 + i1.v_end_m_s.norm()));
      EXPECT_LT((ig.x_end_m - i1.x_end_m).norm(), 1e-12);
    }
  }
  EXPECT_GT(in_contact, 100);
}

TEST(ModelViews, JointPredictorSeesThePlantsArmAndContact) {
  Cases cases(frictionless_plant());
  for (int n = 0; n < 300; ++n) {
    const Case c = cases.next();
    JointProblem p;
    p.steps = 1;
    p.step_s = 1e-3;
    p.arm = c.plant.arm;
    p.q0_rad = c.q;
    p.qd0_rad_s = c.qd;
    p.wall = c.plant.contact;
    p.friction_band_m_s = 1e-9;
    // eq 5.45 (N compensated outside): the plant's acceleration under τ + N.
    const plant::SlidingRhs r =
        plant::sliding_rhs(c.plant, c.q, c.qd, c.tau + plant::coriolis(c.at), c.plant.contact.restitution);
    const Vec2 qd1 = c.qd + p.step_s * r.qdd_rad_s2, q1 = c.q + p.step_s * qd1;
    const plant::ArmTerms<double> t1 = plant::arm_terms(c.plant.arm, q1, qd1);
    const double f1 = plant::normal_force(c.plant.contact, plant::penetration(c.plant.contact, t1.tip[0]),
                                          t1.tip_vel[0], c.plant.contact.restitution);
    const double want[5] = {t1.tip[0], t1.tip[1], t1.tip_vel[0], t1.tip_vel[1], f1};
    // The rollout's cost is Σ w (y − r)²: with r the plant's outputs and w = 1/tol², it is below 1
    // when every output agrees to its tolerance: 1e-12 relative, and for the speeds 1e-12 of the
    // acceleration over the step (what tests the predictor's q̈) plus the speed's rounding.
    const double a_tip = (plant::jacobian(c.at) * r.qdd_rad_s2).norm();
    for (int k = 0; k < 5; ++k) {
      const double tol = k == 2 || k == 3 ? 1e-12 * p.step_s * (1.0 + a_tip) + 4e-16 * std::abs(want[k])
                                          : 1e-12 * (1.0 + std::abs(want[k]));
      p.q1[k] = 1.0 / (tol * tol);
    }
    p.rx[0] = want[0];
    p.ry[0] = want[1];
    p.rvx[0] = want[2];
    p.rvy[0] = want[3];
    p.rf[0] = want[4];
    EXPECT_LT(joint_rollout_cost(p, c.tau), 1.0) << n;
  }
}

// The NLP's model with the plant's parameters where it has them (arm, wall, joint friction) and its
// regularizations off (no smoothed onset, friction bands far below the speeds of the cases).
NlpModel nlp_like(const plant::PlantModel& pm) {
  NlpModel m = nlp_model(default_controller("empi"));
  m.arm = pm.arm;
  m.wall = pm.contact;
  m.friction = pm.friction;
  m.smooth_width_m = 0.0;
  m.surface_band_m_s = 1e-9;
  m.friction_band_rad_s = 1e-9;
  return m;
}

TEST(ModelViews, NlpSeesThePlantsAccelerationsOutputsAndDerivatives) {
  Cases cases(stribeck_plant());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int n = 0; n < 300; ++n) {
    const Case c = cases.next();
    const NlpModel m = nlp_like(c.plant);
    const double w[4] = {c.q[0], c.q[1], c.qd[0], c.qd[1]};
    const double tau[2] = {c.tau[0], c.tau[1]};
    // The disturbance estimate's torque rides along: the plant sees it as more torque.
    const Vec2 held = disturbance_torque(m, c.q, Vec2(u(rng), u(rng)));
    double wdot[4], dfdw[16], dfdtau[8];
    nlp_dynamics(m, held, w, tau, wdot, dfdw, dfdtau);
    const plant::SlidingRhs r = plant::sliding_rhs(c.plant, c.q, c.qd, c.tau + held, c.plant.contact.restitution);
    EXPECT_EQ(wdot[0], c.qd[0]);
    EXPECT_EQ(wdot[1], c.qd[1]);
    EXPECT_LT((Vec2(wdot[2], wdot[3]) - r.qdd_rad_s2).norm(), 1e-12 * (1.0 + r.qdd_rad_s2.norm()));
    double y[5], dydw[20];
    nlp_outputs(m, w, y, dydw);
    EXPECT_EQ(Vec2(y[0], y[1]), r.tip_m);
    EXPECT_EQ(Vec2(y[2], y[3]), r.tip_vel_m_s);
    EXPECT_EQ(y[4], r.normal_n);
    // Its derivatives (Dual<6>, Dual<4>) are the plant's, by central differences.
    for (int k = 0; k < 6; ++k) {
      const double h = k < 2 ? 1e-7 : k < 4 ? 1e-6 : 1e-5;
      Vec2 qp = c.q, qdp = c.qd, tp = c.tau, qm = c.q, qdm = c.qd, tm = c.tau;
      if (k < 2) {
        qp[k] += h;
        qm[k] -= h;
      } else if (k < 4) {
        qdp[k - 2] += h;
        qdm[k - 2] -= h;
      } else {
        tp[k - 4] += h;
        tm[k - 4] -= h;
      }
      const double e = c.plant.contact.restitution;
      const plant::SlidingRhs rp = plant::sliding_rhs(c.plant, qp, qdp, tp + held, e),
                              rm = plant::sliding_rhs(c.plant, qm, qdm, tm + held, e);
      for (int i = 0; i < 2; ++i) {
        const double fd = (rp.qdd_rad_s2[i] - rm.qdd_rad_s2[i]) / (2 * h);
        const double ad = k < 4 ? dfdw[4 * (2 + i) + k] : dfdtau[2 * (2 + i) + (k - 4)];
        EXPECT_NEAR(ad, fd, 1e-5 * (1.0 + std::abs(fd))) << "q̈" << i << " by w/τ " << k;
      }
      if (k < 4) {
        const double fd = (rp.normal_n - rm.normal_n) / (2 * h);
        EXPECT_NEAR(dydw[4 * 4 + k], fd, 1e-5 * (1.0 + std::abs(fd))) << "P by w " << k;
      }
    }
  }
}

// What the optimality gap evaluates (nlp_objective's rollout) is the plant's acceleration integrated
// by the NLP's step (semi-implicit Euler).
TEST(ModelViews, NlpRolloutStepsThePlantsAcceleration) {
  Cases cases(stribeck_plant());
  for (int n = 0; n < 100; ++n) {
    const Case c = cases.next();
    NlpModel m = nlp_like(c.plant);
    m.steps = 1;
    m.step_s = 1e-4;
    NlpProblem p;
    p.q0_rad = c.q;
    p.qd0_rad_s = c.qd;
    for (auto* v : {&p.rx, &p.ry, &p.rvx, &p.rvy, &p.rf}) v->assign(1, 0.0);
    const double tau[2] = {c.tau[0], c.tau[1]};
    NlpTrajectory tr;
    nlp_objective(m, p, tau, nullptr, &tr);
    const plant::SlidingRhs r = plant::sliding_rhs(c.plant, c.q, c.qd, c.tau, c.plant.contact.restitution);
    const Vec2 qd1 = c.qd + m.step_s * r.qdd_rad_s2, q1 = c.q + m.step_s * qd1;
    EXPECT_LT((tr.qd_rad_s[0] - qd1).norm(), 1e-12 * (1.0 + qd1.norm()));
    EXPECT_LT((tr.q_rad[0] - q1).norm(), 1e-12);
    EXPECT_EQ(tr.tip_m[0], plant::forward_kinematics(c.plant.arm, tr.q_rad[0]));
  }
}

}  // namespace
}  // namespace foresight::mpc
