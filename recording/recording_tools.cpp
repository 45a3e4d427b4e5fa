// The tools' shared computations: the measures of a recording and its steps joined by sequence.
#include "recording_tools.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>

#include "series.h"
#include "tool_support.h"

namespace foresight::rec {

namespace fs = std::filesystem;

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error(p.string() + ": cannot be written");
}

double textproto_number(const std::string& text, const std::string& name, double fallback) {
  const std::regex re("(^|[^A-Za-z0-9_])" + name + "\\s*:\\s*([-+0-9.eE]+)");
  std::smatch m;
  if (std::regex_search(text, m, re)) return std::strtod(m[2].str().c_str(), nullptr);
  return fallback;
}

Measures measure_recording(const Recording& r, uint32_t robot_id) {
  SeriesBuilder b;
  Decoders dec(r);
  for (const auto& m : r.messages) {
    Sample* s = dec.decode(m);
    if (!s) continue;
    if (robot_id > 0 && dec.topic(m.channel_id)->robot_id(s->get()) != robot_id) continue;  // another arm's
    const std::string name = dec.topic(m.channel_id)->short_name;
    if (name == "plant_truth") b.on_truth(s->as<foresight_msg_PlantTruth>());
    else if (name == "reference") b.on_reference(s->as<foresight_msg_Reference>());
    else if (name == "controller_status") b.on_status(s->as<foresight_msg_ControllerStatus>());
    else if (name == "joint_torque_command") b.on_command(s->as<foresight_msg_JointTorqueCommand>());
    else if (name == "joint_state") b.on_joint_state(s->as<foresight_msg_JointState>());
    else if (name == "health") b.on_health(s->as<foresight_msg_Health>());
    else if (dec.topic(m.channel_id)->step_stream) b.on_other(name, dec.topic(m.channel_id)->seq(s->get()));
  }
  return compute_measures(b.series());
}

std::vector<StepRow> step_rows(const Recording& r) {
  std::map<uint64_t, StepRow> rows;
  Decoders dec(r);
  auto row = [&](uint64_t seq) -> StepRow& {
    auto it = rows.find(seq);
    if (it == rows.end()) {
      StepRow z{};
      z.seq = seq;
      z.t_s = z.q1 = z.q2 = z.x = z.y = z.fx = z.fy = NAN;
      z.xd = z.yd = z.fd = z.tau1 = z.tau2 = z.step_us = NAN;
      it = rows.emplace(seq, z).first;
    }
    return it->second;
  };
  std::map<uint64_t, bool> has_truth;
  for (const auto& m : r.messages) {
    Sample* s = dec.decode(m);
    if (!s) continue;
    const std::string name = dec.topic(m.channel_id)->short_name;
    if (name == "plant_truth") {
      const auto& v = s->as<foresight_msg_PlantTruth>();
      StepRow& w = row(v.seq);
      w.t_s = static_cast<double>(v.stamp_ns) * 1e-9;
      w.q1 = v.q_rad[0];
      w.q2 = v.q_rad[1];
      w.x = v.tip_m[0];
      w.y = v.tip_m[1];
      w.fx = v.contact_force_n[0];
      w.fy = v.contact_force_n[1];
      has_truth[v.seq] = true;
    } else if (name == "reference") {
      const auto& v = s->as<foresight_msg_Reference>();
      if (v.horizon._length == 0) continue;
      StepRow& w = row(v.seq);
      w.xd = v.horizon._buffer[0].pos_m[0];
      w.yd = v.horizon._buffer[0].pos_m[1];
      w.fd = v.horizon._buffer[0].force_n;
      w.has_ref = true;
    } else if (name == "joint_torque_command") {
      const auto& v = s->as<foresight_msg_JointTorqueCommand>();
      StepRow& w = row(v.seq);
      w.tau1 = v.tau_nm[0];
      w.tau2 = v.tau_nm[1];
      w.has_cmd = true;
    } else if (name == "controller_status") {
      const auto& v = s->as<foresight_msg_ControllerStatus>();
      StepRow& w = row(v.seq);
      w.step_us = v.compute_s * 1e6;
      w.has_status = true;
      if (!w.has_cmd) {
        w.tau1 = v.tau_nm[0];
        w.tau2 = v.tau_nm[1];
      }
    }
  }
  std::vector<StepRow> out;
  for (const auto& [seq, w] : rows)
    if (has_truth.count(seq)) out.push_back(w);
  return out;
}

}  // namespace foresight::rec
