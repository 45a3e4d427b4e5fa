#include "filters.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace foresight::estimator {

namespace {
constexpr double kPi = std::numbers::pi;

void check_frequency(const char* what, double f_hz, double fs_hz) {
  if (!(fs_hz > 0) || !std::isfinite(fs_hz))
    throw std::invalid_argument(std::string(what) + ": sample rate must be > 0 Hz (got " + std::to_string(fs_hz) + ")");
  if (!(f_hz > 0) || !(f_hz < 0.5 * fs_hz))
    throw std::invalid_argument(std::string(what) + ": frequency must be in (0, " + std::to_string(0.5 * fs_hz) +
                                ") Hz, below Nyquist (got " + std::to_string(f_hz) + ")");
}
}  // namespace

void biquad_settle(const BiquadCoeffs& c, BiquadState* s, double x) {
  const double dc = (c.b0 + c.b1 + c.b2) / (1.0 + c.a1 + c.a2);
  const double y = dc * x;
  s->s2 = c.b2 * x - c.a2 * y;
  s->s1 = c.b1 * x - c.a1 * y + s->s2;
}

std::complex<double> biquad_response(const BiquadCoeffs& c, double f_hz, double fs_hz) {
  const std::complex<double> z1 = std::polar(1.0, -2.0 * kPi * f_hz / fs_hz);  // z⁻¹
  const std::complex<double> z2 = z1 * z1;
  return (c.b0 + c.b1 * z1 + c.b2 * z2) / (1.0 + c.a1 * z1 + c.a2 * z2);
}

double prewarp_rad_s(double f_hz, double fs_hz) { return 2.0 * fs_hz * std::tan(kPi * f_hz / fs_hz); }

BiquadCoeffs bilinear(double b0, double b1, double b2, double a0, double a1, double a2, double fs_hz) {
  const double k = 2.0 * fs_hz, k2 = k * k;
  const double d0 = a0 * k2 + a1 * k + a2;
  BiquadCoeffs c;
  c.b0 = (b0 * k2 + b1 * k + b2) / d0;
  c.b1 = (-2.0 * b0 * k2 + 2.0 * b2) / d0;
  c.b2 = (b0 * k2 - b1 * k + b2) / d0;
  c.a1 = (-2.0 * a0 * k2 + 2.0 * a2) / d0;
  c.a2 = (a0 * k2 - a1 * k + a2) / d0;
  return c;
}

void Cascade::add(const BiquadCoeffs& c) {
  if (n_ >= kMaxSections)
    throw std::length_error("filter cascade: more than " + std::to_string(kMaxSections) + " sections");
  c_[n_] = c;
  s_[n_] = {};
  ++n_;
}

void Cascade::settle(double x) {
  for (std::size_t i = 0; i < n_; ++i) {
    biquad_settle(c_[i], &s_[i], x);
    const auto& c = c_[i];
    x *= (c.b0 + c.b1 + c.b2) / (1.0 + c.a1 + c.a2);
  }
}

void Cascade::reset() {
  for (auto& s : s_) s = {};
}

std::complex<double> Cascade::response(double f_hz, double fs_hz) const {
  std::complex<double> h = 1.0;
  for (std::size_t i = 0; i < n_; ++i) h *= biquad_response(c_[i], f_hz, fs_hz);
  return h;
}

double Cascade::group_delay_s(double f_hz, double fs_hz) const {
  const double df = std::max(1e-6 * fs_hz, 1e-4);
  const double f0 = std::max(f_hz - df, 0.0), f1 = f_hz + df;
  // The phase of the ratio needs no unwrapping for a small step.
  const double dphi = std::arg(response(f1, fs_hz) / response(f0, fs_hz));
  return -dphi / (2.0 * kPi * (f1 - f0));
}

void add_butterworth_lowpass(int order, double cutoff_hz, double fs_hz, Cascade* out) {
  if (order < 1 || order > 8)
    throw std::invalid_argument("Butterworth low-pass: order must be in [1, 8] (got " + std::to_string(order) + ")");
  check_frequency("Butterworth low-pass cut-off", cutoff_hz, fs_hz);
  const double w = prewarp_rad_s(cutoff_hz, fs_hz);
  // Analog poles ω·exp(j(π/2 + θk)), θk = (2k+1)π/(2N): sections s² + 2ω sin θk s + ω².
  for (int k = 0; k < order / 2; ++k) {
    const double th = (2.0 * k + 1.0) * kPi / (2.0 * order);
    out->add(bilinear(0.0, 0.0, w * w, 1.0, 2.0 * w * std::sin(th), w * w, fs_hz));
  }
  if (order % 2 == 1) {
    // First-order section ω/(s + ω), written directly so that no pole sits at z = −1.
    const double k = 2.0 * fs_hz;
    BiquadCoeffs c;
    c.b0 = c.b1 = w / (k + w);
    c.a1 = (w - k) / (k + w);
    out->add(c);
  }
}

BiquadCoeffs notch(double f0_hz, double q, double fs_hz) {
  check_frequency("notch", f0_hz, fs_hz);
  if (!(q > 0)) throw std::invalid_argument("notch: quality must be > 0 (got " + std::to_string(q) + ")");
  const double w = prewarp_rad_s(f0_hz, fs_hz);
  return bilinear(1.0, 0.0, w * w, 1.0, w / q, w * w, fs_hz);
}

DerivativeFilterCoeffs derivative_filter(double cutoff_hz, double fs_hz) {
  check_frequency("derivative filter cut-off", cutoff_hz, fs_hz);
  const double w = prewarp_rad_s(cutoff_hz, fs_hz);
  const double a1 = std::numbers::sqrt2 * w, a2 = w * w;
  DerivativeFilterCoeffs c;
  c.h = bilinear(0.0, 0.0, w * w, 1.0, a1, a2, fs_hz);
  c.dh = bilinear(0.0, w * w, 0.0, 1.0, a1, a2, fs_hz);
  c.ddh = bilinear(w * w, 0.0, 0.0, 1.0, a1, a2, fs_hz);
  return c;
}

void derivative_settle(const DerivativeFilterCoeffs& c, DerivativeFilterState* s, double x) {
  biquad_settle(c.h, &s->h, x);
  biquad_settle(c.dh, &s->dh, x);
  biquad_settle(c.ddh, &s->ddh, x);
}

}  // namespace foresight::estimator
