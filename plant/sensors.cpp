#include "sensors.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace foresight::plant {

SymmetricQuantizer symmetric_quantizer(double full_scale, uint32_t bits) {
  SymmetricQuantizer q;
  q.max_count = bits >= 2 ? std::ldexp(1.0, static_cast<int>(bits) - 1) - 1.0 : 1.0;
  q.lsb = full_scale / q.max_count;
  return q;
}

double SymmetricQuantizer::apply(double v, bool* clamped) const {
  if (!std::isfinite(v)) {
    *clamped = true;
    return 0.0;
  }
  double n = std::nearbyint(v / lsb);
  if (n > max_count || n < -max_count) {
    *clamped = true;
    n = n > 0 ? max_count : -max_count;
  }
  return n * lsb;
}

AdcQuantizer adc_quantizer(double range, uint32_t bits) {
  AdcQuantizer q;
  const double half = std::ldexp(1.0, static_cast<int>(bits) - 1);
  q.lsb = range / half;
  q.min_count = -half;
  q.max_count = half - 1.0;
  return q;
}

double AdcQuantizer::apply(double v) const {
  if (!std::isfinite(v)) return 0.0;
  double n = std::nearbyint(v / lsb);
  if (n > max_count) n = max_count;
  if (n < min_count) n = min_count;
  return n * lsb;
}

double quantize_angle(double q, double cpr) {
  const double step = 2.0 * std::numbers::pi / cpr;
  return std::nearbyint(q / step) * step;
}

LowPass1 low_pass1(double f_hz, double h_s) {
  LowPass1 f;
  f.a = f_hz > 0 ? std::exp(-2.0 * std::numbers::pi * f_hz * h_s) : 0.0;
  return f;
}

void Mode2::step(double s[2], double u) const {
  const double y = phi[0][0] * s[0] + phi[0][1] * s[1] + gamma[0] * u;
  const double v = phi[1][0] * s[0] + phi[1][1] * s[1] + gamma[1] * u;
  s[0] = y;
  s[1] = v;
}

Mode2 mode2(double f_hz, double zeta, double h_s) {
  // exp of the augmented 3x3 matrix [[A, B], [0, 0]] by scaling and squaring of a Taylor series;
  // run once when the model is built.
  const double w = 2.0 * std::numbers::pi * f_hz;
  double m[3][3] = {{0, 1, 0}, {-w * w, -2 * zeta * w, w * w}, {0, 0, 0}};
  double norm = 0;
  for (auto& r : m)
    for (double& x : r) {
      x *= h_s;
      norm = std::max(norm, std::abs(x));
    }
  int squarings = 0;
  while (norm > 0.05) {
    norm /= 2;
    ++squarings;
  }
  const double scale = std::ldexp(1.0, -squarings);
  for (auto& r : m)
    for (double& x : r) x *= scale;
  double e[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, term[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int k = 1; k <= 18; ++k) {
    double next[3][3] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int l = 0; l < 3; ++l) next[i][j] += term[i][l] * m[l][j] / k;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        term[i][j] = next[i][j];
        e[i][j] += term[i][j];
      }
  }
  for (int s = 0; s < squarings; ++s) {
    double sq[3][3] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int l = 0; l < 3; ++l) sq[i][j] += e[i][l] * e[l][j];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) e[i][j] = sq[i][j];
  }
  Mode2 md;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) md.phi[i][j] = e[i][j];
    md.gamma[i] = e[i][2];
  }
  return md;
}

}  // namespace foresight::plant
