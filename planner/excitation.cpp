#include "excitation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace foresight::planner {

config::ExcitationConfig default_excitation() {
  config::ExcitationConfig e;
  e.set_enabled(true);
  e.add_center_m(0.28);
  e.add_center_m(0.05);
  e.add_rms_m(0.04);
  e.add_rms_m(0.04);
  e.add_bandwidth_hz(1.5);
  e.add_bandwidth_hz(1.5);
  e.set_damping(0.7);
  e.add_box_half_m(0.06);
  e.add_box_half_m(0.09);
  e.set_seed(1);
  e.set_ramp_s(1.0);
  return e;
}

ExcitationModel make_excitation_model(const config::ExcitationConfig& c, double period_s) {
  auto need2 = [](int n, const char* f) {
    if (n != 2) throw std::invalid_argument(std::string("excitation: field '") + f + "' needs 2 values");
  };
  need2(c.center_m_size(), "center_m");
  need2(c.rms_m_size(), "rms_m");
  need2(c.bandwidth_hz_size(), "bandwidth_hz");
  need2(c.box_half_m_size(), "box_half_m");
  if (!(c.damping() > 0)) throw std::invalid_argument("excitation: field 'damping' must be > 0");
  ExcitationModel m;
  m.period_s = period_s;
  m.damping = c.damping();
  m.ramp_s = c.ramp_s();
  m.seed = c.seed();
  for (int i = 0; i < 2; ++i) {
    if (!(c.bandwidth_hz(i) > 0) || !(c.rms_m(i) >= 0) || !(c.box_half_m(i) > 0))
      throw std::invalid_argument("excitation: bandwidth_hz, box_half_m must be > 0 and rms_m >= 0");
    m.center_m[i] = c.center_m(i);
    m.box_half_m[i] = c.box_half_m(i);
    m.omega_rad_s[i] = 2.0 * std::numbers::pi * c.bandwidth_hz(i);
    // ω²/(s² + 2ζω s + ω²) driven by white noise of density σu² T has output variance
    // σu² T ω / (4ζ): choose σu for the requested RMS.
    m.noise_sigma[i] = c.rms_m(i) * std::sqrt(4.0 * m.damping / (period_s * m.omega_rad_s[i]));
  }
  return m;
}

void reset(const ExcitationModel& m, ExcitationData* d) {
  d->x.setZero();
  d->v.setZero();
  d->t_s = 0.0;
  d->rng.seed(m.seed);
  d->normal.reset();
}

ExcitationSample excitation_step(const ExcitationModel& m, ExcitationData* d) {
  ExcitationSample s;
  const double ramp = m.ramp_s > 0 ? std::min(1.0, d->t_s / m.ramp_s) : 1.0;
  const double ramp_rate = (m.ramp_s > 0 && d->t_s < m.ramp_s) ? 1.0 / m.ramp_s : 0.0;
  for (int i = 0; i < 2; ++i) {
    // Soft box: centre + h·tanh(dev/h) keeps the tip in the workspace and away from the wall.
    const double h = m.box_half_m[i];
    const double dev = ramp * d->x[i], dev_rate = ramp * d->v[i] + ramp_rate * d->x[i];
    const double th = std::tanh(dev / h);
    s.pos_m[i] = m.center_m[i] + h * th;
    s.vel_m_s[i] = (1.0 - th * th) * dev_rate;
  }
  // Semi-implicit Euler of x'' = ω²(u − x) − 2ζω x' (ωT ≈ 0.01: accurate enough for a random signal).
  for (int i = 0; i < 2; ++i) {
    const double w = m.omega_rad_s[i];
    const double u = m.noise_sigma[i] * d->normal(d->rng);
    d->v[i] += m.period_s * (w * w * (u - d->x[i]) - 2.0 * m.damping * w * d->v[i]);
    d->x[i] += m.period_s * d->v[i];
  }
  d->t_s += m.period_s;
  return s;
}

}  // namespace foresight::planner
