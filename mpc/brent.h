// Bounded scalar minimization (Brent's method: golden section with parabolic interpolation, as in
// Numerical Recipes' `brent` / Forsythe–Malcolm–Moler `fmin`). Header-only; no allocation.
#pragma once

#include <cmath>
#include <cstdint>

namespace foresight::mpc {

// Result of a scalar minimization: argument, value and number of function evaluations.
struct ScalarMin {
  double x = 0.0;
  double f = 0.0;
  uint32_t evaluations = 0;
};

// Minimizes f over [lo, hi] to absolute tolerance xtol (plus a relative term), at most max_eval
// evaluations. f is called as f(double) -> double.
template <typename F>
ScalarMin brent_minimize(F&& f, double lo, double hi, double xtol, uint32_t max_eval) {
  constexpr double kGolden = 0.3819660112501051;  // (3 - √5) / 2
  constexpr double kEps = 1.4901161193847656e-08;  // √(machine ε)
  ScalarMin r;
  if (!(hi > lo)) {
    r.x = lo;
    r.f = f(lo);
    r.evaluations = 1;
    return r;
  }
  double a = lo, b = hi;
  double x = a + kGolden * (b - a), w = x, v = x;
  double fx = f(x);
  uint32_t n = 1;
  double fw = fx, fv = fx;
  double d = 0.0, e = 0.0;
  while (n < max_eval) {
    const double xm = 0.5 * (a + b);
    const double tol1 = kEps * std::abs(x) + xtol / 3.0;
    const double tol2 = 2.0 * tol1;
    if (std::abs(x - xm) <= tol2 - 0.5 * (b - a)) break;
    bool golden = true;
    if (std::abs(e) > tol1) {  // try a parabola through x, w, v
      const double t1 = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * t1;
      q = 2.0 * (q - t1);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      const double etemp = e;
      e = d;
      if (std::abs(p) < std::abs(0.5 * q * etemp) && p > q * (a - x) && p < q * (b - x)) {
        d = p / q;
        const double u = x + d;
        if (u - a < tol2 || b - u < tol2) d = xm >= x ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      e = (x >= xm ? a : b) - x;
      d = kGolden * e;
    }
    const double u = std::abs(d) >= tol1 ? x + d : x + (d > 0 ? tol1 : -tol1);
    const double fu = f(u);
    ++n;
    if (fu <= fx) {
      if (u >= x) a = x; else b = x;
      v = w; fv = fw;
      w = x; fw = fx;
      x = u; fx = fu;
    } else {
      if (u < x) a = u; else b = u;
      if (fu <= fw || w == x) {
        v = w; fv = fw;
        w = u; fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u; fv = fu;
      }
    }
  }
  r.x = x;
  r.f = fx;
  r.evaluations = n;
  return r;
}

}  // namespace foresight::mpc
