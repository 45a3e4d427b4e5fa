#include "series.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <sstream>

namespace foresight {

namespace {
// Raw force taken as contact without a force estimator's decision, N (above the sensor's 2 N-class
// offset and noise of the thesis set-up).
constexpr double kRawContactN = 3.0;
}  // namespace

void SeqCounter::see(uint64_t seq) {
  ++count_;
  if (any_ && seq > last_ + 1) lost_ += seq - last_ - 1;
  if (!any_ || seq > last_) last_ = seq;
  any_ = true;
}

void SeriesBuilder::on_truth(const foresight_msg_PlantTruth& s) {
  seq_["plant_truth"].see(s.seq);
  Row& r = rows_[s.seq];
  r.has_truth = true;
  r.t = static_cast<double>(s.stamp_ns) * 1e-9;
  r.x = s.tip_m[0];
  r.y = s.tip_m[1];
  r.fn = s.contact_force_n[0];
}

void SeriesBuilder::on_reference(const foresight_msg_Reference& s) {
  seq_["reference"].see(s.seq);
  if (s.horizon._length == 0) return;
  Row& r = rows_[s.seq];
  const auto& h = s.horizon._buffer[0];
  r.has_ref = true;
  r.xd = h.pos_m[0];
  r.yd = h.pos_m[1];
  r.vyd = h.vel_m_s[1];
  r.fd = h.force_n;
}

void SeriesBuilder::on_status(const foresight_msg_ControllerStatus& s) {
  seq_["controller_status"].see(s.seq);
  Row& r = rows_[s.seq];
  r.has_status = true;
  r.step_us = s.compute_s * 1e6;
}

void SeriesBuilder::on_command(const foresight_msg_JointTorqueCommand& s) {
  seq_["joint_torque_command"].see(s.seq);
  Row& r = rows_[s.seq];
  r.has_cmd = true;
  r.tau1 = s.tau_nm[0];
  r.tau2 = s.tau_nm[1];
}
void SeriesBuilder::on_joint_state(const foresight_msg_JointState& s) {
  seq_["joint_state"].see(s.seq);
  if (!tip_of_) return;
  Row& r = rows_[s.seq];
  double tip[2];
  tip_of_(s.q_rad, tip);
  r.has_js = true;
  r.t_js = static_cast<double>(s.stamp_ns) * 1e-9;
  r.x_js = tip[0];
  r.y_js = tip[1];
}

void SeriesBuilder::on_filtered_wrench(const foresight_msg_FilteredWrench& s) {
  seq_["filtered_wrench"].see(s.seq);
  Row& r = rows_[s.seq];
  r.has_filt = true;
  r.f_filt = s.in_contact ? s.force_n[0] : 0.0;  // out of contact the rest is sensor noise
  r.f_filt_any = s.force_n[0];
  r.filt_contact = s.in_contact;
}

void SeriesBuilder::on_raw_wrench(const foresight_msg_RawWrench& s) {
  seq_["raw_wrench"].see(s.seq);
  Row& r = rows_[s.seq];
  r.has_raw = true;
  r.f_raw = s.force_n[0] > kRawContactN ? s.force_n[0] : 0.0;  // no contact decision: a threshold
}
void SeriesBuilder::on_health(const foresight_msg_Health& s) { deadline_misses_[s.component] = s.deadline_misses; }
void SeriesBuilder::on_other(const std::string& topic, uint64_t seq) { seq_[topic].see(seq); }

// The force estimator declares contact once its filtered force passes a threshold (2 N by default),
// some 20 ms after the touch, and later still after a light one (0.27 s was seen). The contact
// itself began where that rise left the noise: the last step before the onset at which the
// filtered force was not positive. Without this, the free-motion window of a measured run ran into
// the contact and its RMS depended on how hard the touch was.
void SeriesBuilder::backdate_onsets(const std::vector<const Row*>& rows, RunSeries* out) {
  for (size_t i = 1; i < rows.size(); ++i) {
    if (!rows[i]->has_filt || !rows[i]->filt_contact || rows[i - 1]->filt_contact) continue;
    for (size_t j = i; j-- > 0;) {
      const Row& r = *rows[j];
      if (!r.has_filt || r.filt_contact || !(r.f_filt_any > 0.0)) break;
      out->fn_n[j] = r.f_filt_any;
    }
  }
}

RunSeries SeriesBuilder::series() const {
  RunSeries out;
  bool truth = false;
  for (const auto& [seq, r] : rows_) truth = truth || r.has_truth;
  out.from_truth = truth;
  std::vector<const Row*> measured;  // the rows pushed from measured data, in step order
  for (const auto& [seq, r] : rows_) {
    if (!r.has_ref) continue;
    if (truth) {
      if (!r.has_truth) continue;
      out.push(r.t, r.x, r.y, r.fn, r.xd, r.yd, r.vyd, r.fd);
    } else {
      if (!r.has_js || !(r.has_filt || r.has_raw)) continue;
      const double f = r.has_filt ? r.f_filt : r.f_raw;
      out.push(r.t_js, r.x_js, r.y_js, std::max(0.0, f), r.xd, r.yd, r.vyd, r.fd);
      measured.push_back(&r);
    }
    if (r.has_status) out.step_us.push_back(r.step_us);
    if (r.has_cmd) out.push_command(r.tau1, r.tau2);
  }
  if (!out.tau1_nm.empty()) {  // steps after the last command have none
    out.tau1_nm.resize(out.size(), std::numeric_limits<double>::quiet_NaN());
    out.tau2_nm.resize(out.size(), std::numeric_limits<double>::quiet_NaN());
  }
  out.torque_limit_nm[0] = limit_nm_[0];
  out.torque_limit_nm[1] = limit_nm_[1];
  backdate_onsets(measured, &out);
  out.lost_samples = lost_samples();
  out.deadline_misses = deadline_misses();
  return out;
}

uint64_t SeriesBuilder::lost_samples() const {
  uint64_t n = 0;
  for (const auto& [k, c] : seq_) n += c.lost();
  return n;
}

uint64_t SeriesBuilder::deadline_misses() const {
  uint64_t n = 0;
  for (const auto& [k, v] : deadline_misses_) n += v;
  return n;
}

void command_csv_line(const foresight_msg_JointTorqueCommand& c, char (&line)[128]) {
  std::snprintf(line, sizeof line, "%llu,%a,%a\n", static_cast<unsigned long long>(c.seq), c.tau_nm[0], c.tau_nm[1]);
}

std::string series_csv(const RunSeries& s) {
  std::ostringstream f;
  f << "t_s,x_m,y_m,fn_n,xd_m,yd_m,fd_n,step_us\n";
  for (size_t i = 0; i < s.size(); ++i) {
    f << s.t_s[i] << ',' << s.x_m[i] << ',' << s.y_m[i] << ',' << s.fn_n[i] << ',' << s.xd_m[i] << ','
      << s.yd_m[i] << ',' << s.fd_n[i] << ',' << (i < s.step_us.size() ? s.step_us[i] : 0.0) << '\n';
  }
  return f.str();
}

}  // namespace foresight
