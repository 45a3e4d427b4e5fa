// The tools' shared computations: the measures of a recording and its steps joined by sequence.
#include "recording_tools.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include "config.h"
#include "plant/arm.h"
#include "plant/plant_config.h"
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

std::vector<uint32_t> robots_of(const Recording& r) {
  Decoders dec(r);
  std::set<uint32_t> ids;
  for (const auto& m : r.messages) {
    const TopicInfo* t = dec.topic(m.channel_id);
    if (t && t->step_stream) ids.insert(dec.robot(m));
  }
  return {ids.begin(), ids.end()};
}

uint32_t message_robot(const Recording& r, const Recording::Message& m) {
  const TopicInfo* t = find_topic(r.topic_of(m.channel_id));
  if (!t) return 0;
  if (uint32_t id; cdr_robot_id(m.data, &id)) return id;
  Sample s(*t);
  return s.decode(m.data.data(), m.data.size()) ? t->robot_id(s.get()) : 0;
}

std::string robot_list(const std::vector<uint32_t>& robots) {
  std::string s;
  for (uint32_t id : robots) s += (s.empty() ? "" : ", ") + std::to_string(id);
  return s.empty() ? "none" : s;
}

void require_robot(const Recording& r, uint32_t robot, const std::string& file) {
  const std::vector<uint32_t> ids = robots_of(r);
  if (std::find(ids.begin(), ids.end(), robot) == ids.end())
    throw std::runtime_error(file + ": no samples of robot " + std::to_string(robot) + " (--robot); the recording holds robot" +
                             (ids.size() == 1 ? " " : "s ") + robot_list(ids));
}

config::PlantConfig recorded_plant(const Recording& r) {
  config::PlantConfig p = default_plant();
  const auto cfg = r.metadata(kConfigMetadata);
  auto it = cfg.find("plant");
  if (it != cfg.end()) {
    try {
      merge_text("plant", it->second, &p);
    } catch (const std::exception&) {
      // A configuration of another version: keep the defaults for what cannot be read.
    }
  }
  return p;
}

SeriesBuilder::TipOf arm_tip(const config::ArmConfig& arm) {
  return [p = plant::arm_params(arm)](const double q_rad[2], double tip_m[2]) {
    const plant::Vec2 x = plant::forward_kinematics(p, plant::Vec2(q_rad[0], q_rad[1]));
    tip_m[0] = x[0];
    tip_m[1] = x[1];
  };
}

RunSeries run_series(const Recording& r, uint32_t robot_id) {
  // Without truth (a gateway run) the tip comes from the measured joints through the recorded arm.
  const config::PlantConfig plant = recorded_plant(r);
  SeriesBuilder b(arm_tip(plant.arm()));
  if (plant.actuators().limit_nm_size() == 2) b.set_torque_limits(plant.actuators().limit_nm(0), plant.actuators().limit_nm(1));
  Decoders dec(r);
  for (const auto& m : r.messages) {
    if (robot_id > 0 && dec.robot(m) != robot_id) continue;  // another arm's
    Sample* s = dec.decode(m);
    if (!s) continue;
    const std::string name = dec.topic(m.channel_id)->short_name;
    if (name == "plant_truth") b.on_truth(s->as<foresight_msg_PlantTruth>());
    else if (name == "reference") b.on_reference(s->as<foresight_msg_Reference>());
    else if (name == "controller_status") b.on_status(s->as<foresight_msg_ControllerStatus>());
    else if (name == "joint_torque_command") b.on_command(s->as<foresight_msg_JointTorqueCommand>());
    else if (name == "joint_state") b.on_joint_state(s->as<foresight_msg_JointState>());
    else if (name == "health") b.on_health(s->as<foresight_msg_Health>());
    else if (name == "filtered_wrench") b.on_filtered_wrench(s->as<foresight_msg_FilteredWrench>());
    else if (name == "raw_wrench") b.on_raw_wrench(s->as<foresight_msg_RawWrench>());
    else if (dec.topic(m.channel_id)->step_stream) b.on_other(name, dec.topic(m.channel_id)->seq(s->get()));
  }
  return b.series();
}

Measures measure_recording(const Recording& r, uint32_t robot_id) { return compute_measures(run_series(r, robot_id)); }

std::string commands_csv(const Recording& r, uint32_t robot_id, uint64_t steps) {
  std::map<uint64_t, std::string> lines;  // by step: the recording's order is its arrival order
  Decoders dec(r);
  for (const auto& m : r.messages) {
    if (dec.topic(m.channel_id) == nullptr || std::string(dec.topic(m.channel_id)->short_name) != "joint_torque_command") continue;
    Sample* s = dec.decode(m);
    if (!s) continue;
    const auto& c = s->as<foresight_msg_JointTorqueCommand>();
    if ((robot_id > 0 && c.robot_id != robot_id) || c.seq >= steps) continue;
    char line[128];
    command_csv_line(c, line);
    lines.emplace(c.seq, line);  // the first command of a step, as the plant took it
  }
  std::string out = kCommandsCsvHeader;
  for (const auto& [seq, line] : lines) out += line;
  return out;
}

std::vector<StepRow> step_rows(const Recording& r, uint32_t robot_id) {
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
  struct Measured {
    bool js = false, filtered = false, raw = false;
    double t_s = NAN, q[2] = {NAN, NAN}, f_filt[2] = {NAN, NAN}, f_raw[2] = {NAN, NAN};
  };
  std::map<uint64_t, Measured> measured;
  for (const auto& m : r.messages) {
    if (robot_id > 0 && dec.robot(m) != robot_id) continue;  // another arm's (the same sequence numbers)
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
    } else if (name == "joint_state") {
      const auto& v = s->as<foresight_msg_JointState>();
      Measured& w = measured[v.seq];
      w.js = true;
      w.t_s = static_cast<double>(v.stamp_ns) * 1e-9;
      w.q[0] = v.q_rad[0];
      w.q[1] = v.q_rad[1];
    } else if (name == "filtered_wrench") {
      const auto& v = s->as<foresight_msg_FilteredWrench>();
      Measured& w = measured[v.seq];
      w.filtered = true;
      w.f_filt[0] = v.force_n[0];
      w.f_filt[1] = v.force_n[1];
    } else if (name == "raw_wrench") {
      const auto& v = s->as<foresight_msg_RawWrench>();
      Measured& w = measured[v.seq];
      w.raw = true;
      w.f_raw[0] = v.force_n[0];
      w.f_raw[1] = v.force_n[1];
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
  if (!has_truth.empty()) {
    for (auto& [seq, w] : rows)
      if (has_truth.count(seq)) {
        w.from_truth = true;
        out.push_back(w);
      }
    return out;
  }
  const SeriesBuilder::TipOf tip_of = arm_tip(recorded_plant(r).arm());
  for (auto& [seq, w] : rows) {
    const auto it = measured.find(seq);
    if (it == measured.end() || !it->second.js) continue;
    const Measured& v = it->second;
    double tip[2];
    tip_of(v.q, tip);
    w.t_s = v.t_s;
    w.q1 = v.q[0];
    w.q2 = v.q[1];
    w.x = tip[0];
    w.y = tip[1];
    const double* f = v.filtered ? v.f_filt : v.f_raw;
    w.fx = f[0];
    w.fy = f[1];
    w.from_truth = false;
    out.push_back(w);
  }
  return out;
}

}  // namespace foresight::rec
