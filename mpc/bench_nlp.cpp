// Wall time of one full-horizon NLP solve (mpc/nlp.h, Ipopt), in free motion and in contact, cold
// (from zero torque) and warm (receding horizon: each problem starts one NLP step further along the
// previous solution's prediction, its reference one step later, solved from the previous solution
// shifted by one step with its bound multipliers), against the horizon (10, 20, 40, 80 steps of
// 2 ms; 20 is the configured horizon, 0.04 s). Also one objective evaluation with its adjoint
// gradient and one Gauss-Newton Hessian.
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
// at 75 mm/s with 10 N asked. The reference is sampled every 1 ms, 0.6 s long.
struct Scene {
  std::vector<planner::RefSample> ref;
  mpc::ControllerInput in;
};

Scene scene(const mpc::NlpModel& m, bool contact) {
  const Vec2 tip = contact ? Vec2(0.39025, -0.02) : Vec2(0.30, 0.02);
  const Vec2 vel = contact ? Vec2(0.002, 0.075) : Vec2(0.0, -0.15);
  const Vec2 r0 = contact ? Vec2(0.3903, -0.02) : Vec2(0.302, 0.018);
  const Vec2 rv = contact ? Vec2(0.0, 0.075) : Vec2(0.0, -0.15);
  Scene s;
  Vec2 q;
  plant::inverse_kinematics(m.arm, tip, &q);
  s.ref.resize(600);
  for (size_t i = 0; i < s.ref.size(); ++i) {
    s.ref[i].pos_m = r0 + rv * (0.001 * static_cast<double>(i));
    s.ref[i].vel_m_s = rv;
    s.ref[i].force_n = contact ? 10.0 : 0.0;
  }
  s.in.q_rad = q;
  s.in.qd_rad_s = plant::jacobian(m.arm, q).inverse() * vel;
  s.in.ref = s.ref.data();
  s.in.ref_count = static_cast<int>(s.ref.size());
  s.in.ref_period_s = 0.001;
  return s;
}

// `count` problems of a receding horizon: problem i + 1 starts where solution i predicts the arm
// one NLP step later (its first torque applied to the model), the reference read one step later.
std::vector<mpc::NlpProblem> receding(const mpc::NlpModel& m, const Scene& sc, int count) {
  std::vector<mpc::NlpProblem> ps;
  mpc::NlpSolver s(m);
  mpc::ControllerInput in = sc.in;
  for (int i = 0; i < count; ++i) {
    ps.push_back(mpc::nlp_problem(m, in, i * m.step_s));
    const mpc::NlpResult r = s.solve(ps.back(), 1);
    in.q_rad = r.predicted.q_rad[0];
    in.qd_rad_s = r.predicted.qd_rad_s[0];
  }
  return ps;
}

constexpr int kRecedingProblems = 30;

// args: steps, contact (0/1), warm (0/1), hessian (0 limited-memory, 1 Gauss-Newton)
void BM_NlpSolve(benchmark::State& state) {
  const auto h = state.range(3) == 0 ? mpc::NlpHessian::kLimitedMemory : mpc::NlpHessian::kGaussNewton;
  const mpc::NlpModel m = model_with(static_cast<int>(state.range(0)), h);
  const Scene sc = scene(m, state.range(1) != 0);
  const bool warm = state.range(2) != 0;
  const std::vector<mpc::NlpProblem> ps = warm ? receding(m, sc, kRecedingProblems)
                                               : std::vector<mpc::NlpProblem>{mpc::nlp_problem(m, sc.in)};
  mpc::NlpSolver s(m);
  s.solve(ps[0]);
  size_t i = 1 % ps.size();
  double iters = 0, ok = 0, n = 0;
  for (auto _ : state) {
    if (!warm) {
      s.reset();
    } else if (i == 0) {  // the cycle restarts: its first problem solved cold, untimed
      state.PauseTiming();
      s.reset();
      s.solve(ps[0]);
      i = 1;
      state.ResumeTiming();
    }
    const mpc::NlpResult r = s.solve(ps[i], 1);
    benchmark::DoNotOptimize(r.cost);
    iters += r.iterations;
    ok += r.status == mpc::NlpStatus::kSuccess ? 1 : 0;
    n += 1;
    i = (i + 1) % ps.size();
  }
  state.counters["iterations"] = iters / n;
  state.counters["success"] = ok / n;
}

void BM_NlpObjectiveGradient(benchmark::State& state) {
  const mpc::NlpModel m = model_with(static_cast<int>(state.range(0)), mpc::NlpHessian::kGaussNewton);
  const mpc::NlpProblem p = mpc::nlp_problem(m, scene(m, true).in);
  std::vector<double> tau(static_cast<size_t>(2 * m.steps), 0.5), g(tau.size());
  for (auto _ : state) benchmark::DoNotOptimize(mpc::nlp_objective(m, p, tau.data(), g.data()));
}

void BM_NlpGaussNewtonHessian(benchmark::State& state) {
  const mpc::NlpModel m = model_with(static_cast<int>(state.range(0)), mpc::NlpHessian::kGaussNewton);
  const mpc::NlpProblem p = mpc::nlp_problem(m, scene(m, true).in);
  std::vector<double> tau(static_cast<size_t>(2 * m.steps), 0.5);
  Eigen::MatrixXd h;
  for (auto _ : state) {
    mpc::nlp_gauss_newton(m, p, tau.data(), &h);
    benchmark::DoNotOptimize(h(0, 0));
  }
}

}  // namespace

// Configured horizon (20 steps), Gauss-Newton: free / contact, cold / warm; then the horizon growth.
BENCHMARK(BM_NlpSolve)->ArgNames({"steps", "contact", "warm", "gn"})
    ->Args({20, 0, 0, 1})->Args({20, 1, 0, 1})->Args({20, 0, 1, 1})->Args({20, 1, 1, 1})
    ->ArgsProduct({{10, 40, 80}, {0, 1}, {0, 1}, {1}})
    // Ipopt's limited-memory quasi-Newton at the configured horizon, for comparison
    ->Args({20, 0, 0, 0})->Args({20, 1, 0, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NlpObjectiveGradient)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NlpGaussNewtonHessian)->Arg(10)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
