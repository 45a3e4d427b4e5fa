// Digital filters of the estimators: biquad sections designed by the bilinear transform with
// frequency prewarping (Butterworth low-pass, notch, the state-variable derivative filter), their
// cascades, and their exact frequency response. Pure: no I/O; no allocation after construction.
#pragma once

#include <array>
#include <complex>
#include <cstddef>

namespace foresight::estimator {

// Coefficients of one biquad, y = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²) x (a0 normalized to 1).
struct BiquadCoeffs {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
};

// State of one biquad in transposed direct form II.
struct BiquadState {
  double s1 = 0.0, s2 = 0.0;
};

// One sample through a biquad (transposed direct form II).
inline double biquad_step(const BiquadCoeffs& c, BiquadState* s, double x) {
  const double y = c.b0 * x + s->s1;
  s->s1 = c.b1 * x - c.a1 * y + s->s2;
  s->s2 = c.b2 * x - c.a2 * y;
  return y;
}

// Sets a biquad's state to the steady state for a constant input x (no start-up transient).
void biquad_settle(const BiquadCoeffs& c, BiquadState* s, double x);

// Complex response of a biquad at f_hz for sample rate fs_hz.
std::complex<double> biquad_response(const BiquadCoeffs& c, double f_hz, double fs_hz);

// Prewarped analog frequency, rad/s, that the bilinear transform maps onto f_hz at fs_hz.
double prewarp_rad_s(double f_hz, double fs_hz);

// The analog section (b0 s² + b1 s + b2)/(a0 s² + a1 s + a2) (s in rad/s) through the bilinear
// transform s = 2 fs (1 − z⁻¹)/(1 + z⁻¹); the result is normalized so that a0 = 1.
BiquadCoeffs bilinear(double b0, double b1, double b2, double a0, double a1, double a2, double fs_hz);

// Most sections a cascade holds (Butterworth order 8 is 4 sections, plus 4 notches).
inline constexpr std::size_t kMaxSections = 8;

// A cascade of biquads (the designed filter) with its state; sized at construction, fixed after.
class Cascade {
 public:
  Cascade() = default;
  // Appends a section; throws std::length_error past kMaxSections.
  void add(const BiquadCoeffs& c);
  // Filters one sample.
  double step(double x) {
    for (std::size_t i = 0; i < n_; ++i) x = biquad_step(c_[i], &s_[i], x);
    return x;
  }
  // Steady state for a constant input x.
  void settle(double x);
  // Zero state.
  void reset();
  // Complex response at f_hz for sample rate fs_hz.
  std::complex<double> response(double f_hz, double fs_hz) const;
  // Group delay at f_hz, s (numerical derivative of the unwrapped phase).
  double group_delay_s(double f_hz, double fs_hz) const;
  std::size_t size() const { return n_; }
  const BiquadCoeffs& section(std::size_t i) const { return c_[i]; }

 private:
  std::array<BiquadCoeffs, kMaxSections> c_{};
  std::array<BiquadState, kMaxSections> s_{};
  std::size_t n_ = 0;
};

// Butterworth low-pass of `order` (1..8) with -3 dB at cutoff_hz, as cascaded biquads (a first
// order section for odd orders), bilinear transform prewarped at the cut-off. Appended to *out.
// Throws std::invalid_argument naming the bad value.
void add_butterworth_lowpass(int order, double cutoff_hz, double fs_hz, Cascade* out);

// Notch (s² + ω0²)/(s² + (ω0/Q) s + ω0²) at f0_hz with quality q (-3 dB width f0/q), prewarped at f0.
BiquadCoeffs notch(double f0_hz, double q, double fs_hz);

// Second-order Butterworth state-variable filter for derivatives: the low-pass H(s) = ω²/(s² +
// √2 ω s + ω²) and its derivatives s·H(s), s²·H(s), each a biquad with the same poles (bilinear,
// prewarped at the cut-off), so that value, first and second derivative are consistent.
struct DerivativeFilterCoeffs {
  BiquadCoeffs h, dh, ddh;
};

// Designs the derivative filter with cut-off cutoff_hz at fs_hz.
DerivativeFilterCoeffs derivative_filter(double cutoff_hz, double fs_hz);

// State of a derivative filter on one signal.
struct DerivativeFilterState {
  BiquadState h, dh, ddh;
};

// Filtered value, first and second derivative of a signal.
struct Derivatives {
  double value = 0.0, rate = 0.0, accel = 0.0;
};

// One sample through the derivative filter.
inline Derivatives derivative_step(const DerivativeFilterCoeffs& c, DerivativeFilterState* s, double x) {
  return {biquad_step(c.h, &s->h, x), biquad_step(c.dh, &s->dh, x), biquad_step(c.ddh, &s->ddh, x)};
}

// Steady state for a signal held constant at x (value x, derivatives 0).
void derivative_settle(const DerivativeFilterCoeffs& c, DerivativeFilterState* s, double x);

}  // namespace foresight::estimator
