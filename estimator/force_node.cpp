// The force estimator process: for every step k, once RawWrench k, Reference k (contact expected?)
// and JointState k (tip position) are in, publishes FilteredWrench k: de-biased, filtered force and
// the contact decision with the tip position at onset. Thin: the estimator is estimator/force.h.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstring>
#include <vector>

#include "commands.h"
#include "estimator/estimator_config.h"
#include "estimator/force.h"
#include "plant/arm.h"
#include "runtime.h"

namespace foresight::cmd {

int force(int argc, char** argv) {
  CLI::App app{"Force estimator process: raw wrench, reference and joint state in; filtered wrench with bias and "
               "contact decision out (seq-aligned)."};
  std::string config_path, name = "force";
  app.add_option("--config", config_path, "ForceEstimatorConfig textproto (default: docs/estimators.md)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  CLI11_PARSE(app, argc, argv);

  const auto cfg = load_config(config_path, default_force_estimator());
  const double period_s = cfg.runtime().control_period_s();
  if (std::abs(cfg.sample_hz() * period_s - 1.0) > 1e-9)
    throw ConfigError((config_path.empty() ? std::string("<default>") : config_path) +
                      ": field 'sample_hz' must be 1 / runtime.control_period_s (the estimator runs every step)");
  const estimator::ForceModel model = estimator::make_force_model(cfg);
  estimator::ForceData data = estimator::make_force_data(model);
  const plant::ArmParams arm = plant::arm_params(cfg.arm());

  Node node(name, cfg.runtime(), cfg.dds());
  const auto& p = node.participant();
  dds::Reader<foresight_msg_RawWrench> raw_r(p);
  dds::Reader<foresight_msg_Reference> ref_r(p);
  dds::Reader<foresight_msg_JointState> js_r(p);
  dds::Writer<foresight_msg_FilteredWrench> out_w(p);
  dds::WaitSet ws(p);
  ws.attach(raw_r);
  ws.attach(ref_r);
  ws.attach(js_r);
  ws.attach(node.health_reader());
  StopWake wake(&ws);

  const bool lockstep = cfg.runtime().clock() == config::LOCKSTEP;
  const uint32_t robot = node.robot_id();
  // Inputs keyed by step: in lockstep, step k uses exactly the samples of step k.
  constexpr int kRing = 1024;
  struct Raw { uint64_t seq; int64_t stamp_ns; double f[2]; bool fresh, have; };
  struct Flag { uint64_t seq; bool expected, have; };
  struct Tip { uint64_t seq; double tip[2]; bool have; };
  std::vector<Raw> raw(kRing);
  std::vector<Flag> ref(kRing);
  std::vector<Tip> tip(kRing);
  bool last_expected = false;
  Eigen::Vector2d last_tip = Eigen::Vector2d::Zero();
  foresight_msg_FilteredWrench out;
  std::memset(&out, 0, sizeof out);
  out.robot_id = robot;

  node.publish_health(LifeState::kReady);
  uint64_t next = 0, last_answered = 0;
  bool any = false;
  while (!stop_requested()) {
    ws.wait(DDS_MSECS(500));
    raw_r.take_each([&](const foresight_msg_RawWrench& s) {
      if (s.robot_id != robot) return;
      if (any_non_finite(s.force_n, 2)) {
        ++node.counters().rejected;
        std::fprintf(stderr, "%s: raw_wrench seq %llu has a non-finite force; refused\n", name.c_str(),
                     static_cast<unsigned long long>(s.seq));
        return;
      }
      raw[s.seq % kRing] = {s.seq, s.stamp_ns, {s.force_n[0], s.force_n[1]}, s.fresh, true};
    });
    ref_r.take_each([&](const foresight_msg_Reference& s) {
      if (s.robot_id == robot) ref[s.seq % kRing] = {s.seq, s.contact_expected, true};
    });
    js_r.take_each([&](const foresight_msg_JointState& s) {
      if (s.robot_id != robot || any_non_finite(s.q_rad, 2)) return;
      const Eigen::Vector2d x = plant::forward_kinematics(arm, Eigen::Vector2d(s.q_rad[0], s.q_rad[1]));
      tip[s.seq % kRing] = {s.seq, {x[0], x[1]}, true};
    });
    for (;;) {
      const size_t i = next % kRing;
      if (!raw[i].have || raw[i].seq != next) {
        if (!lockstep) {
          // Real time: go on from the newest raw sample.
          uint64_t newest = next;
          bool found = false;
          for (const auto& r : raw)
            if (r.have && r.seq >= newest) { newest = r.seq; found = true; }
          if (found && newest != next) { next = newest; continue; }
        }
        break;
      }
      const bool ref_ok = ref[i].have && ref[i].seq == next;
      const bool tip_ok = tip[i].have && tip[i].seq == next;
      if (lockstep && (!ref_ok || !tip_ok)) break;
      if (ref_ok) last_expected = ref[i].expected;
      if (tip_ok) last_tip = {tip[i].tip[0], tip[i].tip[1]};
      estimator::ForceInput in;
      in.raw_n = {raw[i].f[0], raw[i].f[1]};
      in.fresh = raw[i].fresh;
      in.contact_expected = last_expected;
      in.tip_m = last_tip;
      const estimator::ForceOutput o = estimator::force_step(model, &data, in);
      out.seq = next;
      out.stamp_ns = raw[i].stamp_ns;
      for (int a = 0; a < 2; ++a) {
        out.force_n[a] = o.force_n[a];
        out.bias_n[a] = o.bias_n[a];
        out.onset_tip_m[a] = o.onset_tip_m[a];
      }
      out.in_contact = o.in_contact;
      out.contact_event = o.contact_event;
      out_w.write(out);
      if (o.contact_event) {
        std::fprintf(stderr, "%s: contact %s at step %llu (filtered normal force %.2f N, onset tip x %.4f m)\n",
                     name.c_str(), o.in_contact ? "onset" : "loss", static_cast<unsigned long long>(next),
                     o.force_n[0], o.onset_tip_m[0]);
      }
      raw[i].have = ref[i].have = tip[i].have = false;
      last_answered = next;
      any = true;
      ++next;
    }
    const LifeState plant_state = node.state_of("plant");
    if (plant_state == LifeState::kFailed) break;
    if (plant_state == LifeState::kFinished && (!any || last_answered + 1 >= node.last_seq_of("plant"))) break;
  }
  char msg[128];
  std::snprintf(msg, sizeof msg, "bias %.3f %.3f N; %llu onsets, %llu losses", data.bias_n[0], data.bias_n[1],
                static_cast<unsigned long long>(data.onsets), static_cast<unsigned long long>(data.losses));
  node.publish_health(LifeState::kFinished, msg, last_answered);
  return stop_requested() ? 130 : 0;
}

}  // namespace foresight::cmd
