// Force estimator: the bias converges to the sensor offset within its noise, a step of contact is
// detected within the bound of docs/estimators.md, noise alone never triggers over a long
// free-motion run, and the onset position is where the force began.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimator/estimator_config.h"
#include "estimator/force.h"

namespace foresight::estimator {
namespace {

// A 400 Hz, 12-bit (±100 N) sensor read at 1 kHz: offset + noise, held between samples.
struct FakeSensor {
  Vec2 offset_n{2.0, -1.0};
  double noise_n = 0.05;
  std::mt19937_64 rng{7};
  std::normal_distribution<double> n01{0.0, 1.0};
  Vec2 held = Vec2::Zero();
  int k = 0;
  ForceInput next(const Vec2& true_force_n, bool expected) {
    ForceInput in;
    // 400 Hz samples at 1 kHz steps: a new sample at steps 0, 2.5, 5, ... (rounded up).
    const bool fresh = (k * 2) / 5 != ((k - 1) * 2) / 5 || k == 0;
    if (fresh) {
      for (int i = 0; i < 2; ++i) {
        const double lsb = 100.0 / 2048.0;
        held[i] = lsb * std::round((true_force_n[i] + offset_n[i] + noise_n * n01(rng)) / lsb);
      }
    }
    ++k;
    in.raw_n = held;
    in.fresh = fresh;
    in.contact_expected = expected;
    return in;
  }
};

TEST(ForceEstimator, BiasConvergesToOffsetWithinNoise) {
  const ForceModel m = make_force_model(default_force_estimator());
  ForceData d = make_force_data(m);
  FakeSensor s;
  ForceOutput o;
  for (int k = 0; k < 1500; ++k) o = force_step(m, &d, s.next(Vec2::Zero(), false));
  ASSERT_TRUE(o.bias_ready);
  // 1 s at 400 Hz: 400 samples; σ/√N with the quantization step added to the noise.
  const double lsb = 100.0 / 2048.0;
  const double sigma = std::sqrt(0.05 * 0.05 + lsb * lsb / 12.0) / std::sqrt(400.0);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(o.bias_n[i], s.offset_n[i], 4.0 * sigma) << "axis " << i;
  EXPECT_LT(std::abs(o.force_n[0]), 0.1);
  EXPECT_FALSE(o.in_contact);
}

TEST(ForceEstimator, BiasIsNotTakenWhileContactIsExpected) {
  const ForceModel m = make_force_model(default_force_estimator());
  ForceData d = make_force_data(m);
  FakeSensor s;
  // A pressed contact while the planner expects it does not enter the bias.
  for (int k = 0; k < 2000; ++k) force_step(m, &d, s.next(Vec2(10.0, 0.0), true));
  EXPECT_FALSE(d.bias_ready);
  for (int k = 0; k < 1500; ++k) force_step(m, &d, s.next(Vec2::Zero(), false));
  EXPECT_TRUE(d.bias_ready);
  EXPECT_NEAR(d.bias_n[0], 2.0, 0.02);
}

TEST(ForceEstimator, RebiasFollowsANewOffset) {
  const ForceModel m = make_force_model(default_force_estimator());
  ForceData d = make_force_data(m);
  FakeSensor s;
  for (int k = 0; k < 1500; ++k) force_step(m, &d, s.next(Vec2::Zero(), false));
  s.offset_n = Vec2(2.5, -0.5);  // drift
  request_rebias(&d);
  EXPECT_NEAR(d.bias_n[0], 2.0, 0.02) << "the old bias stays in use until the new window is full";
  for (int k = 0; k < 1500; ++k) force_step(m, &d, s.next(Vec2::Zero(), false));
  EXPECT_NEAR(d.bias_n[0], 2.5, 0.02);
  EXPECT_NEAR(d.bias_n[1], -0.5, 0.02);
}

// docs/estimators.md: with the default filter, a contact force step reaching the estimator is
// detected within 15 ms if it is at least 4 N (2 × contact_on_n), 4 ms if at least 6 N, 3 ms if at
// least 10 N; the sensor's 400 Hz sampling adds up to 2.5 ms.
TEST(ForceEstimator, StepOfContactIsDetectedWithinTheStatedBound) {
  const ForceModel m = make_force_model(default_force_estimator());
  const struct {
    double step_n, bound_s;
  } table[] = {{4.0, 0.015}, {6.0, 0.004}, {10.0, 0.003}, {50.0, 0.003}};
  for (const auto& row : table) {
    EXPECT_LE(detection_delay_s(m, row.step_n), row.bound_s) << row.step_n << " N";
    // Through the sampled, quantized, noisy sensor, starting at each phase of the 400 Hz sampling.
    for (int phase = 0; phase < 5; ++phase) {
      ForceData d = make_force_data(m);
      FakeSensor s;
      for (int k = 0; k < 1200 + phase; ++k) force_step(m, &d, s.next(Vec2::Zero(), false));
      int detected = -1;
      for (int k = 0; k < 100; ++k) {
        if (force_step(m, &d, s.next(Vec2(row.step_n, 0.0), true)).in_contact) {
          detected = k;
          break;
        }
      }
      ASSERT_GE(detected, 0) << row.step_n << " N not detected";
      EXPECT_LE(detected * 1e-3, row.bound_s + 0.0025 + 1e-9) << row.step_n << " N, phase " << phase;
    }
  }
}

TEST(ForceEstimator, NoiseAloneNeverTriggersOverALongFreeRun) {
  const ForceModel m = make_force_model(default_force_estimator());
  ForceData d = make_force_data(m);
  FakeSensor s;
  s.noise_n = 0.2;  // four times the plant's default noise
  double peak = 0;
  for (int k = 0; k < 60000; ++k) {
    const ForceOutput o = force_step(m, &d, s.next(Vec2::Zero(), false));
    ASSERT_FALSE(o.in_contact) << "false contact at " << k * 1e-3 << " s";
    if (k > 10) peak = std::max(peak, std::abs(o.force_n[0]));
  }
  EXPECT_EQ(d.onsets, 0u);
  EXPECT_LT(peak, 0.5 * m.contact_off_n);
}

TEST(ForceEstimator, OnsetAndLossWithTheTipWhereTheForceBegan) {
  const ForceModel m = make_force_model(default_force_estimator());
  ForceData d = make_force_data(m);
  FakeSensor s;
  for (int k = 0; k < 1500; ++k) force_step(m, &d, s.next(Vec2::Zero(), false));
  // The tip approaches a wall at x_c = 0.39 m at 0.1 m/s (K = 5e4 N/m) to 30 N, holds, then leaves
  // at 0.1 m/s.
  const double xc = 0.39, k_n_m = 5e4;
  double x = 0.385;
  int onsets = 0, losses = 0;
  for (int k = 0; k < 1000; ++k) {
    const double v = k < 56 ? 0.1 : (k < 400 ? 0.0 : -0.1);
    x += v * 1e-3;
    ForceInput in = s.next(Vec2(k_n_m * std::max(0.0, x - xc), 0.0), true);
    in.tip_m = Vec2(x, 0.0);
    const ForceOutput o = force_step(m, &d, in);
    if (o.contact_event && o.in_contact) {
      ++onsets;
      // The tip where the unfiltered force last stood below contact_off_n: within 1 N / K plus one
      // sensor sample (2.5 ms) of travel of the true contact point.
      EXPECT_NEAR(o.onset_tip_m[0], xc, 1.0 / k_n_m + 0.1 * 0.0025 + 1e-6);
      EXPECT_LT(k, 52 + 8) << "onset late";
    }
    if (o.contact_event && !o.in_contact) {
      ++losses;
      EXPECT_GT(k, 400);
    }
  }
  EXPECT_EQ(onsets, 1);
  EXPECT_EQ(losses, 1);
  EXPECT_FALSE(d.in_contact);
}

}  // namespace
}  // namespace foresight::estimator
