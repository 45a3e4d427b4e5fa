// The RLS process: for every step k, once JointState k and JointTorqueCommand k (and, with
// skip_in_contact, FilteredWrench k) are in, runs one RLS step; publishes ParameterEstimate every
// publish_period_s on the transient-local topic, so a controller started late gets the latest.
// Thin: the estimator is estimator/rls.h.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "commands.h"
#include "estimator/estimator_config.h"
#include "estimator/rls.h"
#include "runtime.h"

namespace foresight::cmd {

int rls(int argc, char** argv) {
  CLI::App app{
      "RLS parameter estimator process: joint state and torque command in; parameter estimate θ1..θ5 "
      "with covariance out (transient-local)."};
  std::string config_path, name = "rls";
  app.add_option("--config", config_path, "RlsConfig textproto (default: docs/estimators.md)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  CLI11_PARSE(app, argc, argv);

  const auto cfg = load_config(config_path, default_rls());
  const estimator::RlsModel model = estimator::make_rls_model(cfg);
  estimator::RlsData data = estimator::make_rls_data(model);
  const double period_s = cfg.runtime().control_period_s();
  const uint64_t publish_every =
      std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(cfg.publish_period_s() / period_s)));
  const bool use_contact = cfg.skip_in_contact();
  // No update for a while after contact: the wall's force is not in the regressor, and the
  // filters still hold it.
  const uint64_t after_contact = static_cast<uint64_t>(std::llround(0.2 / period_s));

  Node node(name, cfg.runtime(), cfg.dds());
  const auto& p = node.participant();
  dds::Reader<foresight_msg_JointState> js_r(p);
  dds::Reader<foresight_msg_JointTorqueCommand> cmd_r(p);
  dds::Reader<foresight_msg_FilteredWrench> filt_r(p);
  dds::Writer<foresight_msg_ParameterEstimate> est_w(p);
  dds::WaitSet ws(p);
  ws.attach(js_r);
  ws.attach(cmd_r);
  if (use_contact) ws.attach(filt_r);
  ws.attach(node.health_reader());
  StopWake wake(&ws);

  const bool lockstep = cfg.runtime().clock() == config::LOCKSTEP;
  const uint32_t robot = node.robot_id();
  constexpr int kRing = 1024;
  struct Q {
    uint64_t seq;
    int64_t stamp_ns;
    double q[2];
    bool have;
  };
  struct T {
    uint64_t seq;
    double tau[2];
    bool have;
  };
  struct C {
    uint64_t seq;
    bool contact, have;
  };
  std::vector<Q> js(kRing);
  std::vector<T> cmd(kRing);
  std::vector<C> con(kRing);
  foresight_msg_ParameterEstimate est;
  std::memset(&est, 0, sizeof est);
  est.robot_id = robot;
  auto publish = [&](uint64_t seq, int64_t stamp_ns) {
    est.seq = seq;
    est.stamp_ns = stamp_ns;
    for (int a = 0; a < 5; ++a) {
      est.theta[a] = data.rls.theta[a];
      for (int b = 0; b < 5; ++b) est.covariance[5 * a + b] = data.rls.p(a, b);
    }
    est.updates = data.rls.updates;
    est_w.write(est);
  };
  publish(0, 0);  // θ0 and P(0) from the start, for a controller that follows the estimate

