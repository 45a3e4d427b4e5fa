// The measures of a run (docs/design.md §6), computed by one pure function of the run's time series, so
// that a live run and a replayed recording are judged the same way.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace foresight {

// Time series of one run, one entry per control step (from plant truth where the sim gives it).
struct RunSeries {
  std::vector<double> t_s;
  std::vector<double> x_m, y_m;          // tip position
  std::vector<double> fn_n;              // normal contact force on the wall (+ into the wall)
  std::vector<double> xd_m, yd_m;        // reference position
  std::vector<double> vyd_m_s;           // reference tangential velocity
  std::vector<double> fd_n;              // reference normal force
  std::vector<double> step_us;           // controller compute time per step, µs (may be empty)
  // The command of each step per joint, N·m (NaN where none was seen; both empty: not recorded).
  std::vector<double> tau1_nm, tau2_nm;
  // The joints' torque limits the commands are judged against, N·m (≤ 0: unknown, no count).
  double torque_limit_nm[2] = {0.0, 0.0};
  uint64_t deadline_misses = 0;
  uint64_t lost_samples = 0;
  // Where position and force come from: the plant's truth, or (no truth: the hardware gateway) the
  // measured joint state through the kinematics and the filtered (else raw) force.
  bool from_truth = true;
  // Appends one step; every series grows together.
  void push(double t, double x, double y, double fn, double xd, double yd, double vyd, double fd);
  // Appends one step's command (after push); a step without one gets NaN.
  void push_command(double tau1_nm_, double tau2_nm_);
  size_t size() const { return t_s.size(); }
};

// The keys of measures.json (NaN where a run does not define one, e.g. no contact). A default
// Measures is one never computed (a run refused or failed before its first step): every measure
// NaN or -1, written as null, never as a perfect 0.
struct Measures {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  bool computed = false;  // compute_measures made it from a series of at least one step
  double free_rms_mm = kNone, impact_peak_n = kNone, impact_slip_mm = kNone;
  int bounces = -1;       // -1: not computed
  double hold_force_rms_n = kNone, slide_force_rms_n = kNone, slide_track_rms_mm = kNone;
  double step_us_p50 = kNone, step_us_p99 = kNone;
  uint64_t deadline_misses = 0, lost_samples = 0;  // written as null unless computed
  bool from_truth = true;  // the series' source (measures.json "source": "truth" or "measured")
  // Off the nominal case (issue 13): largest f_n − f_d over the 0.3 s after the force reference
  // reaches its level, % of that level (0 if the force stays below); largest |f_n − f_d| over the
  // first 0.2 s of the slide, N; largest f_n before the retreat, N; time without contact while a
  // force is requested, from when the reference reaches its level, s.
  double step_overshoot_pct = kNone, slide_start_err_n = kNone, max_force_n = kNone, contact_lost_s = kNone;
  // The retreat (docs/design.md §6): tip RMS error against the reference from the end of the force
  // request to the end of the run, mm; from the request's end until the tip is 1 mm off the wall
  // (its x 1 mm short of where it was when the request ended), s (NaN: never); steps with a joint
  // command at its torque limit outside the 10 ms after first touch; largest change of one joint's
  // command between consecutive steps, N·m (NaN where no commands were recorded).
  double retreat_rms_mm = kNone, retreat_lag_s = kNone;
  int64_t torque_limit_steps = -1;  // -1: no commands or no limits recorded
  double max_torque_step_nm = kNone;
  // Phase boundaries found from the reference and the force (s; NaN if absent), for reports.
  double t_contact_s = kNone, t_force_s = kNone, t_slide_s = kNone, t_retreat_s = kNone;
  double t_level_s = kNone;  // the force reference first at its hold level (NaN if none is requested)
};

// Computes the measures of docs/design.md §6 from a run's series; an empty series gives a Measures
// not computed (every measure null).
Measures compute_measures(const RunSeries& s);

// measures.json text: the keys of the foundation issue, NaN written as null.
std::string measures_json(const Measures& m);

// The steps a series lacks at its end: a plant that ran steps 0..last_step gives one row each, and a
// series whose last row (at t_s / period_s) is short of last_step lost the rest (a monitor that
// stopped early); every step when the series is empty. Gaps inside are the sequence counters'.
uint64_t tail_lost(const RunSeries& s, uint64_t last_step, double period_s);

// Percentile p in [0, 100] of values (nearest rank); NaN when empty.
double percentile(std::vector<double> values, double p);

}  // namespace foresight
