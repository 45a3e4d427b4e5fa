#include "measures.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

namespace foresight {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// RMS of f(i) over steps with t in [t0, t1); NaN if the window is empty.
template <typename F>
double rms(const RunSeries& s, double t0, double t1, F f) {
  double acc = 0;
  size_t n = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.t_s[i] >= t0 && s.t_s[i] < t1) {
      const double e = f(i);
      acc += e * e;
      ++n;
    }
  }
  return n ? std::sqrt(acc / static_cast<double>(n)) : kNaN;
}
// The retreat's measures (docs/design.md §6) into m: from tret, the end of the force request.
void retreat_measures(const RunSeries& s, double tc, double tret, Measures* m) {
  const size_t n = s.size();
  m->retreat_rms_mm = kNaN;
  m->retreat_lag_s = kNaN;
  m->torque_limit_steps = -1;
  m->max_torque_step_nm = kNaN;
  size_t i_r = n;
  for (size_t i = 0; i < n; ++i)
    if (s.t_s[i] >= tret) { i_r = i; break; }
  if (i_r < n && !std::isnan(tc)) {
    m->retreat_rms_mm = 1e3 * rms(s, tret, s.t_s.back() + 1e-9, [&](size_t i) {
      return std::hypot(s.x_m[i] - s.xd_m[i], s.y_m[i] - s.yd_m[i]);
    });
    // The wall's surface is where the tip was when the force last went to zero (the ball leaving
    // it); 1 mm off means 1 mm back from there along the normal (−x).
    size_t i_sep = i_r;
    while (i_sep < n && s.fn_n[i_sep] > 0) ++i_sep;
    if (i_sep < n) {
      const double surface_x = s.x_m[i_sep];
      for (size_t i = i_sep; i < n; ++i) {
        if (s.x_m[i] <= surface_x - 1e-3 && s.fn_n[i] <= 0) {
          m->retreat_lag_s = s.t_s[i] - tret;
          break;
        }
      }
    }
  }
  if (s.tau1_nm.empty() || s.tau2_nm.empty()) return;
  const size_t nc = std::min({n, s.tau1_nm.size(), s.tau2_nm.size()});
  const std::vector<double>* tau[2] = {&s.tau1_nm, &s.tau2_nm};
  double step = 0.0;
  for (int j = 0; j < 2; ++j)
    for (size_t i = 1; i < nc; ++i) {
      const double d = std::abs((*tau[j])[i] - (*tau[j])[i - 1]);
      if (std::isfinite(d)) step = std::max(step, d);
    }
  m->max_torque_step_nm = step;
  if (!(s.torque_limit_nm[0] > 0) || !(s.torque_limit_nm[1] > 0)) return;
  int64_t at_limit = 0;
  for (size_t i = 0; i < nc; ++i) {
    // The impact's first 10 ms may ask for all the arm has: not counted.
    if (!std::isnan(tc) && s.t_s[i] >= tc && s.t_s[i] < tc + 0.010) continue;
    for (int j = 0; j < 2; ++j)
      if (std::abs((*tau[j])[i]) >= s.torque_limit_nm[j] * (1.0 - 1e-9)) {
        ++at_limit;
        break;
      }
  }
  m->torque_limit_steps = at_limit;
}
}  // namespace

void RunSeries::push(double t, double x, double y, double fn, double xd, double yd, double vyd, double fd) {
  t_s.push_back(t);
  x_m.push_back(x);
  y_m.push_back(y);
  fn_n.push_back(fn);
  xd_m.push_back(xd);
  yd_m.push_back(yd);
  vyd_m_s.push_back(vyd);
  fd_n.push_back(fd);
}

void RunSeries::push_command(double tau1, double tau2) {
  tau1_nm.resize(t_s.size() - 1, kNaN);  // steps pushed without a command
  tau2_nm.resize(t_s.size() - 1, kNaN);
  tau1_nm.push_back(tau1);
  tau2_nm.push_back(tau2);
}