  node.publish_health(LifeState::kReady);
  uint64_t next = 0, last_answered = 0, last_contact = 0;
  bool any = false, ever_contact = false;
  uint64_t first_seen = UINT64_MAX;
  uint64_t js_ahead = 0, cmd_ahead = 0, con_ahead = 0;  // newest step seen per stream
  while (!stop_requested()) {
    ws.wait(DDS_MSECS(500));
    // Bounded takes, each followed by processing: a late start (the plant does not wait for this
    // process) delivers thousands of historical samples at once, more than the ring holds, and
    // no stream may run more than half the ring ahead of the step being processed.
    constexpr int kChunk = kRing / 4;
    int taken = 0;
    do {
      taken = 0;
      if (js_ahead < next + kRing / 2)
        taken += js_r.take_each(
            [&](const foresight_msg_JointState& s) {
              if (s.robot_id != robot) return;
              if (any_non_finite(s.q_rad, 2)) {
                ++node.counters().rejected;
                return;
              }
              js[s.seq % kRing] = {s.seq, s.stamp_ns, {s.q_rad[0], s.q_rad[1]}, true};
              js_ahead = std::max(js_ahead, s.seq);
              // Started late (the plant does not wait for this process): begin at the first step seen.
              if (!any && s.seq < first_seen) first_seen = s.seq;
            },
            kChunk);
      if (cmd_ahead < next + kRing / 2)
        taken += cmd_r.take_each(
            [&](const foresight_msg_JointTorqueCommand& s) {
              if (s.robot_id != robot) return;
              if (any_non_finite(s.tau_nm, 2)) {
                ++node.counters().rejected;
                return;
              }
              cmd[s.seq % kRing] = {s.seq, {s.tau_nm[0], s.tau_nm[1]}, true};
              cmd_ahead = std::max(cmd_ahead, s.seq);
            },
            kChunk);
      if (use_contact && con_ahead < next + kRing / 2) {
        taken += filt_r.take_each(
            [&](const foresight_msg_FilteredWrench& s) {
              if (s.robot_id != robot) return;
              con[s.seq % kRing] = {s.seq, s.in_contact, true};
              con_ahead = std::max(con_ahead, s.seq);
            },
            kChunk);
      }
      if (!any && first_seen != UINT64_MAX && first_seen > next) next = first_seen;
      for (;;) {
        const size_t i = next % kRing;
        const bool js_ok = js[i].have && js[i].seq == next;
        const bool cmd_ok = cmd[i].have && cmd[i].seq == next;
        const bool con_ok = !use_contact || (con[i].have && con[i].seq == next);
        // Lockstep: the plant's final state (seq = its last_seq) is never integrated, and whether
        // the controller answers it is a race: step k is used only once step k + 1 has arrived or
        // the plant has finished after it, so the estimate does not depend on that race.
        bool settled = true;
        if (lockstep && js_ok && cmd_ok) {
          const size_t n1 = (next + 1) % kRing;
          settled = (js[n1].have && js[n1].seq == next + 1) ||
                    (node.state_of("plant") == LifeState::kFinished && next < node.last_seq_of("plant"));
        }
        if (!js_ok || !cmd_ok || (lockstep && !con_ok) || !settled) {
          if (!lockstep) {
            // Real time: go on from the newest step with both state and command.
            uint64_t newest = next;
            bool found = false;
            for (size_t j = 0; j < js.size(); ++j)
              if (js[j].have && cmd[j].have && js[j].seq == cmd[j].seq && js[j].seq > newest) {
                newest = js[j].seq;
                found = true;
              }
            if (found) {
              next = newest;
              continue;
            }
          }
          break;
        }
        if (use_contact && con_ok && con[i].contact) {
          last_contact = next;
          ever_contact = true;
        }
        const bool free = !(use_contact && ever_contact && next < last_contact + after_contact);
        estimator::rls_step(model, &data, {js[i].q[0], js[i].q[1]}, {cmd[i].tau[0], cmd[i].tau[1]}, free);
        if (next % publish_every == 0) publish(next, js[i].stamp_ns);
        js[i].have = cmd[i].have = con[i].have = false;
        last_answered = next;
        any = true;
        ++next;
      }
    } while (taken > 0);
    const LifeState plant_state = node.state_of("plant");
    if (plant_state == LifeState::kFailed) break;
    if (plant_state == LifeState::kFinished && (!any || last_answered + 1 >= node.last_seq_of("plant"))) break;
  }
  if (any) publish(last_answered, 0);
  char msg[200];
  std::snprintf(msg, sizeof msg, "theta %.4g %.4g %.4g %.4g %.4g; %llu updates of %llu steps", data.rls.theta[0],
                data.rls.theta[1], data.rls.theta[2], data.rls.theta[3], data.rls.theta[4],
                static_cast<unsigned long long>(data.rls.updates), static_cast<unsigned long long>(data.steps));
  if (!any && use_contact)
    std::fprintf(stderr,
                 "%s: no step processed: skip_in_contact waits for foresight/filtered_wrench (is a force "
                 "process running?)\n",
                 name.c_str());
  std::fprintf(stderr, "%s: %s\n", name.c_str(), msg);
  node.publish_health(LifeState::kFinished, msg, last_answered);
  return stop_requested() ? 130 : 0;
}

}  // namespace foresight::cmd
