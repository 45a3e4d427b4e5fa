// The full-horizon NLP as an in-loop controller (mpc/nlp_controller.h) on the thesis scenario, in
// process: sim plant + force estimator + reference + the controller, in lockstep. The loop is local
// (tests/fixtures/closed_loop.h builds its controller through mpc::make_controller, where "nlp" is
// registered by the controller factory, not by this library).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "mpc/controller_config.h"
#include "planner/planner_config.h"
#include "plant/plant_config.h"
#include "config.h"
#include "estimator/force.h"
#include "fixtures/closed_loop.h"
#include "measures.h"
#include "mpc/nlp_controller.h"
#include "planner/trajectory.h"
#include "plant/plant.h"

namespace foresight::mpc {
namespace {

struct LoopResult {
  RunSeries series;
  Measures measures{};
  bool finite = true;
  std::vector<double> wall_x_m, stiffness_n_m;
};

// The thesis scenario closed around `ctrl` (as fixtures::run_closed_loop: the scenario's wall is
// the truth, 161 reference samples 0.5 ms apart, the thesis force estimator), for duration_s
// (0: the whole scenario).
LoopResult run(Controller* ctrl, double duration_s = 0.0) {
  const config::Scenario sc = thesis_scenario();
  const config::PlantConfig pc = plant_config_for(sc);  // the scenario's wall is the truth
  const plant::PlantModel pm = plant::make_plant_model(pc);
  plant::PlantData pd;
  plant::reset(pm, &pd);
  const config::ControllerConfig cc = default_controller("nlp");
  const plant::ArmParams model_arm = model_params(cc);
  const estimator::ForceModel fm = estimator::make_force_model(default_force_estimator());
  estimator::ForceData fd = estimator::make_force_data(fm);
  const planner::Trajectory traj(sc);
  const double period = pc.runtime().control_period_s();
  const auto steps = static_cast<size_t>(std::llround((duration_s > 0 ? duration_s : traj.duration_s()) / period));
  std::vector<planner::RefSample> ref(161);
  LoopResult r;
  ControllerOutput out;
  for (size_t k = 0; k < steps; ++k) {
    const plant::PlantOutputs& po = plant::outputs(pd);
    const double t = static_cast<double>(k) * period;
    ControllerInput in;
    in.t_s = t;
    in.q_rad = po.q_meas_rad;
    in.qd_rad_s = po.qd_meas_rad_s;
    estimator::ForceInput fi;
    fi.raw_n = po.force_meas_n;
    fi.fresh = po.force_fresh || k == 0;
    fi.contact_expected = traj.contact_expected(t);
    fi.tip_m = plant::forward_kinematics(model_arm, po.q_meas_rad);
    const estimator::ForceOutput fo = estimator::force_step(fm, &fd, fi);
    in.force_n = fo.force_n;
    in.in_contact = fo.in_contact;
    in.contact_event = fo.contact_event;
    in.onset_tip_m = fo.onset_tip_m;
    in.force_valid = true;
    traj.sample(t, 0.0005, static_cast<int>(ref.size()), ref.data());
    in.ref = ref.data();
    in.ref_count = static_cast<int>(ref.size());
    in.ref_period_s = 0.0005;
    ctrl->step(in, &out);
    if (!std::isfinite(out.tau_nm[0]) || !std::isfinite(out.tau_nm[1])) {
      r.finite = false;
      break;
    }
    const planner::RefSample& r0 = ref[0];
    r.series.push(t, po.tip_m[0], po.tip_m[1], po.contact_force_n[0], r0.pos_m[0], r0.pos_m[1], r0.vel_m_s[1],
                  r0.force_n);
    r.wall_x_m.push_back(out.wall_x_m);
    r.stiffness_n_m.push_back(out.stiffness_n_m);
    plant::step_control_period(pm, &pd, out.tau_nm);
  }
  r.measures = compute_measures(r.series);
  return r;
}

TEST(NlpController, FactoryBuildsItFromTheConfiguration) {
  config::ControllerConfig c = default_controller("nlp");
  c.mutable_nlp()->set_resolve_steps(4);
  const std::unique_ptr<Controller> ctrl = make_nlp_controller(c);
  ASSERT_NE(ctrl, nullptr);
  EXPECT_STREQ(ctrl->name(), "nlp");
  const NlpControllerParams p = nlp_controller_params(c);
  EXPECT_EQ(p.resolve_steps, 4);
  EXPECT_TRUE(p.estimate_wall);
  EXPECT_TRUE(p.cap_reference);
  c.mutable_nlp()->set_resolve_steps(0);  // one NLP step (2 ms) of 1 ms periods
  EXPECT_EQ(nlp_controller_params(c).resolve_steps, 2);
}

TEST(NlpController, ResolvesEveryConfiguredNumberOfSteps) {
  config::ControllerConfig c = default_controller("nlp");
  c.mutable_nlp()->set_resolve_steps(4);
  NlpController ctrl(c);
  run(&ctrl, 0.2);  // 200 steps of free hold at A
  EXPECT_EQ(ctrl.solves(), 50u);
  EXPECT_EQ(ctrl.failures(), 0u);
}

TEST(NlpController, ThesisScenarioClosedLoop) {
  config::ControllerConfig c = default_controller("nlp");
  c.mutable_nlp()->set_resolve_steps(4);
  NlpController ctrl(c);
  const LoopResult r = run(&ctrl);
  ASSERT_TRUE(r.finite);
  const Measures& m = r.measures;
  std::printf("nlp (re-solve every 4 steps, %llu solves, %llu failed, %llu at max_iter): %s\n",
              static_cast<unsigned long long>(ctrl.solves()), static_cast<unsigned long long>(ctrl.failures()),
              static_cast<unsigned long long>(ctrl.max_iteration_solves()), fixtures::measures_line(m).c_str());
  std::printf("  wall %.5f m, K %.0f N/m at the end\n", r.wall_x_m.back(), r.stiffness_n_m.back());
  // 8 s at 1 kHz, a solve every 4 periods, none failed (a failed solve is retried the next step).
  EXPECT_EQ(ctrl.solves(), 2000u);
  EXPECT_EQ(ctrl.failures(), 0u);
  // Free motion: sub-millimetre tracking (the model error is 5-50 % in θ).
  EXPECT_LT(m.free_rms_mm, 1.0);
  // The wall is found (onset, then the estimator): its belief ends within 0.5 mm of the true 0.40 m.
  EXPECT_NEAR(r.wall_x_m.back(), 0.40, 5e-4);
  // The predicted impact is met: the peak stays below what an unexpected one at the approach speed
  // would give (v·√(K·m_eff) ≈ 50 N, docs/design.md §4).
  EXPECT_LT(m.impact_peak_n, 50.0);
}

}  // namespace
}  // namespace foresight::mpc
