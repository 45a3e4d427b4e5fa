// Cost of one control period (1 ms, two 0.5 ms plant steps) of the sim plant, free and in contact.
#include <benchmark/benchmark.h>

#include <cmath>

#include "plant_config.h"
#include "plant.h"

namespace {

using foresight::plant::Vec2;

// Free motion: all effects on, a slowly varying torque that keeps both joints sliding.
void BM_StepFree(benchmark::State& st) {
  const auto model = foresight::plant::make_plant_model(foresight::default_plant());
  foresight::plant::PlantData data;
  foresight::plant::reset(model, &data);
  long k = 0;
  for (auto _ : st) {
    const double t = 1e-3 * static_cast<double>(k++ % 4000);
    const Vec2 tau{12.0 * std::sin(3.0 * t), 1.5 * std::cos(4.0 * t)};
    foresight::plant::step_control_period(model, &data, tau);
    if (k % 4000 == 0) foresight::plant::reset(model, &data);
    benchmark::DoNotOptimize(foresight::plant::outputs(data).q_rad);
  }
}
BENCHMARK(BM_StepFree);

// In contact: the tip pressed on the wall (~10 N) and sliding along it, 8 sub-steps per step.
void BM_StepContact(benchmark::State& st, bool slide) {
  auto cfg = foresight::default_plant();
  const double wall = cfg.environment().wall_x_m(), r = cfg.environment().tip_radius_m();
  cfg.clear_start_tip_m();
  cfg.add_start_tip_m(wall - r + 2e-4);
  cfg.add_start_tip_m(-0.05);
  const auto model = foresight::plant::make_plant_model(cfg);
  foresight::plant::PlantData data;
  foresight::plant::reset(model, &data);
  const auto j = foresight::plant::jacobian(model.arm, model.q0_rad);
  const Vec2 tau = j.transpose() * Vec2{10.0, slide ? 4.0 : 0.5};
  long k = 0;
  for (auto _ : st) {
    foresight::plant::step_control_period(model, &data, tau);
    if (++k % 1000 == 0) foresight::plant::reset(model, &data);
    benchmark::DoNotOptimize(foresight::plant::outputs(data).contact_force_n);
  }
}
BENCHMARK_CAPTURE(BM_StepContact, hold, false);
BENCHMARK_CAPTURE(BM_StepContact, slide, true);

}  // namespace

BENCHMARK_MAIN();
