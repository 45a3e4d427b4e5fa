#include "component.h"

#include <algorithm>
#include <tuple>

namespace foresight {

SampleStore<foresight_msg_Reference>::SampleStore() : buf_(new foresight_msg_ReferenceSample[kReferenceHorizonMax]()) {
  std::memset(&v_, 0, sizeof v_);
  v_.horizon._buffer = buf_.get();
  v_.horizon._maximum = kReferenceHorizonMax;
  v_.horizon._release = false;
}

void SampleStore<foresight_msg_Reference>::assign(const foresight_msg_Reference& s) {
  const uint32_t n = std::min<uint32_t>(s.horizon._length, kReferenceHorizonMax);
  v_.robot_id = s.robot_id;
  v_.seq = s.seq;
  v_.stamp_ns = s.stamp_ns;
  v_.sample_period_s = s.sample_period_s;
  v_.contact_expected = s.contact_expected;
  if (n) std::memcpy(buf_.get(), s.horizon._buffer, n * sizeof(foresight_msg_ReferenceSample));
  v_.horizon._length = n;
}

namespace {
template <typename Seq>
void copy_seq(const Seq& from, Seq* to) {
  const uint32_t n = std::min<uint32_t>(from._length, kNlpSolutionMax);
  if (n) std::memcpy(to->_buffer, from._buffer, n * sizeof(double));
  to->_length = n;
}
}  // namespace

SampleStore<foresight_msg_NlpSolution>::SampleStore() : buf_(new double[5 * kNlpSolutionMax]()) {
  std::memset(&v_, 0, sizeof v_);
  decltype(&v_.tau1_nm) seqs[] = {&v_.tau1_nm, &v_.tau2_nm, &v_.tip_x_m, &v_.tip_y_m, &v_.force_n};
  int i = 0;
  for (auto* s : seqs) {
    s->_buffer = buf_.get() + kNlpSolutionMax * i++;
    s->_maximum = kNlpSolutionMax;
    s->_release = false;
  }
}

void SampleStore<foresight_msg_NlpSolution>::assign(const foresight_msg_NlpSolution& s) {
  // Scalars first (the sequences' pointers stay this store's own).
  auto keep = std::make_tuple(v_.tau1_nm, v_.tau2_nm, v_.tip_x_m, v_.tip_y_m, v_.force_n);
  v_ = s;
  std::tie(v_.tau1_nm, v_.tau2_nm, v_.tip_x_m, v_.tip_y_m, v_.force_n) = keep;
  copy_seq(s.tau1_nm, &v_.tau1_nm);
  copy_seq(s.tau2_nm, &v_.tau2_nm);
  copy_seq(s.tip_x_m, &v_.tip_x_m);
  copy_seq(s.tip_y_m, &v_.tip_y_m);
  copy_seq(s.force_n, &v_.force_n);
}

namespace {
bool bad(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return true;
  return false;
}
}  // namespace

const char* non_finite_field(const foresight_msg_JointState& s) {
  if (bad(s.q_rad, 2)) return "q_rad";
  if (bad(s.qd_rad_s, 2)) return "qd_rad_s";
  return nullptr;
}
const char* non_finite_field(const foresight_msg_JointTorqueCommand& s) { return bad(s.tau_nm, 2) ? "tau_nm" : nullptr; }
const char* non_finite_field(const foresight_msg_RawWrench& s) { return bad(s.force_n, 2) ? "force_n" : nullptr; }
const char* non_finite_field(const foresight_msg_FilteredWrench& s) {
  if (bad(s.force_n, 2)) return "force_n";
  if (bad(s.bias_n, 2)) return "bias_n";
  if (bad(s.onset_tip_m, 2)) return "onset_tip_m";
  return nullptr;
}
const char* non_finite_field(const foresight_msg_Reference& s) {
  if (!std::isfinite(s.sample_period_s)) return "sample_period_s";
  for (uint32_t i = 0; i < s.horizon._length; ++i) {
    const auto& h = s.horizon._buffer[i];
    if (bad(h.pos_m, 2)) return "horizon.pos_m";
    if (bad(h.vel_m_s, 2)) return "horizon.vel_m_s";
    if (!std::isfinite(h.force_n)) return "horizon.force_n";
  }
  return nullptr;
}
const char* non_finite_field(const foresight_msg_ControllerStatus& s) { return bad(s.tau_nm, 2) ? "tau_nm" : nullptr; }
const char* non_finite_field(const foresight_msg_PlantTruth& s) {
  if (bad(s.q_rad, 2) || bad(s.qd_rad_s, 2)) return "q_rad/qd_rad_s";
  if (bad(s.contact_force_n, 2)) return "contact_force_n";
  return nullptr;
}
const char* non_finite_field(const foresight_msg_ParameterEstimate& s) {
  if (bad(s.theta, 5)) return "theta";
  if (bad(s.covariance, 25)) return "covariance";
  return nullptr;
}
const char* non_finite_field(const foresight_msg_Health&) { return nullptr; }
const char* non_finite_field(const foresight_msg_NlpSolution&) { return nullptr; }

InputBase::InputBase(const char* topic, Join join, bool required, int ring)
    : topic_(topic), join_(join), required_(join == Join::kStep && required), ring_(std::max(1, ring)) {}

StepEngine::StepEngine(Component& c, bool lockstep, int64_t (*now_ns)()) : c_(c), lockstep_(lockstep), now_ns_(now_ns) {
  for (InputBase* in : c_.inputs())
    if (in->join() == Join::kStep) {
      trigger_ = in;
      break;
    }
}

bool StepEngine::may_take(const InputBase& in) const {
  if (!lockstep_ || in.join() == Join::kLatest || !in.have_any()) return true;
  // No stream may run more than half its ring ahead of the step being computed.
  return in.newest_seq() < next_ + static_cast<uint64_t>(in.ring() / 2);
}

uint64_t StepEngine::rejected() const {
  uint64_t n = 0;
  for (const InputBase* in : c_.inputs()) n += in->rejected();
  return n;
}

bool StepEngine::done_through(uint64_t plant_last) const {
  const uint64_t last = c_.last_step();
  const uint64_t need = last > 0 ? std::min(plant_last, last - 1) : plant_last;
  return any_ && last_done_ >= need;
}

int StepEngine::run_ready() {
  if (!trigger_) return 0;
  int n = 0;
  for (;;) {
    if (c_.last_step() > 0 && next_ >= c_.last_step()) return n;
    if (!trigger_->has(next_)) {
      if (!trigger_->have_any()) return n;
      // A late start (transient-local history) begins at the first step offered.
      if (!any_ && trigger_->oldest_seq() > next_) {
        next_ = trigger_->oldest_seq();
        continue;
      }
      // Real time: skip ahead to the newest step.
      if (!lockstep_ && trigger_->newest_seq() > next_) {
        next_ = trigger_->newest_seq();
        continue;
      }
      return n;
    }
    if (lockstep_) {
      for (const InputBase* in : c_.inputs())
        if (in->required() && !in->has(next_)) return n;
    }
    for (InputBase* in : c_.inputs()) in->select(next_, lockstep_);
    StepInfo info;
    info.seq = next_;
    info.stamp_ns = trigger_->selected_stamp_ns();
    info.lockstep = lockstep_;
    info.now_ns = now_ns_;
    const bool done = c_.step(info);
    for (InputBase* in : c_.inputs()) in->release(next_);
    if (done) {
      last_done_ = next_;
      any_ = true;
    }
    ++next_;
    ++n;
  }
}

}  // namespace foresight
