// The designed filters: their measured response to sines matches the design (magnitude and phase),
// the Butterworth magnitude law holds through the prewarped bilinear map, notches null their
// frequency, and the derivative filter's outputs are derivatives of its value.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "estimator/filters.h"

namespace foresight::estimator {
namespace {

constexpr double kPi = std::numbers::pi;

// Drives a sine of f_hz through a fresh copy of `c`; returns the measured complex gain (least-squares
// fit of the output's sine and cosine over whole periods after the transient).
std::complex<double> measure(Cascade c, double f_hz, double fs_hz) {
  c.reset();
  const int settle = static_cast<int>(fs_hz * 3.0);
  const int periods = std::max(4, static_cast<int>(std::ceil(f_hz * 2.0)));
  const int n = static_cast<int>(std::lround(periods * fs_hz / f_hz));
  double ss = 0, sc = 0;
  int used = 0;
  for (int k = 0; k < settle + n; ++k) {
    const double ph = 2.0 * kPi * f_hz * k / fs_hz;
    const double y = c.step(std::sin(ph));
    if (k >= settle) {
      ss += y * std::sin(ph);
      sc += y * std::cos(ph);
      ++used;
    }
  }
  // y = A sin(ph + φ) = A cos φ sin ph + A sin φ cos ph.
  return {2.0 * ss / used, 2.0 * sc / used};
}

TEST(Filters, ButterworthMeasuredResponseMatchesDesign) {
  const double fs = 1000.0;
  for (int order : {1, 2, 3, 4}) {
    Cascade c;
    add_butterworth_lowpass(order, 50.0, fs, &c);
    for (double f : {1.0, 5.0, 20.0, 50.0, 80.0, 150.0, 300.0}) {
      const std::complex<double> design = c.response(f, fs);
      const std::complex<double> got = measure(c, f, fs);
      EXPECT_NEAR(std::abs(got), std::abs(design), 2e-3) << "order " << order << " at " << f << " Hz";
      EXPECT_NEAR(std::arg(got / design), 0.0, 2e-3) << "phase, order " << order << " at " << f << " Hz";
      // Butterworth through the prewarped bilinear map: |H|² = 1 / (1 + (tan(πf/fs)/tan(πfc/fs))^2N).
      const double r = std::tan(kPi * f / fs) / std::tan(kPi * 50.0 / fs);
      EXPECT_NEAR(std::abs(design), 1.0 / std::sqrt(1.0 + std::pow(r, 2 * order)), 1e-9);
    }
    EXPECT_NEAR(std::abs(c.response(50.0, fs)), std::sqrt(0.5), 1e-9) << "-3 dB at the cut-off";
    EXPECT_NEAR(std::abs(c.response(0.0, fs)), 1.0, 1e-12);
  }
}

TEST(Filters, NotchesNullTheirModesAndMatchMeasuredResponse) {
  const double fs = 1000.0;
  Cascade c;
  add_butterworth_lowpass(2, 50.0, fs, &c);
  c.add(notch(25.0, 2.0, fs));
  c.add(notch(30.0, 2.0, fs));
  EXPECT_LT(std::abs(c.response(25.0, fs)), 1e-9);
  EXPECT_LT(std::abs(c.response(30.0, fs)), 1e-9);
  EXPECT_NEAR(std::abs(c.response(0.0, fs)), 1.0, 1e-12);
  for (double f : {2.0, 10.0, 24.0, 25.0, 27.5, 30.0, 40.0, 100.0}) {
    const std::complex<double> design = c.response(f, fs);
    const std::complex<double> got = measure(c, f, fs);
    EXPECT_NEAR(std::abs(got), std::abs(design), 2e-3) << f << " Hz";
    if (std::abs(design) > 0.05) {
      EXPECT_NEAR(std::arg(got / design), 0.0, 5e-3) << f << " Hz";
    }
  }
  // Measured low-frequency lag equals the design's group delay.
  const double f = 1.0;
  const double lag_measured = -std::arg(measure(c, f, fs)) / (2.0 * kPi * f);
  EXPECT_NEAR(lag_measured, c.group_delay_s(0.0, fs), 2e-4);
}

TEST(Filters, SettledCascadeHasNoTransient) {
  Cascade c;
  add_butterworth_lowpass(3, 40.0, 1000.0, &c);
  c.add(notch(25.0, 2.0, 1000.0));
  c.settle(3.5);
  for (int k = 0; k < 100; ++k) EXPECT_NEAR(c.step(3.5), 3.5, 1e-12);
}

TEST(Filters, DerivativeFilterGivesConsistentDerivatives) {
  const double fs = 1000.0, fc = 20.0;
  const DerivativeFilterCoeffs d = derivative_filter(fc, fs);
  DerivativeFilterState s;
  derivative_settle(d, &s, 0.0);
  const double f = 1.5, w = 2 * kPi * f;
  double max_rate_err = 0, max_acc_err = 0;
  Derivatives prev{}, cur{};
  for (int k = 0; k < 4000; ++k) {
    prev = cur;
    cur = derivative_step(d, &s, 0.3 * std::sin(w * k / fs));
    if (k > 1000) {
      // Central difference of the outputs (trapezoid-consistent): rate ≈ Δvalue/T, accel ≈ Δrate/T.
      max_rate_err = std::max(max_rate_err, std::abs(0.5 * (cur.rate + prev.rate) - (cur.value - prev.value) * fs));
      max_acc_err = std::max(max_acc_err, std::abs(0.5 * (cur.accel + prev.accel) - (cur.rate - prev.rate) * fs));
    }
  }
  EXPECT_LT(max_rate_err, 1e-9);  // Tustin: exact for the trapezoid rule
  EXPECT_LT(max_acc_err, 1e-9);
  // And the amplitude of the derivative is ω times the value's at low frequency.
  EXPECT_NEAR(std::abs(biquad_response(d.dh, f, fs)) / std::abs(biquad_response(d.h, f, fs)), w, 1e-3 * w);
  EXPECT_NEAR(std::abs(biquad_response(d.ddh, f, fs)) / std::abs(biquad_response(d.h, f, fs)), w * w, 1e-3 * w * w);
}

TEST(Filters, BadDesignsAreRefused) {
  Cascade c;
  EXPECT_THROW(add_butterworth_lowpass(0, 50.0, 1000.0, &c), std::invalid_argument);
  EXPECT_THROW(add_butterworth_lowpass(2, 600.0, 1000.0, &c), std::invalid_argument);
  EXPECT_THROW(notch(25.0, 0.0, 1000.0), std::invalid_argument);
  EXPECT_THROW(derivative_filter(-1.0, 1000.0), std::invalid_argument);
}

}  // namespace
}  // namespace foresight::estimator
