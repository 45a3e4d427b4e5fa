// Sensor and actuator pieces of the thesis set-up (§6.1.1, §6.2.4): amplifier command quantization,
// encoder quantization, a first-order low-pass and the force platform's lightly damped modes, each
// discretized exactly for a zero-order-hold input. Pure and allocation-free.
#pragma once

#include <cstdint>

namespace foresight::plant {

// Symmetric mid-tread quantizer over ±full_scale with `bits` of resolution: levels n·lsb for
// |n| <= 2^(bits-1) - 1, so full scale is exactly reachable (amplifier commands, 8 bit).
struct SymmetricQuantizer {
  double lsb = 1.0;        // step, in the signal's unit
  double max_count = 127;  // largest |n|
  // Quantized value; sets *clamped when |v| exceeded full scale (or v was not finite: then 0).
  double apply(double v, bool* clamped) const;
};
// Quantizer for ±full_scale with 2^bits levels.
SymmetricQuantizer symmetric_quantizer(double full_scale, uint32_t bits);

// Two's-complement ADC over ±range: counts in [-2^(bits-1), 2^(bits-1) - 1], lsb = range / 2^(bits-1).
struct AdcQuantizer {
  double lsb = 1.0;
  double min_count = -2048, max_count = 2047;
  // Quantized value (rounded to the nearest count, clamped to the counts).
  double apply(double v) const;
};
// ADC for ±range_n with `bits` bits.
AdcQuantizer adc_quantizer(double range, uint32_t bits);

// Encoder of `counts_per_rev`: angle rounded to the nearest count, rad.
double quantize_angle(double q_rad, double counts_per_rev);

// First-order low-pass y' = ω (u - y), exact for an input held over each step.
struct LowPass1 {
  double a = 0.0;  // exp(-ω h); 0 passes the input through
  // Next output from the current one and the held input.
  double step(double y, double u) const { return a * y + (1.0 - a) * u; }
};
// Low-pass of cut-off f_hz (<= 0: pass-through) for steps of h_s.
LowPass1 low_pass1(double f_hz, double h_s);

// One lightly damped mode y'' + 2ζω y' + ω² y = ω² u (unit static gain), exact ZOH discretization:
// [y, y'](k+1) = Φ [y, y'](k) + Γ u(k).
struct Mode2 {
  double phi[2][2] = {{1, 0}, {0, 1}};
  double gamma[2] = {0, 0};
  // Advances the state s = {y, y'} by one step under input u.
  void step(double s[2], double u) const;
};
// Mode of natural frequency f_hz and damping ratio ζ for steps of h_s.
Mode2 mode2(double f_hz, double zeta, double h_s);

}  // namespace foresight::plant
