#include "controller_component.h"

#include <stdexcept>
#include <string>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "foresight_bounds.h"  // the Reference horizon's bound, read from the IDL
#include "mpc/empi.h"

namespace foresight::mpc {

ControllerComponent::ControllerComponent(std::string name, const config::ControllerConfig& cfg)
    : Component(std::move(name), cfg.runtime().robot_id()),
      cfg_((check_inputs(cfg, cfg.use_filtered_force()), cfg)),  // empi refuses the raw, biased force
      ctrl_(make_controller(cfg)),
      filtered_(cfg.use_filtered_force()),
      ref_(kReferenceHorizonMax),
      ref_in_(Join::kStep, true, 64),
      est_(Join::kLatest) {
  declare(js_);
  declare(ref_in_);
  if (filtered_) declare(filt_); else declare(raw_);
  if (cfg.model().use_live_estimate()) declare(est_);
  declare(cmd_w_);
  declare(st_w_);
  std::strncpy(st_.controller, cfg.kind().c_str(), sizeof st_.controller - 1);
}

bool ControllerComponent::step(const StepInfo& s) {
  const foresight_msg_JointState& js = *js_.get();
  if (const auto* r = ref_in_.get()) {
    // Kept: in real time a step's reference may come after its state, and the latest is used.
    ref_n_ = static_cast<int>(std::min(r->horizon._length, kReferenceHorizonMax));
    for (int i = 0; i < ref_n_; ++i) {
      const auto& h = r->horizon._buffer[i];
      auto& d = ref_[static_cast<size_t>(i)];
      d.pos_m = {h.pos_m[0], h.pos_m[1]};
      d.vel_m_s = {h.vel_m_s[0], h.vel_m_s[1]};
      d.force_n = h.force_n;
    }
    ref_period_s_ = r->sample_period_s;
  }
  if (ref_n_ == 0) return false;  // no reference yet: nothing sensible to command
  if (est_.get() && est_.updated()) ctrl_->set_parameters(est_.get()->theta);

  ControllerInput in;
  in.t_s = static_cast<double>(js.stamp_ns) * 1e-9;
  in.q_rad = {js.q_rad[0], js.q_rad[1]};
  in.qd_rad_s = {js.qd_rad_s[0], js.qd_rad_s[1]};
  if (filtered_) {
    if (const auto* f = filt_.get(); f && f->seq == s.seq) {
      in.force_n = {f->force_n[0], f->force_n[1]};
      in.force_valid = true;
      in.in_contact = f->in_contact;
      in.contact_event = f->contact_event;
      in.onset_tip_m = {f->onset_tip_m[0], f->onset_tip_m[1]};
    }
  } else if (const auto* w = raw_.get(); w && w->seq == s.seq) {
    in.force_n = {w->force_n[0], w->force_n[1]};
    in.force_valid = true;
  }
  in.ref = ref_.data();
  in.ref_count = ref_n_;
  in.ref_period_s = ref_period_s_;
  // Compute time is measured for the run's measures only; it never feeds the command.
  const int64_t t0 = s.now_ns ? s.now_ns() : 0;
  ctrl_->step(in, &out_);
  const int64_t t1 = s.now_ns ? s.now_ns() : 0;
  if (!std::isfinite(out_.tau_nm[0]) || !std::isfinite(out_.tau_nm[1])) {
    ++counters().rejected;
    // A law that keeps failing is not controlling the arm: after kMaxNonFiniteInARow steps of zero
    // torque the component fails (the run then fails naming it) instead of sending zero forever.
    if (++nonfinite_in_a_row_ >= kMaxNonFiniteInARow)
      throw std::runtime_error(name() + ": controller " + cfg_.kind() + " produced a non-finite torque " +
                               std::to_string(nonfinite_in_a_row_) + " steps in a row (step " + std::to_string(s.seq) +
                               "): its model or gains are not usable");
    std::fprintf(stderr, "%s: controller %s produced a non-finite torque at step %llu; sending zero\n",
                 name().c_str(), cfg_.kind().c_str(), static_cast<unsigned long long>(s.seq));
    out_.tau_nm.setZero();
  } else {
    nonfinite_in_a_row_ = 0;
  }
  cmd_.seq = st_.seq = s.seq;
  cmd_.stamp_ns = st_.stamp_ns = js.stamp_ns;
  cmd_.tau_nm[0] = st_.tau_nm[0] = out_.tau_nm[0];
  cmd_.tau_nm[1] = st_.tau_nm[1] = out_.tau_nm[1];
  st_.cost = out_.cost;
  st_.iterations = out_.iterations;
  st_.compute_s = static_cast<double>(t1 - t0) * 1e-9;
  st_.lambda = out_.lambda;
  st_.wall_x_m = out_.wall_x_m;
  st_.stiffness_n_m = out_.stiffness_n_m;
  st_.rollouts = out_.rollouts;
  cmd_w_.write(cmd_);
  st_w_.write(st_);
  counters().clamped = out_.clamped;
  return true;
}

}  // namespace foresight::mpc
