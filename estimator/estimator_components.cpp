#include "estimator_components.h"

#include <cmath>
#include <cstdio>

namespace foresight::estimator {

ForceComponent::ForceComponent(std::string name, const config::ForceEstimatorConfig& cfg)
    : Component(std::move(name), cfg.runtime().robot_id()),
      model_(make_force_model(cfg)),
      data_(make_force_data(model_)),
      arm_(plant::arm_params(cfg.arm())) {
  declare(raw_);
  declare(ref_);
  declare(js_);
  declare(out_w_);
}

bool ForceComponent::step(const StepInfo& s) {
  const foresight_msg_RawWrench& raw = *raw_.get();
  if (const auto* r = ref_.get()) last_expected_ = r->contact_expected;
  if (const auto* j = js_.get()) last_tip_ = plant::forward_kinematics(arm_, Eigen::Vector2d(j->q_rad[0], j->q_rad[1]));
  ForceInput in;
  in.raw_n = {raw.force_n[0], raw.force_n[1]};
  in.fresh = raw.fresh;
  in.contact_expected = last_expected_;
  in.tip_m = last_tip_;
  const ForceOutput o = force_step(model_, &data_, in);
  out_.seq = s.seq;
  out_.stamp_ns = raw.stamp_ns;
  for (int a = 0; a < 2; ++a) {
    out_.force_n[a] = o.force_n[a];
    out_.bias_n[a] = o.bias_n[a];
    out_.onset_tip_m[a] = o.onset_tip_m[a];
  }
  out_.in_contact = o.in_contact;
  out_.contact_event = o.contact_event;
  out_w_.write(out_);
  return true;
}

std::string ForceComponent::summary() const {
  char msg[128];
  std::snprintf(msg, sizeof msg, "bias %.3f %.3f N; %llu onsets, %llu losses", data_.bias_n[0], data_.bias_n[1],
                static_cast<unsigned long long>(data_.onsets), static_cast<unsigned long long>(data_.losses));
  return msg;
}

RlsComponent::RlsComponent(std::string name, const config::RlsConfig& cfg)
    : Component(std::move(name), cfg.runtime().robot_id()),
      model_(make_rls_model(cfg)),
      data_(make_rls_data(model_)),
      publish_every_(std::max<uint64_t>(
          1, static_cast<uint64_t>(std::llround(cfg.publish_period_s() / cfg.runtime().control_period_s())))),
      // No update for a while after contact: the wall's force is not in the regressor, and the
      // filters still hold it.
      after_contact_(static_cast<uint64_t>(std::llround(0.2 / cfg.runtime().control_period_s()))),
      steps_(static_cast<uint64_t>(std::llround(cfg.runtime().duration_s() / cfg.runtime().control_period_s()))),
      use_contact_(cfg.skip_in_contact()),
      js_(Join::kStep, true, 1024),
      cmd_(Join::kStep, true, 1024),
      filt_(Join::kStep, cfg.skip_in_contact(), 1024) {
  declare(js_);
  declare(cmd_);
  if (use_contact_) declare(filt_);
  declare(est_w_);
}

void RlsComponent::publish(uint64_t seq, int64_t stamp_ns) {
  est_.seq = seq;
  est_.stamp_ns = stamp_ns;
  for (int a = 0; a < 5; ++a) {
    est_.theta[a] = data_.rls.theta[a];
    for (int b = 0; b < 5; ++b) est_.covariance[5 * a + b] = data_.rls.p(a, b);
  }
  est_.updates = data_.rls.updates;
  est_w_.write(est_);
}

void RlsComponent::start() { publish(0, 0); }

void RlsComponent::finish() {
  if (any_) publish(last_done_, 0);
}

bool RlsComponent::step(const StepInfo& s) {
  const foresight_msg_JointState* js = js_.get();
  const foresight_msg_JointTorqueCommand* cmd = cmd_.get();
  // Real time: the command of this very step, or no update (a held one would pair the wrong torque).
  if (!js || !cmd || cmd->seq != js->seq) return false;
  if (use_contact_) {
    if (const auto* f = filt_.get(); f && f->in_contact) {
      last_contact_ = s.seq;
      ever_contact_ = true;
    }
  }
  const bool free = !(use_contact_ && ever_contact_ && s.seq < last_contact_ + after_contact_);
  rls_step(model_, &data_, {js->q_rad[0], js->q_rad[1]}, {cmd->tau_nm[0], cmd->tau_nm[1]}, free);
  if (s.seq % publish_every_ == 0) publish(s.seq, js->stamp_ns);
  last_done_ = s.seq;
  any_ = true;
  return true;
}

std::string RlsComponent::summary() const {
  char msg[200];
  std::snprintf(msg, sizeof msg, "theta %.4g %.4g %.4g %.4g %.4g; %llu updates of %llu steps", data_.rls.theta[0],
                data_.rls.theta[1], data_.rls.theta[2], data_.rls.theta[3], data_.rls.theta[4],
                static_cast<unsigned long long>(data_.rls.updates), static_cast<unsigned long long>(data_.steps));
  // The status: whether the estimate can be trusted (rls_convergence), in the FINISHED Health message.
  return std::string(msg) + "; " + rls_convergence(model_, data_.rls.theta, data_.rls.p, data_.rls.updates).detail;
}

}  // namespace foresight::estimator
