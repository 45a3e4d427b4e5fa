// The model written once (plant/arm.h, plant/contact.h, plant/friction.h) in every scalar type it is
// instantiated with (double, Dual2, Dual<4>, Dual<6> of plant/dual.h): the same values, derivatives
// that are the derivatives (central differences, and the mechanics they must satisfy), and the
// plant's right-hand side built from them. Random states from a seeded std::mt19937_64.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <array>
#include <cmath>
#include <random>

#include "plant/arm.h"
#include "plant/contact.h"
#include "plant/dual.h"
#include "plant/friction.h"
#include "plant/plant_config.h"
#include "plant.h"

namespace foresight::plant {
namespace {

constexpr int kTerms = 27;

// Every term of an evaluation, in a fixed order.
template <class S>
std::array<S, kTerms> flatten(const ArmTerms<S>& t) {
  return {t.s1,      t.c1,      t.s2,       t.c2,       t.s12,      t.c12,      t.tip[0],    t.tip[1],    t.J[0][0],
          t.J[0][1], t.J[1][0], t.J[1][1],  t.M[0][0],  t.M[0][1],  t.M[1][0],  t.M[1][1],   t.M_det,     t.M_inv[0][0],
          t.M_inv[0][1], t.M_inv[1][0], t.M_inv[1][1], t.tip_vel[0], t.tip_vel[1], t.N[0], t.N[1], t.Jdot_qd[0],
          t.Jdot_qd[1]};
}

std::array<double, kTerms> terms_at(const ArmParams& p, const std::array<double, 4>& w) {
  ArmTerms<double> t;
  arm_terms(p, w[0], w[1], w[2], w[3], &t);
  return flatten(t);
}

struct States {
  std::mt19937_64 rng{20240611};
  std::uniform_real_distribution<double> q1{-1.5, 1.5}, q2{0.2, 2.8}, qd{-3.0, 3.0};
  std::array<double, 4> next() { return {q1(rng), q2(rng), qd(rng), qd(rng)}; }
};

bool close(double a, double b, double rel) { return std::abs(a - b) <= rel * (1.0 + std::abs(b)); }

// The values of every instantiation are the double evaluation's (to 1e-12; the divisions of two
// duals round as a·(1/b)), and the three dual types carry the same derivatives.
TEST(ArmModel, EveryScalarTypeHasTheDoubleValuesAndTheSameDerivatives) {
  const ArmParams p;
  States st;
  for (int n = 0; n < 500; ++n) {
    const auto w = st.next();
    const auto ref = terms_at(p, w);
    ArmTerms<Dual2> t2;
    arm_terms(p, Dual2(w[0], 1.0, 0.0), Dual2(w[1]), Dual2(w[2]), Dual2(w[3], 0.0, 1.0), &t2);
    ArmTerms<Dual<4>> t4;
    arm_terms(p, Dual<4>::var(w[0], 0), Dual<4>::var(w[1], 1), Dual<4>::var(w[2], 2), Dual<4>::var(w[3], 3), &t4);
    ArmTerms<Dual<6>> t6;
    arm_terms(p, Dual<6>::var(w[0], 0), Dual<6>::var(w[1], 1), Dual<6>::var(w[2], 2), Dual<6>::var(w[3], 3), &t6);
    const auto f2 = flatten(t2);
    const auto f4 = flatten(t4);
    const auto f6 = flatten(t6);
    for (int i = 0; i < kTerms; ++i) {
      EXPECT_TRUE(close(f2[i].v, ref[i], 1e-12)) << "Dual2 term " << i;
      EXPECT_EQ(f4[i].v, ref[i]) << "Dual<4> term " << i;  // its division is the double division
      EXPECT_EQ(f6[i].v, ref[i]) << "Dual<6> term " << i;
      for (int k = 0; k < 4; ++k) EXPECT_TRUE(close(f6[i].d[k], f4[i].d[k], 1e-12)) << i << " " << k;
      EXPECT_TRUE(close(f2[i].d0, f4[i].d[0], 1e-12)) << i;
      EXPECT_TRUE(close(f2[i].d1, f4[i].d[3], 1e-12)) << i;
    }
  }
}

// The dual derivatives are the derivatives: central differences of the double evaluation.
TEST(ArmModel, DualDerivativesMatchCentralDifferences) {
  const ArmParams p;
  States st;
  const double h = 1e-6;
  for (int n = 0; n < 200; ++n) {
    const auto w = st.next();
    ArmTerms<Dual<4>> t4;
    arm_terms(p, Dual<4>::var(w[0], 0), Dual<4>::var(w[1], 1), Dual<4>::var(w[2], 2), Dual<4>::var(w[3], 3), &t4);
    const auto f4 = flatten(t4);
    for (int k = 0; k < 4; ++k) {
      auto wp = w, wm = w;
      wp[k] += h;
      wm[k] -= h;
      const auto fp = terms_at(p, wp), fm = terms_at(p, wm);
      for (int i = 0; i < kTerms; ++i)
        EXPECT_NEAR(f4[i].d[k], (fp[i] - fm[i]) / (2 * h), 1e-7 * (1.0 + std::abs(f4[i].d[k]))) << i << " " << k;
    }
  }
}

// The terms are one consistent model: J is the tip's Jacobian and J q̇ its velocity, J̇ q̇ is
// (∂J/∂q q̇) q̇, M M⁻¹ = I, and N does no work beyond ½ q̇ᵀ Ṁ q̇ (q̇ᵀ N = ½ q̇ᵀ Ṁ q̇: the power balance
// of M q̈ + N = τ). Each read off the Dual<4> derivatives.
TEST(ArmModel, TermsAreOneConsistentModel) {
  const ArmParams p;
  States st;
  for (int n = 0; n < 300; ++n) {
    const auto w = st.next();
    ArmTerms<Dual<4>> t;
    arm_terms(p, Dual<4>::var(w[0], 0), Dual<4>::var(w[1], 1), Dual<4>::var(w[2], 2), Dual<4>::var(w[3], 3), &t);
    const double qd[2] = {w[2], w[3]};
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) EXPECT_NEAR(t.J[r][c].v, t.tip[r].d[c], 1e-14) << r << c;
      EXPECT_NEAR(t.tip_vel[r].v, t.tip[r].d[0] * qd[0] + t.tip[r].d[1] * qd[1], 1e-13);
      double jdot = 0.0;
      for (int c = 0; c < 2; ++c) jdot += (t.J[r][c].d[0] * qd[0] + t.J[r][c].d[1] * qd[1]) * qd[c];
      EXPECT_NEAR(t.Jdot_qd[r].v, jdot, 1e-12 * (1.0 + std::abs(jdot)));
      for (int c = 0; c < 2; ++c) {
        const double id = t.M[r][0].v * t.M_inv[0][c].v + t.M[r][1].v * t.M_inv[1][c].v;
        EXPECT_NEAR(id, r == c ? 1.0 : 0.0, 1e-13);
      }
    }
    EXPECT_EQ(t.M[0][1].v, t.M[1][0].v);
    EXPECT_GT(t.M_det.v, 0.0);
    EXPECT_GT(t.M[0][0].v, 0.0);
    double qn = 0.0, qmq = 0.0;  // q̇ᵀ N and q̇ᵀ Ṁ q̇, Ṁ = Σ_i ∂M/∂q_i q̇_i
    for (int r = 0; r < 2; ++r) {
      qn += qd[r] * t.N[r].v;
      for (int c = 0; c < 2; ++c) qmq += qd[r] * (t.M[r][c].d[0] * qd[0] + t.M[r][c].d[1] * qd[1]) * qd[c];
    }
    EXPECT_NEAR(qn, 0.5 * qmq, 1e-12 * (1.0 + std::abs(qn)));
  }
}

