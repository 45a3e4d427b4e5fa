// The scalar types the model (plant/arm.h, plant/contact.h, plant/friction.h) is instantiated with
// besides double: forward-mode dual numbers with a fixed number of derivatives (no allocation).
// `Dual2` carries two (the Cartesian predictor's sensitivities to its 2-vector decision), `Dual<N>`
// carries N (the NLP's local Jacobians with respect to (q, q̇, τ)). The value part of every
// operation is the double operation itself, so a model evaluated in a dual type has the values of
// the double evaluation (up to the division of two duals, whose value is a·(1/b)).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

namespace foresight::plant {

// The value of a double (the model templates read values through value(), found for duals by ADL).
inline double value(double x) { return x; }

// Scalar with two forward-mode derivatives d0, d1.
struct Dual2 {
  double v = 0.0;
  double d0 = 0.0, d1 = 0.0;
  Dual2() = default;
  Dual2(double x) : v(x) {}  // NOLINT: implicit from a constant on purpose
  Dual2(double x, double a, double b) : v(x), d0(a), d1(b) {}
};
inline Dual2 operator+(Dual2 a, Dual2 b) { return {a.v + b.v, a.d0 + b.d0, a.d1 + b.d1}; }
inline Dual2 operator-(Dual2 a, Dual2 b) { return {a.v - b.v, a.d0 - b.d0, a.d1 - b.d1}; }
inline Dual2 operator-(Dual2 a) { return {-a.v, -a.d0, -a.d1}; }
inline Dual2 operator*(Dual2 a, Dual2 b) { return {a.v * b.v, a.d0 * b.v + a.v * b.d0, a.d1 * b.v + a.v * b.d1}; }
inline Dual2 operator*(double s, Dual2 a) { return {s * a.v, s * a.d0, s * a.d1}; }
inline Dual2 operator*(Dual2 a, double s) { return {s * a.v, s * a.d0, s * a.d1}; }
inline Dual2 operator/(Dual2 a, Dual2 b) {
  const double inv = 1.0 / b.v;
  return {a.v * inv, (a.d0 * b.v - a.v * b.d0) * inv * inv, (a.d1 * b.v - a.v * b.d1) * inv * inv};
}
inline Dual2 operator/(Dual2 a, double s) { return {a.v / s, a.d0 / s, a.d1 / s}; }
// f(a) for f(a.v) = fv, f'(a.v) = dv.
inline Dual2 chain(double fv, double dv, Dual2 a) { return {fv, dv * a.d0, dv * a.d1}; }
inline Dual2 sin(Dual2 a) { return chain(std::sin(a.v), std::cos(a.v), a); }
inline Dual2 cos(Dual2 a) { return chain(std::cos(a.v), -std::sin(a.v), a); }
inline Dual2 exp(Dual2 a) {
  const double e = std::exp(a.v);
  return chain(e, e, a);
}
inline Dual2 tanh(Dual2 a) {
  const double t = std::tanh(a.v);
  return chain(t, 1.0 - t * t, a);
}
inline Dual2 abs(Dual2 a) { return a.v < 0 ? -a : a; }
// a^p for a ≥ 0 (at a = 0 the derivative is taken as its limit: 0 for p > 1).
inline Dual2 pow(Dual2 a, double p) {
  const double y = std::pow(a.v, p);
  return chain(y, a.v != 0.0 ? p * y / a.v : (p > 1.0 ? 0.0 : p == 1.0 ? 1.0 : INFINITY), a);
}
inline double value(const Dual2& x) { return x.v; }

// Scalar with N forward-mode derivatives.
template <int N>
struct Dual {
  double v = 0.0;
  std::array<double, N> d{};
  Dual() = default;
  Dual(double x) : v(x) {}  // NOLINT: implicit from a constant on purpose
  // The independent variable number i (0 ≤ i < N) at x.
  static Dual var(double x, int i) {
    Dual r(x);
    r.d[static_cast<size_t>(i)] = 1.0;
    return r;
  }
};
// f(a) for f(a.v) = fv, f'(a.v) = dv.
template <int N>
Dual<N> chain(double fv, double dv, const Dual<N>& a) {
  Dual<N> r(fv);
  for (int i = 0; i < N; ++i) r.d[i] = dv * a.d[i];
  return r;
}
template <int N>
Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v + b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  return r;
}
template <int N>
Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v - b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  return r;
}
template <int N>
Dual<N> operator-(const Dual<N>& a) {
  return chain(-a.v, -1.0, a);
}
template <int N>
Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v * b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  return r;
}
template <int N>
Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  const double inv = 1.0 / b.v;
  Dual<N> r(a.v / b.v);
  for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) * inv;
  return r;
}
template <int N> Dual<N> operator+(const Dual<N>& a, double b) { return chain(a.v + b, 1.0, a); }
template <int N> Dual<N> operator+(double b, const Dual<N>& a) { return chain(b + a.v, 1.0, a); }
template <int N> Dual<N> operator-(const Dual<N>& a, double b) { return chain(a.v - b, 1.0, a); }
template <int N> Dual<N> operator-(double b, const Dual<N>& a) { return chain(b - a.v, -1.0, a); }
template <int N> Dual<N> operator*(const Dual<N>& a, double b) { return chain(a.v * b, b, a); }
template <int N> Dual<N> operator*(double b, const Dual<N>& a) { return chain(b * a.v, b, a); }
template <int N> Dual<N> operator/(const Dual<N>& a, double b) {
  Dual<N> r(a.v / b);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] / b;
  return r;
}
template <int N> Dual<N> operator/(double b, const Dual<N>& a) { return chain(b / a.v, -b / (a.v * a.v), a); }
template <int N> Dual<N> sin(const Dual<N>& a) { return chain(std::sin(a.v), std::cos(a.v), a); }
template <int N> Dual<N> cos(const Dual<N>& a) { return chain(std::cos(a.v), -std::sin(a.v), a); }
template <int N> Dual<N> exp(const Dual<N>& a) {
  const double e = std::exp(a.v);
  return chain(e, e, a);
}
template <int N> Dual<N> tanh(const Dual<N>& a) {
  const double t = std::tanh(a.v);
  return chain(t, 1.0 - t * t, a);
}
template <int N> Dual<N> abs(const Dual<N>& a) { return a.v < 0 ? -a : a; }
// a^p for a ≥ 0 (at a = 0 the derivative is taken as its limit: 0 for p > 1).
template <int N> Dual<N> pow(const Dual<N>& a, double p) {
  const double y = std::pow(a.v, p);
  return chain(y, a.v != 0.0 ? p * y / a.v : (p > 1.0 ? 0.0 : p == 1.0 ? 1.0 : INFINITY), a);
}
template <int N> double value(const Dual<N>& a) { return a.v; }

}  // namespace foresight::plant
