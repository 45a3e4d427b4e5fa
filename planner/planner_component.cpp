#include "planner_component.h"

namespace foresight::planner {

PlannerComponent::PlannerComponent(std::string name, const config::PlannerConfig& cfg, const config::Scenario& scenario)
    : Component(std::move(name), cfg.runtime().robot_id()),
      cfg_(cfg),
      traj_(scenario, approach_guard(cfg, scenario)),
      n_(static_cast<int>(cfg.horizon_samples())),
      excite_(cfg.excitation().enabled()),
      // Identification (thesis §6.2.2): a seeded random reference instead of the scenario, one sample
      // per step in step order, so a lockstep run is repeatable.
      exm_(make_excitation_model(excite_ ? cfg.excitation() : default_excitation(),
                                            cfg.runtime().control_period_s())),
      samples_(static_cast<size_t>(n_)),
      wire_(static_cast<size_t>(n_)) {
  planner::reset(exm_, &exd_);
  std::memset(&ref_, 0, sizeof ref_);
  ref_.sample_period_s = cfg.sample_period_s();
  ref_.horizon._maximum = static_cast<uint32_t>(n_);
  ref_.horizon._length = static_cast<uint32_t>(n_);
  ref_.horizon._buffer = wire_.data();
  ref_.horizon._release = false;
  declare(js_);
  declare(ref_w_);
}

bool PlannerComponent::step(const StepInfo& s) {
  const double t_s = static_cast<double>(s.stamp_ns) * 1e-9;
  const double dt = cfg_.sample_period_s();
  if (excite_) {
    // The future of a random reference is unknown: it is extrapolated at constant velocity.
    const ExcitationSample e = excitation_step(exm_, &exd_);
    for (int i = 0; i < n_; ++i) {
      auto& r = samples_[static_cast<size_t>(i)];
      r.pos_m = e.pos_m + e.vel_m_s * (i * dt);
      r.vel_m_s = e.vel_m_s;
      r.force_n = 0.0;
    }
  } else {
    traj_.sample(t_s, dt, n_, samples_.data());
  }
  for (int i = 0; i < n_; ++i) {
    auto& w = wire_[static_cast<size_t>(i)];
    const auto& r = samples_[static_cast<size_t>(i)];
    w.pos_m[0] = r.pos_m[0];
    w.pos_m[1] = r.pos_m[1];
    w.vel_m_s[0] = r.vel_m_s[0];
    w.vel_m_s[1] = r.vel_m_s[1];
    w.force_n = r.force_n;
  }
  ref_.seq = s.seq;
  ref_.stamp_ns = s.stamp_ns;
  ref_.contact_expected = !excite_ && traj_.contact_expected(t_s);
  ref_w_.write(ref_);
  return true;
}

}  // namespace foresight::planner