// The single-quantity functions and the operational-space inertia are the terms' values, bit for bit.
TEST(ArmModel, SingleQuantitiesAreTheTerms) {
  const ArmParams p;
  States st;
  for (int n = 0; n < 200; ++n) {
    const auto w = st.next();
    const Vec2 q(w[0], w[1]), qd(w[2], w[3]);
    const ArmTerms<double> t = arm_terms(p, q, qd);
    EXPECT_EQ(forward_kinematics(p, q), tip_position(t));
    EXPECT_EQ(jacobian(p, q), jacobian(t));
    EXPECT_EQ(mass_matrix(p, q), mass_matrix(t));
    EXPECT_EQ(coriolis(p, q, qd), coriolis(t));
    EXPECT_EQ(jacobian_dot_qd(p, q, qd), jacobian_dot_qd(t));
    const Mat2 mx = jacobian(t) * mass_matrix(t).inverse() * jacobian(t).transpose();
    const Mat2 mx_t = op_space_inverse_inertia(t);
    EXPECT_LT((mx_t - mx).norm(), 1e-12 * mx.norm());
    EXPECT_NEAR(mx_t(0, 1), mx_t(1, 0), 1e-15 * mx.norm());
    EXPECT_NEAR(kinetic_energy(p, q, qd), 0.5 * qd.dot(mass_matrix(t) * qd), 1e-15);
    Vec2 back;  // the elbow is positive in these states: inverse kinematics gives q back (mod 2π)
    ASSERT_TRUE(inverse_kinematics(p, tip_position(t), &back));
    EXPECT_LT(std::abs(std::remainder(back[0] - q[0], 2.0 * M_PI)) + std::abs(back[1] - q[1]), 1e-9);
  }
}