uint64_t tail_lost(const RunSeries& s, uint64_t last_step, double period_s) {
  if (s.size() == 0) return last_step + 1;
  const double k = std::round(s.t_s.back() / period_s);
  if (!(k >= 0)) return last_step + 1;
  const auto last_seen = static_cast<uint64_t>(k);
  return last_seen >= last_step ? 0 : last_step - last_seen;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(p / 100.0 * static_cast<double>(v.size()));
  const size_t idx = rank < 1 ? 0 : std::min(v.size() - 1, static_cast<size_t>(rank) - 1);
  return v[idx];
}

Measures compute_measures(const RunSeries& s) {
  Measures m{};
  m.from_truth = s.from_truth;
  const size_t n = s.size();
  if (n == 0) return m;  // nothing to measure: every measure null
  m.computed = true;
  const double t_end = n ? s.t_s.back() + 1e-9 : 0.0;
  // Phase boundaries, from the data: first contact, first force request, slide, retreat.
  double tc = kNaN, tf = kNaN, tslide = kNaN, tret = kNaN;
  for (size_t i = 0; i < n; ++i)
    if (s.fn_n[i] > 0) { tc = s.t_s[i]; break; }
  size_t i_f = n;
  for (size_t i = 0; i < n; ++i)
    if (s.fd_n[i] > 0) { tf = s.t_s[i]; i_f = i; break; }
  size_t i_s = n;
  for (size_t i = i_f; i < n; ++i)
    if (s.fd_n[i] > 0 && std::abs(s.vyd_m_s[i]) > 1e-12) { tslide = s.t_s[i]; i_s = i; break; }
  for (size_t i = (i_s < n ? i_s : i_f); i < n; ++i)
    if (s.fd_n[i] <= 0) { tret = s.t_s[i]; break; }
  if (std::isnan(tret)) tret = t_end;
  m.t_contact_s = tc;
  m.t_force_s = tf;
  m.t_slide_s = tslide;
  m.t_retreat_s = tret;

  const double free_end = std::isnan(tc) ? t_end : tc;
  m.free_rms_mm = 1e3 * rms(s, 0.2, free_end, [&](size_t i) {
    return std::hypot(s.x_m[i] - s.xd_m[i], s.y_m[i] - s.yd_m[i]);
  });

  m.impact_peak_n = kNaN;
  m.impact_slip_mm = kNaN;
  if (!std::isnan(tc)) {
    const double w_end = std::min(std::isnan(tf) ? tc + 0.2 : std::max(tf, tc), tc + 0.2);
    double peak = 0, slip = 0;
    for (size_t i = 0; i < n; ++i) {
      if (s.t_s[i] < tc || s.t_s[i] > w_end) continue;
      peak = std::max(peak, s.fn_n[i]);
      slip = std::max(slip, std::abs(s.y_m[i] - s.yd_m[i]));
    }
    m.impact_peak_n = peak;
    m.impact_slip_mm = 1e3 * slip;
  }

  // A bounce is a separation (force back to zero) after the force exceeded 1 N, before the retreat.
  m.bounces = 0;
  bool armed = false;
  for (size_t i = 0; i < n && s.t_s[i] < tret; ++i) {
    if (s.fn_n[i] > 1.0) armed = true;
    if (armed && s.fn_n[i] <= 0) {
      ++m.bounces;
      armed = false;
    }
  }

  m.hold_force_rms_n = kNaN;
  m.step_overshoot_pct = kNaN;
  m.contact_lost_s = kNaN;
  m.t_level_s = kNaN;
  if (!std::isnan(tf)) {
    // The hold level is the force reference at the start of the hold (of the slide if there is no
    // hold), reached where the force reference first attains it after the step.
    double level = s.fd_n[i_f];
    for (size_t i = i_f; i < n && s.t_s[i] < (std::isnan(tslide) ? tret : tslide); ++i) level = s.fd_n[i];
    double t_level = tf;
    size_t i_l = i_f;
    for (size_t i = i_f; i < n; ++i)
      if (s.fd_n[i] >= level - 1e-9) { t_level = s.t_s[i]; i_l = i; break; }
    m.t_level_s = t_level;
    const double hold_end = std::isnan(tslide) ? tret : tslide;
    m.hold_force_rms_n = rms(s, t_level + 0.3, hold_end, [&](size_t i) { return s.fn_n[i] - s.fd_n[i]; });
    double over = 0.0, lost = 0.0;
    for (size_t i = i_l; i < n && s.t_s[i] < tret; ++i) {
      if (s.t_s[i] <= t_level + 0.3) over = std::max(over, s.fn_n[i] - s.fd_n[i]);
      if (s.fd_n[i] > 0 && s.fn_n[i] <= 0) lost += (i + 1 < n ? s.t_s[i + 1] : t_end) - s.t_s[i];
    }
    m.step_overshoot_pct = level > 0 ? 100.0 * over / level : kNaN;
    m.contact_lost_s = lost;
  }
  m.max_force_n = 0.0;
  for (size_t i = 0; i < n && s.t_s[i] < tret; ++i) m.max_force_n = std::max(m.max_force_n, s.fn_n[i]);
  m.slide_force_rms_n = kNaN;
  m.slide_track_rms_mm = kNaN;
  m.slide_start_err_n = kNaN;
  if (!std::isnan(tslide)) {
    double e = 0.0;
    for (size_t i = i_s; i < n && s.t_s[i] < std::min(tslide + 0.2, tret); ++i)
      e = std::max(e, std::abs(s.fn_n[i] - s.fd_n[i]));
    m.slide_start_err_n = e;
    m.slide_force_rms_n = rms(s, tslide + 0.2, tret - 0.05, [&](size_t i) { return s.fn_n[i] - s.fd_n[i]; });
    m.slide_track_rms_mm = 1e3 * rms(s, tslide + 0.2, tret - 0.05, [&](size_t i) { return s.y_m[i] - s.yd_m[i]; });
  }
  retreat_measures(s, tc, tret, &m);
  m.step_us_p50 = percentile(s.step_us, 50);
  m.step_us_p99 = percentile(s.step_us, 99);
  m.deadline_misses = s.deadline_misses;
  m.lost_samples = s.lost_samples;
  return m;
}

