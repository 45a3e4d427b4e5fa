#include "trajectory.h"

#include <algorithm>
#include <cmath>

namespace foresight::planner {

namespace {

// One piece of a re-timed path: from path coordinate s0 to s1 (m), speed v0 to v1 (m/s).
struct Piece {
  double s0, s1, v0, v1;
};

// The pieces of a straight path of length len (m) at speed v (m/s) whose path coordinates
// [lo, hi] lie in the band, where the path speed is bounded to vb (m/s); slowing and speeding at
// accel (m/s²). At most five pieces: cruise, slow, band, speed up, cruise.
int guarded_pieces(double len, double v, double lo, double hi, double vb, double accel, Piece* out) {
  int n = 0;
  auto add = [&](double s0, double s1, double v0, double v1) {
    if (s1 > s0 + 1e-12) out[n++] = {s0, s1, v0, v1};
  };
  lo = std::clamp(lo, 0.0, len);
  hi = std::clamp(hi, lo, len);
  // Slow down so as to be at vb on entering the band (from less than v if the band starts early).
  const double v_in = std::min(v, std::sqrt(vb * vb + 2.0 * accel * lo));
  const double s_dec = lo - (v_in * v_in - vb * vb) / (2.0 * accel);
  add(0.0, s_dec, v_in, v_in);
  add(s_dec, lo, v_in, vb);
  add(lo, hi, vb, vb);
  // Speed back up after it, as far as the path goes.
  const double s_acc = std::min(len, hi + (v * v - vb * vb) / (2.0 * accel));
  const double v_out = std::sqrt(vb * vb + 2.0 * accel * (s_acc - hi));
  add(hi, s_acc, vb, v_out);
  add(s_acc, len, v_out, v_out);
  return n;
}

}  // namespace

Trajectory::Trajectory(const config::Scenario& s, const ApproachGuard& guard) {
  Vec2 p(s.start_m(0), s.start_m(1));
  double t = 0.0, shift = 0.0;  // shift: the delay the guard has added so far
  for (const auto& g : s.segment()) {
    Seg seg;
    seg.t0_s = t;
    seg.t1_s = g.t_end_s() + shift;
    seg.from_m = p;
    seg.to_m = g.to_m_size() == 2 ? Vec2(g.to_m(0), g.to_m(1)) : p;
    seg.force_n = g.force_n();
    seg.force_step_s = g.force_step_s() > 0 ? g.force_step_s() + shift : 0.0;
    seg.contact = g.contact_expected();
    const Vec2 d = seg.to_m - seg.from_m;
    const double len = d.norm(), dur = seg.t1_s - seg.t0_s;
    seg.v0_m_s = seg.v1_m_s = dur > 0 ? len / dur : 0.0;
    p = seg.to_m;
    t = seg.t1_s;
    const double nx = len > 0 ? d[0] / len : 0.0;  // the path's share of normal motion
    const bool crosses = guard.active() && nx > 0 && seg.from_m[0] < guard.band_hi_m && seg.to_m[0] > guard.band_lo_m;
    const double vb = crosses ? guard.speed_m_s / nx : 0.0;  // the bound as a path speed
    if (!crosses || !(seg.v0_m_s > vb) || !(guard.decel_m_s2 > 0)) {
      seg_.push_back(seg);
      continue;
    }
    Piece pieces[5];
    const int n = guarded_pieces(len, seg.v0_m_s, (guard.band_lo_m - seg.from_m[0]) / nx,
                                 (guard.band_hi_m - seg.from_m[0]) / nx, vb, guard.decel_m_s2, pieces);
    const Vec2 dir = d / len;
    double tp = seg.t0_s;
    for (int i = 0; i < n; ++i) {
      const Piece& q = pieces[i];
      Seg part = seg;
      part.t0_s = tp;
      part.t1_s = tp + 2.0 * (q.s1 - q.s0) / (q.v0 + q.v1);
      part.from_m = seg.from_m + q.s0 * dir;
      part.to_m = seg.from_m + q.s1 * dir;
      part.v0_m_s = q.v0;
      part.v1_m_s = q.v1;
      seg_.push_back(part);
      tp = part.t1_s;
    }
    seg_.back().to_m = seg.to_m;  // exactly where the scenario said
    const double added = tp - seg.t1_s;
    shift += added;
    delay_s_ += added;
    t = tp;
    for (auto it = seg_.end() - n; it != seg_.end(); ++it)
      if (it->force_step_s > 0) it->force_step_s += added;
  }
}

const Trajectory::Seg* Trajectory::find(double t_s) const {
  for (const auto& s : seg_)
    if (t_s < s.t1_s) return &s;
  return seg_.empty() ? nullptr : &seg_.back();
}

RefSample Trajectory::at(double t_s) const {
  RefSample r;
  const Seg* s = find(t_s);
  if (!s) return r;
  const double len = s->t1_s - s->t0_s;
  if (t_s >= s->t1_s) {  // past the end: hold
    r.pos_m = s->to_m;
  } else if (s->v0_m_s == s->v1_m_s) {
    const double a = len > 0 ? (t_s - s->t0_s) / len : 1.0;
    r.pos_m = s->from_m + (a < 0 ? 0.0 : a) * (s->to_m - s->from_m);
    r.vel_m_s = len > 0 && t_s >= s->t0_s ? Vec2((s->to_m - s->from_m) / len) : Vec2(Vec2::Zero());
  } else {  // constant acceleration along the path (a guarded approach)
    const double tau = std::max(0.0, t_s - s->t0_s);
    const double acc = (s->v1_m_s - s->v0_m_s) / len;
    const Vec2 d = s->to_m - s->from_m;
    const Vec2 dir = d / d.norm();
    r.pos_m = s->from_m + (s->v0_m_s * tau + 0.5 * acc * tau * tau) * dir;
    r.vel_m_s = (s->v0_m_s + acc * tau) * dir;
  }
  r.force_n = (s->force_step_s > 0 && t_s < s->force_step_s) ? 0.0 : s->force_n;
  if (t_s >= s->t1_s && s == &seg_.back()) r.force_n = s->force_n;
  return r;
}

bool Trajectory::contact_expected(double t_s) const {
  const Seg* s = find(t_s);
  return s && s->contact;
}

double planned_duration_s(const config::PlannerConfig& p, const config::Scenario& s) {
  return Trajectory(s, approach_guard(p, s)).duration_s();
}

void Trajectory::sample(double t0_s, double dt_s, int n, RefSample* out) const {
  for (int i = 0; i < n; ++i) out[i] = at(t0_s + i * dt_s);
}

}  // namespace foresight::planner