// The contact law in every scalar type: the double values, and derivatives in d and ḋ that match
// central differences away from the law's switching points (d = 0, ḋ = 0, ḋ = −band).
TEST(ContactModel, NormalLoadInEveryScalarType) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> dd(-2e-4, 2e-3), vv(-0.02, 0.02);
  for (config::ContactLaw law : {config::RESTITUTION, config::SMOOTH}) {
    ContactParams c;
    c.law = law;
    for (int n = 0; n < 400; ++n) {
      const double d = dd(rng), v = vv(rng), e = 0.5;
      const double ref = normal_load(c, d, v, e);
      const Dual2 l2 = normal_load(c, Dual2(d, 1.0, 0.0), Dual2(v, 0.0, 1.0), e);
      const Dual<4> l4 = normal_load(c, Dual<4>::var(d, 0), Dual<4>::var(v, 1), e);
      EXPECT_EQ(l2.v, ref);
      EXPECT_EQ(l4.v, ref);
      EXPECT_EQ(normal_force(c, d, v, e), ref);
      EXPECT_TRUE(close(l2.d0, l4.d[0], 1e-12));
      EXPECT_TRUE(close(l2.d1, l4.d[1], 1e-12));
      const double hd = 1e-9, hv = 1e-7;
      if (std::abs(d) > 10 * hd && std::abs(v) > 10 * hv && std::abs(v + c.unload_band_m_s) > 10 * hv) {
        EXPECT_NEAR(l4.d[0], (normal_load(c, d + hd, v, e) - normal_load(c, d - hd, v, e)) / (2 * hd),
                    1e-5 * (1.0 + std::abs(l4.d[0])));
        EXPECT_NEAR(l4.d[1], (normal_load(c, d, v + hv, e) - normal_load(c, d, v - hv, e)) / (2 * hv),
                    1e-5 * (1.0 + std::abs(l4.d[1])));
      }
    }
  }
}

// The surface friction laws: the banded and the smooth regularization are the kinetic law outside
// their bands, in every scalar type.
TEST(ContactModel, RegularizedSurfaceFrictionIsTheKineticLawOutsideItsBand) {
  const ContactParams c;
  for (double v : {-0.5, -0.05, 0.05, 0.5}) {
    const double band = 1e-3, pn = 12.0;
    const double kin = kinetic_surface_friction(c, pn, v > 0 ? 1.0 : -1.0);
    EXPECT_EQ(banded_surface_friction(c, pn, v, band), kin);
    EXPECT_EQ(smooth_surface_friction(c, pn, v, band), kin);  // tanh(50) rounds to 1
    EXPECT_EQ(value(smooth_surface_friction(c, Dual<2>::var(pn, 0), Dual<2>::var(v, 1), band)), kin);
    EXPECT_EQ(value(banded_surface_friction(c, Dual2(pn, 1.0, 0.0), Dual2(v, 0.0, 1.0), band)), kin);
  }
  // Inside the band both are viscous-like, continuous through zero, and oppose the motion.
  for (double v : {-4e-4, -1e-5, 1e-5, 4e-4}) {
    EXPECT_LT(v * banded_surface_friction(c, 10.0, v, 1e-3), 0.0);
    EXPECT_LT(v * smooth_surface_friction(c, 10.0, v, 1e-3), 0.0);
  }
}

