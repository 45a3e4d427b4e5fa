#include "trajectory.h"

namespace foresight::planner {

Trajectory::Trajectory(const config::Scenario& s) {
  Vec2 p(s.start_m(0), s.start_m(1));
  double t = 0.0;
  for (const auto& g : s.segment()) {
    Seg seg;
    seg.t0_s = t;
    seg.t1_s = g.t_end_s();
    seg.from_m = p;
    seg.to_m = g.to_m_size() == 2 ? Vec2(g.to_m(0), g.to_m(1)) : p;
    seg.force_n = g.force_n();
    seg.force_step_s = g.force_step_s();
    seg.contact = g.contact_expected();
    seg_.push_back(seg);
    p = seg.to_m;
    t = seg.t1_s;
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
  } else {
    const double a = len > 0 ? (t_s - s->t0_s) / len : 1.0;
    r.pos_m = s->from_m + (a < 0 ? 0.0 : a) * (s->to_m - s->from_m);
    r.vel_m_s = len > 0 && t_s >= s->t0_s ? Vec2((s->to_m - s->from_m) / len) : Vec2(Vec2::Zero());
  }
  r.force_n = (s->force_step_s > 0 && t_s < s->force_step_s) ? 0.0 : s->force_n;
  if (t_s >= s->t1_s && s == &seg_.back()) r.force_n = s->force_n;
  return r;
}

bool Trajectory::contact_expected(double t_s) const {
  const Seg* s = find(t_s);
  return s && s->contact;
}

void Trajectory::sample(double t0_s, double dt_s, int n, RefSample* out) const {
  for (int i = 0; i < n; ++i) out[i] = at(t0_s + i * dt_s);
}

}  // namespace foresight::planner
