// Bound-constrained two-variable BFGS minimizer (Algorithm 5.2: numerical gradient, identity
// initial inverse Hessian, approximate line search with quadratic interpolation, BFGS update),
// bounds by projection. Header-only; no allocation.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace foresight::mpc {

// Result of a BFGS minimization.
struct BfgsResult {
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  double f = 0.0;
  uint32_t iterations = 0, evaluations = 0;
};

// Minimizes f(Vector2d) over the box [lo, hi] from x0, at most max_iter iterations; stops when the
// step or the decrease falls below tol (relative).
template <typename F>
BfgsResult bfgs_minimize(F&& f, Eigen::Vector2d x0, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                         uint32_t max_iter, double tol) {
  using V = Eigen::Vector2d;
  using M = Eigen::Matrix2d;
  BfgsResult r;
  auto project = [&](const V& u) { return V(u.cwiseMax(lo).cwiseMin(hi)); };
  auto eval = [&](const V& u) {
    ++r.evaluations;
    return f(u);
  };
  auto grad = [&](const V& u) {  // central differences (steps 4 and 11)
    V g;
    for (int i = 0; i < 2; ++i) {
      const double h = 1e-5 * std::max(1.0, std::abs(u[i]));
      V a = u, b = u;
      a[i] += h;
      b[i] -= h;
      g[i] = (eval(a) - eval(b)) / (2 * h);
    }
    return g;
  };
  V u = project(x0);
  double fu = eval(u);
  V g = grad(u);
  // Step 5: identity, scaled so that the first step has the size of the gradient's inverse norm.
  const double gn0 = g.norm();
  const double scale = gn0 > 0 ? 1.0 / gn0 : 1.0;
  M h = M::Identity() * scale;
  for (; r.iterations < max_iter; ++r.iterations) {
    V s = -h * g;  // steps 6 and 13
    if (s.dot(g) >= 0) {
      h = M::Identity() * scale;
      s = -h * g;
    }
    // Step 8: approximate line minimization, backtracking with a quadratic interpolation.
    double a = 1.0;
    V un = project(u + a * s);
    double fn = eval(un);
    const double d = g.dot(un - u);
    for (int bt = 0; bt < 8 && fn > fu + 1e-4 * d * a; ++bt) {
      const double am = -d * a * a / (2.0 * (fn - fu - d * a));
      a = std::clamp(am, 0.1 * a, 0.5 * a);
      un = project(u + a * s);
      fn = eval(un);
    }
    if (!(fn < fu)) break;
    const V gnew = grad(un);
    const V delta = un - u, gamma = gnew - g;
    const double dg = delta.dot(gamma);
    if (dg > 1e-300) {  // step 12, the standard inverse update (eq 5.43 as printed is garbled)
      const V hg = h * gamma;
      h += (1.0 + gamma.dot(hg) / dg) * (delta * delta.transpose()) / dg - (delta * hg.transpose() + hg * delta.transpose()) / dg;
    }
    const bool done = delta.norm() <= tol * (1.0 + u.norm()) || (fu - fn) <= tol * (1.0 + std::abs(fu));
    u = un;
    fu = fn;
    g = gnew;
    if (done) break;
  }
  r.x = u;
  r.f = fu;
  return r;
}

}  // namespace foresight::mpc
