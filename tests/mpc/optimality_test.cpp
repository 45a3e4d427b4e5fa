// Facts of the optimality gap (mpc/optimality.h): the NLP's optimum never costs more than the held
// command, the gap orders commands by how far they are from optimal, the held cost is eq 5.35 of
// the constant sequence, and the phase classification follows contact and reference.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <vector>

#include "mpc/controller_config.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"
#include "config.h"
#include "mpc/optimality.h"

namespace foresight::mpc {
namespace {

// A tip at `tip` moving at `vel`, the reference from ref0 at ref_vel with force ref_f (1 ms samples).
struct Step {
  std::vector<RefSample> ref;
  OptimalityStep s;
};

Step step_at(const NlpModel& m, Vec2 tip, Vec2 vel, Vec2 ref0, Vec2 ref_vel, double ref_f, bool contact) {
  Step st;
  Vec2 q;
  EXPECT_TRUE(plant::inverse_kinematics(m.arm, tip, &q));
  st.ref.resize(200);
  for (size_t i = 0; i < st.ref.size(); ++i) {
    st.ref[i].pos_m = ref0 + ref_vel * (0.001 * static_cast<double>(i));
    st.ref[i].vel_m_s = ref_vel;
    st.ref[i].force_n = ref_f;
  }
  st.s.in.q_rad = q;
  st.s.in.qd_rad_s = plant::jacobian(m.arm, q).inverse() * vel;
  st.s.in.ref = st.ref.data();
  st.s.in.ref_count = static_cast<int>(st.ref.size());
  st.s.in.ref_period_s = 0.001;
  st.s.in.in_contact = contact;
  return st;
}

TEST(Optimality, HeldCostIsTheObjectiveOfTheConstantSequence) {
  const NlpModel m = nlp_model(default_controller("empi"));
  Step st = step_at(m, Vec2(0.30, 0.02), Vec2(0.0, -0.15), Vec2(0.302, 0.018), Vec2(0.0, -0.15), 0.0, false);
  const NlpProblem p = nlp_problem(m, st.s.in);
  std::vector<double> seq(static_cast<size_t>(2 * m.steps));
  for (int k = 0; k < m.steps; ++k) {
    seq[static_cast<size_t>(2 * k)] = 3.0;
    seq[static_cast<size_t>(2 * k + 1)] = -10.0;  // at the bound: 40 is clipped to it below
  }
  EXPECT_DOUBLE_EQ(held_torque_cost(m, p, Vec2(3.0, -40.0)), nlp_objective(m, p, seq.data(), nullptr));
}

// The best constant torque over the horizon (the mean-level decision, eq 5.37-5.38): a grid over
// the bounds, then a pattern search that halves its step.
Vec2 best_held_torque(const NlpModel& m, const NlpProblem& p) {
  Vec2 best = Vec2::Zero();
  double fb = held_torque_cost(m, p, best);
  for (int i = -20; i <= 20; ++i)
    for (int j = -20; j <= 20; ++j) {
      const Vec2 t(m.limit_nm[0] * i / 20.0, m.limit_nm[1] * j / 20.0);
      const double f = held_torque_cost(m, p, t);
      if (f < fb) { fb = f; best = t; }
    }
  Vec2 h = m.limit_nm / 20.0;
  for (int it = 0; it < 200 && h.norm() > 1e-9; ++it) {
    bool moved = false;
    for (const Vec2& d : {Vec2(h[0], 0.0), Vec2(-h[0], 0.0), Vec2(0.0, h[1]), Vec2(0.0, -h[1])}) {
      const double f = held_torque_cost(m, p, best + d);
      if (f < fb) { fb = f; best += d; moved = true; }
    }
    if (!moved) h *= 0.5;
  }
  return best;
}

TEST(Optimality, GapIsNonNegativeAndOrdersCommands) {
  const NlpModel m = nlp_model(default_controller("empi"));
  OptimalityGapSolver g(m);
  for (const bool contact : {false, true}) {
    Step st = contact ? step_at(m, Vec2(0.39025, -0.02), Vec2(0.002, 0.075), Vec2(0.3903, -0.02), Vec2(0.0, 0.075),
                                10.0, true)
                      : step_at(m, Vec2(0.30, 0.02), Vec2(0.0, -0.15), Vec2(0.302, 0.018), Vec2(0.0, -0.15), 0.0, false);
    // Zero torque, then the best constant torque: the second is closer to optimal, not optimal.
    st.s.command_tau_nm = Vec2::Zero();
    const OptimalityGap zero = g.evaluate(st.s);
    ASSERT_NE(zero.status, NlpStatus::kFailure);
    st.s.command_tau_nm = best_held_torque(m, nlp_problem(m, st.s.in));
    const OptimalityGap good = g.evaluate(st.s);
    ASSERT_NE(good.status, NlpStatus::kFailure);
    for (const OptimalityGap* x : {&zero, &good}) {
      EXPECT_GE(x->difference, 0.0);
      EXPECT_GE(x->ratio, 1.0);
      EXPECT_NEAR(x->controller_cost - x->optimal_cost, x->difference, 1e-12 * (1.0 + x->controller_cost));
    }
    // The same state and reference: one optimum, whichever command started the NLP.
    EXPECT_NEAR(zero.optimal_cost, good.optimal_cost, 1e-4 * (1.0 + zero.optimal_cost)) << "contact " << contact;
    EXPECT_GT(zero.ratio, 2.0) << "contact " << contact;
    EXPECT_LT(good.difference, zero.difference) << "contact " << contact;
    EXPECT_GT(good.ratio, 1.01) << "contact " << contact;  // the full horizon's 2N freedoms do better
    EXPECT_EQ(zero.phase, contact ? TaskPhase::kSlide : TaskPhase::kFree);
  }
}

TEST(Optimality, PhasesFromContactAndReference) {
  RefSample r;
  EXPECT_EQ(classify_phase(false, r), TaskPhase::kFree);
  EXPECT_EQ(classify_phase(true, r), TaskPhase::kImpact);
  r.force_n = 10.0;
  EXPECT_EQ(classify_phase(true, r), TaskPhase::kHold);
  r.vel_m_s = Vec2(0.0, 0.075);
  EXPECT_EQ(classify_phase(true, r), TaskPhase::kSlide);
  EXPECT_EQ(classify_phase(false, r), TaskPhase::kFree);
  EXPECT_STREQ(task_phase_name(TaskPhase::kSlide), "slide");
}

}  // namespace
}  // namespace foresight::mpc
