// Integrator and rigid-body dynamics: energy conservation, convergence order, no allocation,
// bit-for-bit determinism.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

#include "plant_fixture.h"

namespace {
std::atomic<bool> g_count_allocs{false};
std::atomic<long> g_allocs{0};
}  // namespace

// Counting global allocator (malloc-backed, so new/delete pair up through malloc/free).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_count_allocs.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace foresight::plant {
namespace {

using testing::quiet_config;

// Frictionless, contact-free, torque-free: the kinetic energy is a constant of the motion.
TEST(Dynamics, EnergyConservedTorqueFreeOver10s) {
  const PlantModel m = make_plant_model(ideal_config(default_plant()));
  PlantData d;
  reset_to(m, &d, Vec2{0.3, 1.2}, Vec2{2.0, -3.0});
  const double e0 = mechanical_energy(m, d);
  ASSERT_GT(e0, 0.5);
  double worst = 0;
  for (int k = 0; k < 10000; ++k) {  // 10 s at 1 ms, two 0.5 ms RKN steps each
    step_control_period(m, &d, Vec2::Zero());
    worst = std::max(worst, std::abs(mechanical_energy(m, d) - e0) / e0);
  }
  EXPECT_NEAR(outputs(d).t_s, 10.0, 1e-9);
  EXPECT_LT(worst, 1e-9) << "relative energy drift";
  // The motion is not trivial: the arm has swung through radians.
  EXPECT_GT(std::abs(outputs(d).q_rad[0] - 0.3) + std::abs(outputs(d).q_rad[1] - 1.2), 3.0);
  std::printf("relative energy drift over 10 s: %.3g\n", worst);
}

// Runs 2 s of torque-free motion with integrator step h (control period 8 ms); returns q, q̇.
State run_with_step(double h) {
  config::PlantConfig c = ideal_config(default_plant());
  c.mutable_runtime()->set_control_period_s(0.008);
  c.mutable_integrator()->set_step_s(h);
  const PlantModel m = make_plant_model(c);
  PlantData d;
  reset_to(m, &d, Vec2{0.3, 1.2}, Vec2{3.0, -4.0});
  for (int k = 0; k < 250; ++k) {
    step_control_period(m, &d, Vec2::Zero());
  }
  return d.x;
}

// 4th-order RKN: halving the step divides the global error by about 2^4 = 16.
TEST(Dynamics, IntegratorIsFourthOrder) {
  const State ref = run_with_step(0.008 / 1024);
  double err[3];
  const double steps[3] = {0.004, 0.002, 0.001};
  for (int i = 0; i < 3; ++i) {
    const State s = run_with_step(steps[i]);
    err[i] = (s.q - ref.q).norm() + 0.01 * (s.qd - ref.qd).norm();
  }
  const double r1 = err[0] / err[1], r2 = err[1] / err[2];
  EXPECT_GT(err[2], 1e-13) << "errors must stay above round-off for the ratio to mean anything";
  EXPECT_NEAR(r1, 16.0, 2.0) << "err " << err[0] << " " << err[1];
  EXPECT_NEAR(r2, 16.0, 2.0) << "err " << err[1] << " " << err[2];
  std::printf("error ratios on halving the step: %.2f %.2f\n", r1, r2);
}

// Everything on, in and out of contact: step_control_period never touches the heap.
TEST(Dynamics, NoHeapAllocationInStep) {
  config::PlantConfig c = default_plant();
  c.mutable_force_sensor()->set_platform_modes(true);
  const PlantModel m = make_plant_model(c);
  PlantData d;
  reset(m, &d);
  double fmax = 0;
  g_allocs = 0;
  g_count_allocs = true;
  for (int k = 0; k < 3000; ++k) {
    const double t = 1e-3 * k;
    // toward the wall, then along it
    const Vec2 tau = t < 1.2 ? Vec2{-25.0 * std::sin(2.5 * t), 6.0 * std::sin(2.5 * t)}
                             : Vec2{8.0 * std::sin(5.0 * t), 1.0};
    step_control_period(m, &d, tau);
    fmax = std::max(fmax, outputs(d).contact_force_n[0]);
  }
  g_count_allocs = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_GT(fmax, 1.0) << "the run must include contact";
}

// A run with friction, contact, noise and every sensor on, repeated: bit-identical outputs.
TEST(Dynamics, TwoRunsBitIdentical) {
  config::PlantConfig c = default_plant();
  c.mutable_force_sensor()->set_platform_modes(true);
  c.mutable_force_sensor()->set_noise_n(0.3);
  const PlantModel m = make_plant_model(c);
  auto one_run = [&](std::vector<PlantOutputs>* out) {
    PlantData d;
    reset(m, &d);
    bool touched = false;
    for (int k = 0; k < 2500; ++k) {
      const double t = 1e-3 * k;
      // toward the wall, then along it
      const Vec2 tau = t < 1.2 ? Vec2{-25.0 * std::sin(2.5 * t), 6.0 * std::sin(2.5 * t)}
                               : Vec2{8.0 * std::sin(5.0 * t), 1.0};
      step_control_period(m, &d, tau);
      out->push_back(outputs(d));
      touched = touched || outputs(d).contact_force_n[0] > 0;
    }
    return touched;
  };
  std::vector<PlantOutputs> a, b;
  const bool touched = one_run(&a);
  one_run(&b);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    const double va[] = {a[k].q_rad[0], a[k].q_rad[1], a[k].qd_rad_s[0], a[k].qd_rad_s[1], a[k].force_meas_n[0],
                         a[k].force_meas_n[1], a[k].contact_force_n[0], a[k].contact_force_n[1],
                         a[k].q_meas_rad[0], a[k].qd_meas_rad_s[1], a[k].tau_applied_nm[0]};
    const double vb[] = {b[k].q_rad[0], b[k].q_rad[1], b[k].qd_rad_s[0], b[k].qd_rad_s[1], b[k].force_meas_n[0],
                         b[k].force_meas_n[1], b[k].contact_force_n[0], b[k].contact_force_n[1],
                         b[k].q_meas_rad[0], b[k].qd_meas_rad_s[1], b[k].tau_applied_nm[0]};
    ASSERT_EQ(std::memcmp(va, vb, sizeof va), 0) << "period " << k;
  }
  EXPECT_TRUE(touched) << "the run should reach the wall";
}

// The configuration is checked: a bad field is refused with its name.
TEST(Dynamics, BadConfigRefusedWithFieldName) {
  config::PlantConfig c = default_plant();
  c.mutable_integrator()->set_step_s(0.0003);  // does not divide 1 ms
  try {
    make_plant_model(c);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("integrator.step_s"), std::string::npos) << e.what();
  }
  c = default_plant();
  c.clear_start_tip_m();
  c.add_start_tip_m(1.0);
  c.add_start_tip_m(0.0);
  EXPECT_THROW(make_plant_model(c), std::invalid_argument);
}

}  // namespace
}  // namespace foresight::plant
