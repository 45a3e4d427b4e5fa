// Wall time of one full-horizon NLP solve (mpc/nlp.h, Ipopt) at the default horizon (20 steps of
// 2 ms), in free motion and in contact, cold (from zero torque) and warm (from the previous solution
// shifted by one step), and its growth with the horizon (10, 20, 40 steps). Also one objective
// evaluation with its adjoint gradient and one Gauss-Newton Hessian.
#include <benchmark/benchmark.h>

#include <Eigen/LU>

#include <vector>

#include "controller_config.h"
#include "nlp.h"

namespace {

using namespace foresight;
using mpc::Vec2;

mpc::NlpModel model_with(int steps, mpc::NlpHessian h) {
  mpc::NlpModel m = mpc::nlp_model(default_controller("empi"));
  m.steps = steps;
  m.hessian = h;
  return m;
}

// Free: near A moving down, the reference 2-3 mm off. Contact: 0.25 mm into the wall, sliding up
// at 75 mm/s with 10 N asked.
mpc::NlpProblem problem(const mpc::NlpModel& m, bool contact) {
  const Vec2 tip = contact ? Vec2(0.39025, -0.02) : Vec2(0.30, 0.02);
  const Vec2 vel = contact ? Vec2(0.002, 0.075) : Vec2(0.0, -0.15);
  const Vec2 r0 = contact ? Vec2(0.3903, -0.02) : Vec2(0.302, 0.018);
  const Vec2 rv = contact ? Vec2(0.0, 0.075) : Vec2(0.0, -0.15);
  Vec2 q;
  plant::inverse_kinematics(m.arm, tip, &q);
  std::vector<planner::RefSample> ref(400);
  for (size_t i = 0; i < ref.size(); ++i) {
    ref[i].pos_m = r0 + rv * (0.001 * static_cast<double>(i));
    ref[i].vel_m_s = rv;
    ref[i].force_n = contact ? 10.0 : 0.0;
  }
  mpc::ControllerInput in;
  in.q_rad = q;
  in.qd_rad_s = plant::jacobian(m.arm, q).inverse() * vel;
  in.ref = ref.data();
  in.ref_count = static_cast<int>(ref.size());
  in.ref_period_s = 0.001;
  return mpc::nlp_problem(m, in);
}

// args: steps, contact (0/1), warm (0/1), hessian (0 limited-memory, 1 Gauss-Newton)
void BM_NlpSolve(benchmark::State& state) {
  const auto h = state.range(3) == 0 ? mpc::NlpHessian::kLimitedMemory : mpc::NlpHessian::kGaussNewton;
  const mpc::NlpModel m = model_with(static_cast<int>(state.range(0)), h);
  const mpc::NlpProblem p = problem(m, state.range(1) != 0);
  const bool warm = state.range(2) != 0;
  mpc::NlpSolver s(m);
  s.solve(p);
  double iters = 0, ok = 0, n = 0;
  for (auto _ : state) {
    if (!warm) s.reset();
    const mpc::NlpResult r = s.solve(p, 1);
    benchmark::DoNotOptimize(r.cost);
    iters += r.iterations;
    ok += r.status == mpc::NlpStatus::kSuccess ? 1 : 0;
    n += 1;
  }
  state.counters["iterations"] = iters / n;
  state.counters["success"] = ok / n;
}

void BM_NlpObjectiveGradient(benchmark::State& state) {
  const mpc::NlpModel m = model_with(static_cast<int>(state.range(0)), mpc::NlpHessian::kGaussNewton);
  const mpc::NlpProblem p = problem(m, true);
  std::vector<double> tau(static_cast<size_t>(2 * m.steps), 0.5), g(tau.size());
  for (auto _ : state) benchmark::DoNotOptimize(mpc::nlp_objective(m, p, tau.data(), g.data()));
}

void BM_NlpGaussNewtonHessian(benchmark::State& state) {
  const mpc::NlpModel m = model_with(static_cast<int>(state.range(0)), mpc::NlpHessian::kGaussNewton);
  const mpc::NlpProblem p = problem(m, true);
  std::vector<double> tau(static_cast<size_t>(2 * m.steps), 0.5);
  Eigen::MatrixXd h;
  for (auto _ : state) {
    mpc::nlp_gauss_newton(m, p, tau.data(), &h);
    benchmark::DoNotOptimize(h(0, 0));
  }
}

}  // namespace

// Default horizon (20 steps), Gauss-Newton: free / contact, cold / warm.
BENCHMARK(BM_NlpSolve)->ArgNames({"steps", "contact", "warm", "gn"})
    ->Args({20, 0, 0, 1})->Args({20, 1, 0, 1})->Args({20, 0, 1, 1})->Args({20, 1, 1, 1})
    // vs the horizon, cold, in contact and in free motion
    ->Args({10, 0, 0, 1})->Args({40, 0, 0, 1})->Args({10, 1, 0, 1})->Args({40, 1, 0, 1})
    // Ipopt's limited-memory quasi-Newton at the default horizon, for comparison
    ->Args({20, 0, 0, 0})->Args({20, 1, 0, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NlpObjectiveGradient)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NlpGaussNewtonHessian)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
