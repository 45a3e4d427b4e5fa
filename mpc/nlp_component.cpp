#include "nlp_component.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "foresight_bounds.h"  // the Reference horizon's bound, read from the IDL

namespace foresight::mpc {

namespace {
// Points a bounded DDS sequence at `buf` (no DDS allocation).
void set_seq(dds_sequence_double* s, std::vector<double>* buf) {
  s->_buffer = buf->data();
  s->_length = static_cast<uint32_t>(buf->size());
  s->_maximum = static_cast<uint32_t>(buf->size());
  s->_release = false;
}
}  // namespace

NlpComponent::NlpComponent(std::string name, const config::ControllerConfig& cfg, const NlpModel& model)
    : Component(std::move(name), cfg.runtime().robot_id()),
      model_(model),
      solver_(model_),
      period_ns_(static_cast<int64_t>(std::llround(cfg.nlp().solve_period_s() * 1e9))),
      ref_(kReferenceHorizonMax),
      tau1_(static_cast<size_t>(model.steps)),
      tau2_(tau1_.size()),
      tip_x_(tau1_.size()),
      tip_y_(tau1_.size()),
      force_(tau1_.size()),
      js_(Join::kStep, true, 8),
      ref_in_(Join::kLatest),
      filt_(Join::kLatest) {
  // Newest values only, best effort: the loop's reliable writers never wait for this component.
  for (InputBase* in : std::initializer_list<InputBase*>{&js_, &ref_in_, &filt_}) in->set_best_effort(true);
  declare(js_);
  declare(ref_in_);
  declare(filt_);
  declare(sol_w_);
  sol_.step_s = model_.step_s;
}

bool NlpComponent::step(const StepInfo& s) {
  const foresight_msg_JointState& js = *js_.get();
  const foresight_msg_Reference* r = ref_in_.get();
  if (!r || r->horizon._length == 0 || js.stamp_ns < next_ns_) return false;
  const int m = static_cast<int>(std::min(r->horizon._length, kReferenceHorizonMax));
  for (int i = 0; i < m; ++i) {
    const auto& h = r->horizon._buffer[i];
    ref_[static_cast<size_t>(i)] = {{h.pos_m[0], h.pos_m[1]}, {h.vel_m_s[0], h.vel_m_s[1]}, h.force_n};
  }
  ControllerInput in;
  in.t_s = static_cast<double>(js.stamp_ns) * 1e-9;
  in.q_rad = {js.q_rad[0], js.q_rad[1]};
  in.qd_rad_s = {js.qd_rad_s[0], js.qd_rad_s[1]};
  if (const auto* f = filt_.get()) {  // carried for completeness; the NLP's force is its own prediction
    in.force_n = {f->force_n[0], f->force_n[1]};
    in.force_valid = true;
    in.in_contact = f->in_contact;
  }
  in.ref = ref_.data();
  in.ref_count = m;
  in.ref_period_s = r->sample_period_s;
  // The reference may be a step or two older than the state: read it that much further ahead.
  const double ref_offset_s = std::max(0.0, static_cast<double>(js.stamp_ns - r->stamp_ns) * 1e-9);
  const NlpProblem prob = nlp_problem(model_, in, ref_offset_s);
  const int shift =
      solves_ > 0 ? static_cast<int>(std::lround(static_cast<double>(js.stamp_ns - prev_ns_) * 1e-9 / model_.step_s)) : 0;
  const int64_t t0 = s.now_ns ? s.now_ns() : 0;
  const NlpResult res = solver_.solve(prob, shift);
  const int64_t t1 = s.now_ns ? s.now_ns() : 0;
  for (size_t k = 0; k < tau1_.size(); ++k) {
    tau1_[k] = res.tau_nm[k][0];
    tau2_[k] = res.tau_nm[k][1];
    tip_x_[k] = res.predicted.tip_m[k][0];
    tip_y_[k] = res.predicted.tip_m[k][1];
    force_[k] = res.predicted.force_n[k];
  }
  set_seq(&sol_.tau1_nm, &tau1_);
  set_seq(&sol_.tau2_nm, &tau2_);
  set_seq(&sol_.tip_x_m, &tip_x_);
  set_seq(&sol_.tip_y_m, &tip_y_);
  set_seq(&sol_.force_n, &force_);
  sol_.seq = solves_;
  sol_.stamp_ns = js.stamp_ns;
  sol_.state_seq = js.seq;
  sol_.cost = res.cost;
  sol_.iterations = res.iterations;
  sol_.status = static_cast<uint8_t>(res.status);
  sol_.ipopt_code = res.ipopt_code;
  sol_.solve_us = static_cast<double>(t1 - t0) * 1e-3;
  sol_w_.write(sol_);
  if (res.status == NlpStatus::kFailure) {
    ++counters().rejected;
    std::fprintf(stderr, "%s: solve %llu at t = %.3f s failed: %s\n", name().c_str(),
                 static_cast<unsigned long long>(solves_), in.t_s, res.ipopt_status.c_str());
  }
  ++solves_;
  prev_ns_ = js.stamp_ns;
  next_ns_ = js.stamp_ns + period_ns_;
  return true;
}

}  // namespace foresight::mpc
