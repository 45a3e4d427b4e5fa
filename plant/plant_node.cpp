// The sim plant process. Lockstep: publishes the state of step k, waits for the command of step k,
// integrates one control period. Real time: ticks on the steady clock; a command that misses its
// period is counted and the last one held. Thin: the physics is plant/plant.h.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "commands.h"
#include "plant_config.h"
#include "plant.h"
#include "runtime.h"

namespace foresight::cmd {

namespace {

struct Publishers {
  dds::Writer<foresight_msg_JointState> js_w;
  dds::Writer<foresight_msg_RawWrench> raw_w;
  dds::Writer<foresight_msg_PlantTruth> truth_w;
  dds::Reader<foresight_msg_JointTorqueCommand> cmd_r;
  explicit Publishers(const dds::Participant& p)
      : js_w(p), raw_w(p), truth_w(p), cmd_r(p) {}
};

void publish_step(const Publishers& pub, uint32_t robot, uint64_t k, int64_t stamp_ns, const plant::PlantOutputs& o) {
  foresight_msg_JointState js{};
  js.robot_id = robot;
  js.seq = k;
  js.stamp_ns = stamp_ns;
  for (int i = 0; i < 2; ++i) {
    js.q_rad[i] = o.q_meas_rad[i];
    js.qd_rad_s[i] = o.qd_meas_rad_s[i];
  }
  foresight_msg_RawWrench raw{};
  raw.robot_id = robot;
  raw.seq = k;
  raw.stamp_ns = stamp_ns;
  raw.force_n[0] = o.force_meas_n[0];
  raw.force_n[1] = o.force_meas_n[1];
  raw.fresh = o.force_fresh;
  foresight_msg_PlantTruth tr{};
  tr.robot_id = robot;
  tr.seq = k;
  tr.stamp_ns = stamp_ns;
  for (int i = 0; i < 2; ++i) {
    tr.q_rad[i] = o.q_rad[i];
    tr.qd_rad_s[i] = o.qd_rad_s[i];
    tr.tip_m[i] = o.tip_m[i];
    tr.tip_vel_m_s[i] = o.tip_vel_m_s[i];
    tr.contact_force_n[i] = o.contact_force_n[i];
    tr.tau_applied_nm[i] = o.tau_applied_nm[i];
    tr.joint_stuck[i] = o.joint_stuck[i];
  }
  tr.penetration_m = o.penetration_m;
  tr.surface_stuck = o.surface_stuck;
  // Truth first: evaluation must never lack the state a controller already saw.
  pub.truth_w.write(tr);
  pub.raw_w.write(raw);
  pub.js_w.write(js);
}

// Validates a command; on NaN/Inf or a wrong robot it is refused with a message and counted.
bool accept_command(Node& node, const foresight_msg_JointTorqueCommand& c) {
  if (any_non_finite(c.tau_nm, 2)) {
    ++node.counters().rejected;
    std::fprintf(stderr, "plant: joint_torque_command seq %llu: tau_nm is not finite (%g, %g); refused, holding the last command\n",
                 static_cast<unsigned long long>(c.seq), c.tau_nm[0], c.tau_nm[1]);
    return false;
  }
  return true;
}

}  // namespace

int plant(int argc, char** argv) {
  CLI::App app{"Sim plant process: arm, joint friction, wall contact, sensors and actuators."};
  std::string config_path, name = "plant";
  app.add_option("--config", config_path, "PlantConfig textproto (default: the thesis set-up)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  std::vector<std::string> extra_wait;
  app.add_option("--wait-for", extra_wait, "also wait for these components to be ready before step 0");
  CLI11_PARSE(app, argc, argv);

  auto cfg = load_config(config_path, default_plant());
  for (const auto& w : extra_wait) cfg.add_wait_for(w);
  const plant::PlantModel model = plant::make_plant_model(cfg);
  plant::PlantData data;
  plant::reset(model, &data);

  Node node(name, cfg.runtime(), cfg.dds());
  Publishers pub(node.participant());
  dds::WaitSet ws(node.participant());
  ws.attach(pub.cmd_r);
  StopWake wake(&ws);
  node.publish_health(LifeState::kReady);

  std::vector<std::string> wait_for(cfg.wait_for().begin(), cfg.wait_for().end());
  if (!node.wait_ready(wait_for, cfg.runtime().start_timeout_s())) {
    std::string missing;
    for (const auto& c : wait_for)
      if (node.state_of(c) < LifeState::kReady) missing += " " + c;
    node.publish_health(LifeState::kFailed, "components not ready:" + missing);
    std::fprintf(stderr, "%s: components not ready after %.1f s:%s\n", name.c_str(), cfg.runtime().start_timeout_s(),
                 missing.c_str());
    return 1;
  }
  node.publish_health(LifeState::kRunning);

  const double period_s = cfg.runtime().control_period_s();
  const uint64_t steps = static_cast<uint64_t>(std::llround(cfg.runtime().duration_s() / period_s));
  const uint32_t robot = node.robot_id();
  plant::Vec2 tau = plant::Vec2::Zero();
  const bool lockstep = cfg.runtime().clock() == config::LOCKSTEP;
  const int64_t step_timeout_ns = static_cast<int64_t>(cfg.runtime().step_timeout_s() * 1e9);
  int64_t next_tick_ns = steady_now_ns();
  const int64_t period_ns = static_cast<int64_t>(period_s * 1e9 + 0.5);
  uint64_t k = 0;
  bool failed = false;
  std::string why;

  for (; k <= steps && !stop_requested(); ++k) {
    publish_step(pub, robot, k, step_stamp_ns(k, period_s), plant::outputs(data));
    if (k == steps) break;
    if (lockstep) {
      // Wait for the command that answers step k; nothing else moves the plant on.
      bool got = false;
      const int64_t deadline = steady_now_ns() + step_timeout_ns;
      while (!got && !stop_requested()) {
        pub.cmd_r.take_each([&](const foresight_msg_JointTorqueCommand& c) {
          if (c.robot_id != robot || c.seq != k) return;
          if (accept_command(node, c)) tau = plant::Vec2(c.tau_nm[0], c.tau_nm[1]);
          got = true;
        });
        if (got) break;
        const int64_t left = deadline - steady_now_ns();
        if (left <= 0) break;
        ws.wait(left);
      }
      if (!got) {
        if (!stop_requested()) {
          failed = true;
          why = "no command for step " + std::to_string(k) + " within " + std::to_string(cfg.runtime().step_timeout_s()) + " s";
        }
        break;
      }
    } else {
      // Real time: the command of step k must arrive before the next tick; else the last is held.
      next_tick_ns += period_ns;
      bool got = false;
      for (;;) {
        pub.cmd_r.take_each([&](const foresight_msg_JointTorqueCommand& c) {
          if (c.robot_id != robot || c.seq > k) return;
          if (c.seq == k) got = true;
          if (accept_command(node, c)) tau = plant::Vec2(c.tau_nm[0], c.tau_nm[1]);
        });
        const int64_t left = next_tick_ns - steady_now_ns();
        if (got || left <= 0 || stop_requested()) break;
        ws.wait(left);
      }
      if (!got) ++node.counters().deadline_misses;
      const int64_t left = next_tick_ns - steady_now_ns();
      if (left > 0) {
        timespec ts{static_cast<time_t>(left / 1000000000), static_cast<long>(left % 1000000000)};
        nanosleep(&ts, nullptr);
      }
    }
    plant::step_control_period(model, &data, tau);
  }
  node.counters().clamped = plant::outputs(data).clamped_commands;
  if (failed) {
    node.publish_health(LifeState::kFailed, why, k);
    std::fprintf(stderr, "%s: %s\n", name.c_str(), why.c_str());
    return 1;
  }
  node.publish_health(LifeState::kFinished, "", k);
  return stop_requested() ? 130 : 0;
}

}  // namespace foresight::cmd