std::string measures_json(const Measures& m) {
  auto num = [](double v) -> nlohmann::json { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::ordered_json j;
  j["free_rms_mm"] = num(m.free_rms_mm);
  j["impact_peak_n"] = num(m.impact_peak_n);
  j["impact_slip_mm"] = num(m.impact_slip_mm);
  auto count = [&](auto v) -> nlohmann::json { return m.computed && v >= 0 ? nlohmann::json(v) : nlohmann::json(nullptr); };
  j["bounces"] = count(m.bounces);
  j["hold_force_rms_n"] = num(m.hold_force_rms_n);
  j["slide_force_rms_n"] = num(m.slide_force_rms_n);
  j["slide_track_rms_mm"] = num(m.slide_track_rms_mm);
  j["step_us_p50"] = num(m.step_us_p50);
  j["step_us_p99"] = num(m.step_us_p99);
  j["deadline_misses"] = count(m.deadline_misses);
  j["lost_samples"] = count(m.lost_samples);
  j["step_overshoot_pct"] = num(m.step_overshoot_pct);
  j["slide_start_err_n"] = num(m.slide_start_err_n);
  j["max_force_n"] = num(m.max_force_n);
  j["contact_lost_s"] = num(m.contact_lost_s);
  j["retreat_rms_mm"] = num(m.retreat_rms_mm);
  j["retreat_lag_s"] = num(m.retreat_lag_s);
  j["torque_limit_steps"] = count(m.torque_limit_steps);
  j["max_torque_step_nm"] = num(m.max_torque_step_nm);
  j["source"] = m.from_truth ? "truth" : "measured";
  return j.dump(2) + "\n";
}

}  // namespace foresight
