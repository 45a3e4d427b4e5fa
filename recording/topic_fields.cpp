#include "topic_fields.h"

#include <string>

namespace foresight::rec {

namespace {

void arr(FieldSink& s, const char* name, const double* v, int n) {
  for (int i = 0; i < n; ++i) s.number((std::string(name) + "_" + std::to_string(i)).c_str(), v[i]);
}
void barr(FieldSink& s, const char* name, const bool* v, int n) {
  for (int i = 0; i < n; ++i) s.unsigned_integer((std::string(name) + "_" + std::to_string(i)).c_str(), v[i] ? 1 : 0);
}

template <typename T>
void head(FieldSink& s, const T& m) {
  s.unsigned_integer("robot_id", m.robot_id);
  s.unsigned_integer("seq", m.seq);
  s.integer("stamp_ns", m.stamp_ns);
}

}  // namespace

void fields(const foresight_msg_JointState& m, FieldSink& s) {
  head(s, m);
  arr(s, "q_rad", m.q_rad, 2);
  arr(s, "qd_rad_s", m.qd_rad_s, 2);
}
void fields(const foresight_msg_JointTorqueCommand& m, FieldSink& s) {
  head(s, m);
  arr(s, "tau_nm", m.tau_nm, 2);
}
void fields(const foresight_msg_RawWrench& m, FieldSink& s) {
  head(s, m);
  arr(s, "force_n", m.force_n, 2);
  s.unsigned_integer("fresh", m.fresh);
}
void fields(const foresight_msg_FilteredWrench& m, FieldSink& s) {
  head(s, m);
  arr(s, "force_n", m.force_n, 2);
  arr(s, "bias_n", m.bias_n, 2);
  s.unsigned_integer("in_contact", m.in_contact);
  s.unsigned_integer("contact_event", m.contact_event);
  arr(s, "onset_tip_m", m.onset_tip_m, 2);
}
void fields(const foresight_msg_Reference& m, FieldSink& s) {
  head(s, m);
  s.number("sample_period_s", m.sample_period_s);
  s.unsigned_integer("contact_expected", m.contact_expected);
  s.unsigned_integer("horizon_length", m.horizon._length);
  // The reference now (horizon[0]); the future samples stay in the recording.
  foresight_msg_ReferenceSample h{};
  if (m.horizon._length > 0) h = m.horizon._buffer[0];
  arr(s, "pos_m", h.pos_m, 2);
  arr(s, "vel_m_s", h.vel_m_s, 2);
  s.number("force_n", h.force_n);
}
void fields(const foresight_msg_ControllerStatus& m, FieldSink& s) {
  head(s, m);
  s.text("controller", m.controller);
  s.number("cost", m.cost);
  s.unsigned_integer("iterations", m.iterations);
  s.number("compute_s", m.compute_s);
  arr(s, "tau_nm", m.tau_nm, 2);
  s.number("lambda", m.lambda);
  s.number("wall_x_m", m.wall_x_m);
  s.number("stiffness_n_m", m.stiffness_n_m);
  s.unsigned_integer("rollouts", m.rollouts);
}
void fields(const foresight_msg_PlantTruth& m, FieldSink& s) {
  head(s, m);
  arr(s, "q_rad", m.q_rad, 2);
  arr(s, "qd_rad_s", m.qd_rad_s, 2);
  arr(s, "tip_m", m.tip_m, 2);
  arr(s, "tip_vel_m_s", m.tip_vel_m_s, 2);
  arr(s, "contact_force_n", m.contact_force_n, 2);
  s.number("penetration_m", m.penetration_m);
  arr(s, "tau_applied_nm", m.tau_applied_nm, 2);
  barr(s, "joint_stuck", m.joint_stuck, 2);
  s.unsigned_integer("surface_stuck", m.surface_stuck);
}
void fields(const foresight_msg_ParameterEstimate& m, FieldSink& s) {
  head(s, m);
  arr(s, "theta", m.theta, 5);
  arr(s, "covariance", m.covariance, 25);
  s.unsigned_integer("updates", m.updates);
}
void fields(const foresight_msg_NlpSolution& m, FieldSink& s) {
  head(s, m);
  s.unsigned_integer("state_seq", m.state_seq);
  s.number("step_s", m.step_s);
  s.unsigned_integer("steps", m.tau1_nm._length);
  // The first torque of the sequence (the one a receding horizon would apply); the rest stays in
  // the recording.
  s.number("tau1_nm", m.tau1_nm._length > 0 ? m.tau1_nm._buffer[0] : 0.0);
  s.number("tau2_nm", m.tau2_nm._length > 0 ? m.tau2_nm._buffer[0] : 0.0);
  s.number("cost", m.cost);
  s.unsigned_integer("iterations", m.iterations);
  s.unsigned_integer("status", m.status);
  s.integer("ipopt_code", m.ipopt_code);
  s.number("solve_us", m.solve_us);
}
void fields(const foresight_msg_Health& m, FieldSink& s) {
  s.unsigned_integer("robot_id", m.robot_id);
  s.text("component", m.component);
  s.unsigned_integer("seq", m.seq);
  s.integer("stamp_ns", m.stamp_ns);
  s.unsigned_integer("state", m.state);
  s.unsigned_integer("rejected", m.rejected);
  s.unsigned_integer("clamped", m.clamped);
  s.unsigned_integer("deadline_misses", m.deadline_misses);
  s.unsigned_integer("last_seq", m.last_seq);
  s.text("message", m.message);
}

}  // namespace foresight::rec