// Joint friction: the smooth law is the plant's sliding law at speeds many bands above zero (the
// Stribeck excess included) in every scalar type, and its dual derivative is its derivative.
TEST(FrictionModel, SmoothLawIsTheSlidingLawAwayFromRest) {
  JointFrictionParams f = joint_friction_params(default_plant().friction());
  f.model = config::STRIBECK;
  f.viscous_nm_s_rad = Vec2(0.05, 0.002);
  const double band = 0.01;
  for (int i = 0; i < 2; ++i)
    for (double qd : {-1.0, -0.3, -0.02, 0.02, 0.3, 1.0}) {
      if (std::abs(qd) < 20 * band) continue;
      const double sliding = sliding_friction(f, i, qd, qd > 0 ? 1.0 : -1.0);
      EXPECT_EQ(smooth_joint_friction(f, i, qd, band), sliding);
      const Dual<1> s = smooth_joint_friction(f, i, Dual<1>::var(qd, 0), band);
      EXPECT_EQ(s.v, sliding);
      const double h = 1e-7;
      EXPECT_NEAR(s.d[0], (sliding_friction(f, i, qd + h, 1.0 * (qd > 0 ? 1 : -1)) -
                           sliding_friction(f, i, qd - h, 1.0 * (qd > 0 ? 1 : -1))) / (2 * h), 1e-6);
    }
  // Near rest: odd, bounded by τs + b|q̇|, and through zero with the slope τs/band + b (the
  // Stribeck excess at rest: the regularized stiction).
  const double ts = f.static_nm[0];
  for (double qd = -0.1; qd <= 0.1; qd += 1e-3) {
    EXPECT_LE(std::abs(smooth_joint_friction(f, 0, qd, band)), ts + f.viscous_nm_s_rad[0] * std::abs(qd) + 1e-12);
    EXPECT_NEAR(smooth_joint_friction(f, 0, -qd, band), -smooth_joint_friction(f, 0, qd, band), 1e-15);
  }
  EXPECT_EQ(smooth_joint_friction(f, 0, 0.0, band), 0.0);
  EXPECT_NEAR(smooth_joint_friction(f, 0, Dual<1>::var(0.0, 0), band).d[0], ts / band + f.viscous_nm_s_rad[0], 1e-9);
}

// The plant's right-hand side is M⁻¹(τ − τ_f − N + Jᵀ f_tip) of the terms and laws above, in and out
// of contact, with every joint and the tip sliding.
TEST(PlantModel, RightHandSideIsTheModelsTerms) {
  config::PlantConfig cfg = default_plant();
  cfg.mutable_friction()->set_model(config::STRIBECK);
  const PlantModel m0 = make_plant_model(cfg);
  States st;
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> depth(-5e-4, 2e-3), tau(-20.0, 20.0);
  for (int n = 0; n < 300; ++n) {
    auto w = st.next();
    if (std::abs(w[2]) < 1e-3) w[2] = 1e-3;
    if (std::abs(w[3]) < 1e-3) w[3] = 1e-3;
    const Vec2 q(w[0], w[1]), qd(w[2], w[3]), t(tau(rng), 0.1 * tau(rng));
    const ArmTerms<double> at = arm_terms(m0.arm, q, qd);
    PlantModel m = m0;
    m.contact.x_wall_m = at.tip[0] + m.contact.radius_m - depth(rng);  // in contact or not
    const double e = 0.6;
    const SlidingRhs r = sliding_rhs(m, q, qd, t, e);
    EXPECT_EQ(r.tip_m, tip_position(at));
    EXPECT_EQ(r.tip_vel_m_s, tip_velocity(at));
    const double pn = normal_load(m.contact, penetration(m.contact, at.tip[0]), at.tip_vel[0], e);
    EXPECT_EQ(r.normal_n, pn);
    const double ft = pn > 0 ? kinetic_surface_friction(m.contact, pn, at.tip_vel[1] > 0 ? 1.0 : -1.0) : 0.0;
    EXPECT_EQ(r.tangential_n, ft);
    Vec2 tf;
    for (int i = 0; i < 2; ++i) tf[i] = sliding_friction(m.friction, i, qd[i], qd[i] > 0 ? 1.0 : -1.0);
    EXPECT_EQ(r.friction_nm, tf);
    const Vec2 rhs = t - tf - coriolis(at) + jacobian(at).transpose() * Vec2(-pn, ft);
    const Vec2 qdd = mass_matrix(at).inverse() * rhs;
    EXPECT_LT((r.qdd_rad_s2 - qdd).norm(), 1e-12 * (1.0 + qdd.norm()));
  }
}

}  // namespace
}  // namespace foresight::plant
