// Sensors and actuators of the thesis set-up: encoder quantization, amplifier resolution, bandwidth
// and saturation, force sensor sampling/hold/ADC, seeded noise, force platform modes.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "plant_fixture.h"

namespace foresight::plant {
namespace {

config::PlantConfig free_config() {
  config::PlantConfig c = testing::quiet_config();
  c.set_contact_off(true);
  c.mutable_friction()->set_model(config::NONE);
  return c;
}

TEST(Sensors, EncoderQuantizationStepAndVelocityEstimate) {
  config::PlantConfig c = free_config();
  c.mutable_encoders()->set_enabled(true);
  const PlantModel m = make_plant_model(c);
  const double step[2] = {2 * std::numbers::pi / 640000, 2 * std::numbers::pi / 409600};
  PlantData d;
  reset_to(m, &d, Vec2{0.3, 1.2}, Vec2{0.3, -0.5});
  const auto out = testing::run(m, &d, Vec2::Zero(), 300);
  for (const auto& o : out)
    for (int i = 0; i < 2; ++i) {
      const double n = o.q_meas_rad[i] / step[i];
      ASSERT_NEAR(n, std::round(n), 1e-6) << "not on the encoder's grid";
      ASSERT_LE(std::abs(o.q_meas_rad[i] - o.q_rad[i]), 0.5 * step[i] * (1 + 1e-9));
    }
  // velocity from quantized positions (difference + 200 Hz low-pass): within a few counts per period
  for (size_t k = 50; k < out.size(); ++k)
    for (int i = 0; i < 2; ++i) ASSERT_NEAR(out[k].qd_meas_rad_s[i], out[k].qd_rad_s[i], 3 * step[i] / 1e-3);
}

TEST(Sensors, AmplifierBandwidthResolutionAndSaturation) {
  config::PlantConfig c = free_config();
  c.mutable_actuators()->set_enabled(true);
  const PlantModel m = make_plant_model(c);
  PlantData d;
  reset(m, &d);
  // 120 Hz first order: after one 1 ms period from zero, 1 - exp(-2π·120·1e-3) of the step
  const double lsb1 = 90.0 / 127, lsb2 = 10.0 / 127;
  step_control_period(m, &d, Vec2{10.3, 0.5});
  const double frac = 1 - std::exp(-2 * std::numbers::pi * 120 * 1e-3);
  EXPECT_NEAR(outputs(d).tau_applied_nm[0], 15 * lsb1 * frac, 1e-12);  // 10.3 N·m -> 15 counts of 90/127
  EXPECT_NEAR(outputs(d).tau_applied_nm[1], 6 * lsb2 * frac, 1e-12);   // 0.5 N·m -> 6 counts of 10/127
  testing::run(m, &d, Vec2{10.3, 0.5}, 30);
  EXPECT_NEAR(outputs(d).tau_applied_nm[0], 15 * lsb1, 1e-8);
  EXPECT_EQ(outputs(d).clamped_commands, 0u);
  // beyond the limits: clamped to exactly ±limit, and every such command counted
  testing::run(m, &d, Vec2{200.0, -20.0}, 40);
  EXPECT_NEAR(outputs(d).tau_applied_nm[0], 90.0, 1e-8);
  EXPECT_NEAR(outputs(d).tau_applied_nm[1], -10.0, 1e-8);
  EXPECT_EQ(outputs(d).clamped_commands, 40u);
  step_control_period(m, &d, Vec2{std::nan(""), 0.0});
  EXPECT_EQ(outputs(d).clamped_commands, 41u) << "a non-finite command is refused and counted";
  testing::run(m, &d, Vec2{std::nan(""), 0.0}, 40);
  EXPECT_NEAR(outputs(d).tau_applied_nm[0], 0.0, 1e-8);
}

// Tip pressed on the frictionless wall with 10 N: samples every 2.5 ms, held between, 12-bit grid.
TEST(Sensors, ForceSensorSamplesAt400HzHoldsAndQuantizes) {
  config::PlantConfig c = testing::quiet_config();
  c.mutable_friction()->set_model(config::NONE);
  c.mutable_environment()->set_mu_kinetic(0);
  c.mutable_environment()->set_mu_static(0);
  c.mutable_force_sensor()->set_enabled(true);
  c.mutable_force_sensor()->set_noise_n(0.0);
  const PlantModel m = make_plant_model(c);
  const Vec2 q0 = testing::ik(m, Vec2{m.contact.x_wall_m - m.contact.radius_m + 10.0 / m.contact.stiffness_n_m, -0.05});
  PlantData d;
  reset_to(m, &d, q0, Vec2::Zero());
  const Vec2 tau = jacobian(m.arm, q0).transpose() * Vec2{10.0, 0.0};
  const auto out = testing::run(m, &d, tau, 200);
  const double lsb = 100.0 / 2048;
  int fresh = 0;
  std::vector<double> fresh_t;
  for (size_t k = 0; k < out.size(); ++k) {
    const auto& o = out[k];
    if (o.force_fresh) {
      ++fresh;
      fresh_t.push_back(o.t_s);
    } else if (k > 0) {
      ASSERT_EQ(o.force_meas_n[0], out[k - 1].force_meas_n[0]) << "held between samples";
    }
    for (int a = 0; a < 2; ++a) ASSERT_NEAR(o.force_meas_n[a] / lsb, std::round(o.force_meas_n[a] / lsb), 1e-9);
  }
  EXPECT_EQ(fresh, 80);  // 400 Hz over 0.2 s
  for (size_t i = 2; i < fresh_t.size(); ++i) EXPECT_NEAR(fresh_t[i] - fresh_t[i - 2], 0.005, 1e-9);
  EXPECT_NEAR(out.back().force_meas_n[0], 10.0 + m.force_offset_n[0], lsb);
  EXPECT_NEAR(out.back().force_meas_n[1], m.force_offset_n[1], lsb);
}

std::vector<double> noisy_samples(uint64_t seed) {
  config::PlantConfig c = free_config();
  c.mutable_force_sensor()->set_enabled(true);
  c.mutable_force_sensor()->set_noise_n(0.5);
  c.set_seed(seed);
  const PlantModel m = make_plant_model(c);
  PlantData d;
  reset(m, &d);
  std::vector<double> v;
  for (const auto& o : testing::run(m, &d, Vec2::Zero(), 4000))
    if (o.force_fresh) v.push_back(o.force_meas_n[0] - m.force_offset_n[0]);
  return v;
}

TEST(Sensors, SeededNoiseIsReproducibleWithItsStandardDeviation) {
  const auto a = noisy_samples(7), b = noisy_samples(7), c = noisy_samples(8);
  ASSERT_EQ(a, b) << "same seed, same noise";
  EXPECT_NE(a, c) << "another seed, other noise";
  double s = 0, s2 = 0;
  for (double x : a) s += x, s2 += x * x;
  const double n = static_cast<double>(a.size()), mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(n, 1600, 1);
  EXPECT_NEAR(mean, 0.0, 0.05);
  EXPECT_NEAR(sd, std::sqrt(0.25 + std::pow(100.0 / 2048, 2) / 12), 0.05);
}

TEST(Sensors, PlatformModeRingsAtItsFrequency) {
  for (const double f : {25.0, 30.0}) {
    const Mode2 md = mode2(f, 0.02, 5e-4);
    double s[2] = {1.0, 0.0};
    int crossings = 0;
    double prev = s[0];
    for (int k = 0; k < 2000; ++k) {  // 1 s, free response
      md.step(s, 0.0);
      if ((s[0] > 0) != (prev > 0)) ++crossings;
      prev = s[0];
    }
    EXPECT_NEAR(crossings / 2.0, f * std::sqrt(1 - 0.02 * 0.02), 0.6);
    // unit static gain
    double u[2] = {0.0, 0.0};
    for (int k = 0; k < 40000; ++k) md.step(u, 3.0);
    EXPECT_NEAR(u[0], 3.0, 1e-6);
  }
}

// In the plant: after a short impact, the platform (switched on, sensor off) rings at 25 and 30 Hz.
TEST(Sensors, PlatformModesRingAfterImpact) {
  config::PlantConfig c = testing::quiet_config();
  c.mutable_friction()->set_model(config::NONE);
  c.mutable_environment()->set_mu_kinetic(0);
  c.mutable_environment()->set_mu_static(0);
  c.mutable_force_sensor()->set_platform_modes(true);
  const PlantModel m = make_plant_model(c);
  const Vec2 q0 = testing::ik(m, Vec2{m.contact.x_wall_m - m.contact.radius_m - 5e-4, -0.05});
  PlantData d;
  reset_to(m, &d, q0, jacobian(m.arm, q0).inverse() * Vec2{0.1, 0.0});
  std::vector<double> after;
  bool hit = false;
  for (int k = 0; k < 2000 && after.size() < 1000; ++k) {
    step_control_period(m, &d, Vec2::Zero());
    const auto& o = outputs(d);
    hit = hit || o.contact_force_n[0] > 0;
    if (hit && o.contact_force_n[0] == 0) after.push_back(o.force_meas_n[0]);
  }
  ASSERT_EQ(after.size(), 1000u) << "the tip must bounce off";
  auto dft = [&](double f) {
    std::complex<double> acc = 0;
    for (size_t k = 0; k < after.size(); ++k)
      acc += after[k] * std::exp(std::complex<double>(0, -2 * std::numbers::pi * f * 1e-3 * static_cast<double>(k)));
    return std::abs(acc);
  };
  for (const double off : {10.0, 18.0, 40.0}) {
    EXPECT_GT(dft(25.0), 5 * dft(off)) << off;
    EXPECT_GT(dft(30.0), 5 * dft(off)) << off;
  }
  // and without the platform modes the measured force is the true one
  c.mutable_force_sensor()->set_platform_modes(false);
  const PlantModel m2 = make_plant_model(c);
  reset_to(m2, &d, q0, jacobian(m2.arm, q0).inverse() * Vec2{0.1, 0.0});
  for (int k = 0; k < 100; ++k) {
    step_control_period(m2, &d, Vec2::Zero());
    ASSERT_EQ(outputs(d).force_meas_n[0], outputs(d).contact_force_n[0]);
  }
}

}  // namespace
}  // namespace foresight::plant
