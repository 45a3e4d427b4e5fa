// Per-step compute of each controller at the thesis horizons and its growth with the horizon, and
// the cost of one predictor step alone (the unit of the rollout-count lower bound). Inputs: states
// along the thesis reference (free motion, approach, the tip pressed 0.1 mm into the wall while the
// reference is past it), so each benchmark sees free flight and contact in the run's proportions.
#include <benchmark/benchmark.h>

#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "controller.h"
#include "controller_config.h"
#include "planner/planner_config.h"
#include "planner/trajectory.h"
#include "predictor.h"

namespace {

using namespace foresight;

struct Inputs {
  std::vector<mpc::ControllerInput> in;
  std::vector<std::vector<planner::RefSample>> ref;
};

// States every 7 ms along the thesis scenario within [t0, t1).
Inputs make_inputs(double t0, double t1) {
  const config::Scenario sc = thesis_scenario();
  const planner::Trajectory traj(sc);
  const plant::ArmParams arm = mpc::model_params(default_controller("empi"));
  Inputs r;
  const double dt = 0.007, eps = 1e-4;
  for (double t = t0; t < t1; t += dt) {
    auto tip_at = [&](double s) {
      Eigen::Vector2d p = traj.at(s).pos_m;
      p[0] = std::min(p[0], 0.3901);
      return p;
    };
    Eigen::Vector2d q, q2;
    if (!plant::inverse_kinematics(arm, tip_at(t), &q) || !plant::inverse_kinematics(arm, tip_at(t + eps), &q2)) continue;
    std::vector<planner::RefSample> ref(161);
    traj.sample(t, 0.0005, 161, ref.data());
    mpc::ControllerInput in;
    in.t_s = t;
    in.q_rad = q;
    in.qd_rad_s = (q2 - q) / eps;
    const Eigen::Vector2d tip = plant::forward_kinematics(arm, q);
    const double d = tip[0] + 0.01 - 0.40;
    in.force_valid = true;
    in.in_contact = d > 0;
    in.force_n = Eigen::Vector2d(d > 0 ? 5e4 * d : 0.0, 0.0);
    in.ref_count = 161;
    in.ref_period_s = 0.0005;
    r.in.push_back(in);
    r.ref.push_back(std::move(ref));
  }
  for (size_t i = 0; i < r.in.size(); ++i) r.in[i].ref = r.ref[i].data();
  return r;
}

const Inputs& inputs(int phase) {
  static const Inputs all = make_inputs(0.0, 8.0), free_ = make_inputs(0.2, 2.9), contact = make_inputs(3.3, 6.4);
  return phase == 0 ? all : phase == 1 ? free_ : contact;
}

// Steps the controller through the inputs; reports median and p99 of the per-step time and the
// mean number of cost evaluations (rollouts) per step.
void run_controller(benchmark::State& state, const std::string& kind, int phase, int horizon_steps) {
  config::ControllerConfig c = default_controller(kind);
  if (horizon_steps > 0) {
    c.mutable_empi()->set_horizon_s(horizon_steps * c.empi().step_s());
    c.mutable_bfgs()->set_horizon_s(horizon_steps * c.bfgs().step_s());
  }
  auto ctrl = mpc::make_controller(c);
  const Inputs& in = inputs(phase);
  std::vector<double> ns;
  ns.reserve(1 << 20);
  mpc::ControllerOutput out;
  size_t i = 0;
  double evals = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    ctrl->step(in.in[i], &out);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.tau_nm);
    if (ns.size() < ns.capacity()) ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    evals += out.iterations;
    if (++i == in.in.size()) i = 0;
  }
  std::sort(ns.begin(), ns.end());
  if (!ns.empty()) {
    state.counters["p50_us"] = ns[ns.size() / 2] * 1e-3;
    state.counters["p99_us"] = ns[std::min(ns.size() - 1, ns.size() * 99 / 100)] * 1e-3;
  }
  state.counters["evals"] = evals / static_cast<double>(std::max<int64_t>(1, state.iterations()));
}

void BM_Step(benchmark::State& state, const std::string& kind, int phase) { run_controller(state, kind, phase, 0); }
void BM_Horizon(benchmark::State& state, const std::string& kind) {
  run_controller(state, kind, 0, static_cast<int>(state.range(0)));
}

// One predictor step alone: a 40-step rollout through the contact, divided by 40.
void BM_PredictorStep(benchmark::State& state, bool gauss_newton) {
  mpc::PredictorProblem p;
  p.steps = 40;
  p.x0_m = Eigen::Vector2d(0.3899, -0.05);
  p.v0_m_s = Eigen::Vector2d(0.02, 0.01);
  p.mx_inv << 0.5, 0.2, 0.2, 1.5;
  p.q1 = {2e5, 2e5, 200, 200, 50};
  for (int k = 0; k < p.steps; ++k) {
    p.rx[k] = 0.3902;
    p.ry[k] = -0.05;
    p.rf[k] = 10;
  }
  Eigen::Vector2d c(1.0, 0.5);
  Eigen::Matrix2d h;
  Eigen::Vector2d g;
  for (auto _ : state) {
    double f = gauss_newton ? mpc::rollout_gauss_newton(p, c, &h, &g, nullptr) : mpc::rollout_cost(p, c, nullptr);
    benchmark::DoNotOptimize(f);
    c[0] += 1e-12;
  }
  state.SetItemsProcessed(state.iterations() * p.steps);  // items/s = predictor steps per second
}

}  // namespace

BENCHMARK_CAPTURE(BM_PredictorStep, cost, false);
BENCHMARK_CAPTURE(BM_PredictorStep, gauss_newton, true);
BENCHMARK_CAPTURE(BM_Step, empi_all, "empi", 0);
BENCHMARK_CAPTURE(BM_Step, empi_free, "empi", 1);
BENCHMARK_CAPTURE(BM_Step, empi_contact, "empi", 2);
BENCHMARK_CAPTURE(BM_Step, empi_thesis_all, "empi-thesis", 0);
BENCHMARK_CAPTURE(BM_Step, pi_all, "pi", 0);
BENCHMARK_CAPTURE(BM_Step, joint_sd_all, "joint-sd", 0);
BENCHMARK_CAPTURE(BM_Step, bfgs_all, "bfgs", 0);
BENCHMARK_CAPTURE(BM_Step, bfgs_contact, "bfgs", 2);
BENCHMARK_CAPTURE(BM_Step, stiffness_all, "stiffness", 0);
BENCHMARK_CAPTURE(BM_Step, impedance_all, "impedance", 0);
BENCHMARK_CAPTURE(BM_Step, hybrid_all, "hybrid", 0);
BENCHMARK_CAPTURE(BM_Step, reduced_all, "reduced", 0);
BENCHMARK_CAPTURE(BM_Horizon, empi, "empi")->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Arg(160);
BENCHMARK_CAPTURE(BM_Horizon, empi_thesis, "empi-thesis")->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Arg(160);
BENCHMARK_CAPTURE(BM_Horizon, bfgs, "bfgs")->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Arg(160);

BENCHMARK_MAIN();
