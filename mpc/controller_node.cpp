// The controller process: for every step k, once the joint state, the reference (and the force, and
// in lockstep all of seq k) are in, runs the configured controller and publishes the command and
// its status. Thin: the control laws are in mpc/.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "commands.h"
#include "cli.h"
#include "controller_config.h"
#include "controller.h"
#include "runtime.h"

namespace foresight::cmd {

namespace {

// Latest sample of one input stream, copied out of the DDS loan.
template <typename T>
struct Latest {
  T v{};
  bool have = false;
};

}  // namespace

int controller(int argc, char** argv) {
  CLI::App app{"Controller process: joint state, reference and force in; joint torque command and status out."};
  std::string config_path, name = "controller", kind;
  app.add_option("--config", config_path, "ControllerConfig textproto (default: stiffness, thesis model)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  app.add_option("--kind", kind, "override the configuration's controller kind");
  CLI11_PARSE(app, argc, argv);

  config::ControllerConfig dflt = default_controller();
  if (!kind.empty()) dflt.set_kind(kind);
  auto cfg = load_config(config_path, dflt);
  if (!kind.empty()) cfg.set_kind(kind);
  if (!cfg.model().parameter_file().empty()) {
    // Identified parameters (foresight identify) replace θ.
    config::ModelParams mp = cfg.model();
    mp.clear_theta();
    auto src = merge_file(resolve_path(config_dir(config_path), cfg.model().parameter_file()), &mp);
    if (mp.theta_size() != 5) throw ConfigError(src->file() + ": needs 5 values of theta (got " + std::to_string(mp.theta_size()) + ")");
    *cfg.mutable_model()->mutable_theta() = mp.theta();
  }
  auto ctrl = mpc::make_controller(cfg);

  Node node(name, cfg.runtime(), cfg.dds());
  const auto& p = node.participant();
  dds::Reader<foresight_msg_JointState> js_r(p);
  dds::Reader<foresight_msg_Reference> ref_r(p);
  dds::Reader<foresight_msg_RawWrench> raw_r(p);
  dds::Reader<foresight_msg_FilteredWrench> filt_r(p);
  dds::Reader<foresight_msg_ParameterEstimate> est_r(p);
  dds::Writer<foresight_msg_JointTorqueCommand> cmd_w(p);
  dds::Writer<foresight_msg_ControllerStatus> st_w(p);
  dds::WaitSet ws(p);
  ws.attach(js_r);
  ws.attach(ref_r);
  if (cfg.use_filtered_force()) ws.attach(filt_r); else ws.attach(raw_r);
  if (cfg.model().use_live_estimate()) ws.attach(est_r);
  ws.attach(node.health_reader());
  StopWake wake(&ws);

  const bool lockstep = cfg.runtime().clock() == config::LOCKSTEP;
  const uint32_t robot = node.robot_id();
  // Inputs are keyed by step so that in lockstep step k uses exactly the samples of step k.
  constexpr int kRing = 64;
  Latest<foresight_msg_JointState> js[kRing];
  struct Wrench { uint64_t seq; double f[2]; bool in_contact, event; double onset[2]; bool have; };
  Wrench wr[kRing] = {};
  struct RefSlot { uint64_t seq; bool have; bool ready; int n; double period_s; };
  // Reference samples are large: one slot per ring entry, copied in place.
  std::vector<std::vector<mpc::RefSample>> ref_ring(kRing, std::vector<mpc::RefSample>(1024));
  RefSlot rs[kRing] = {};
  std::vector<mpc::RefSample> last_ref(1024);
  int last_ref_n = 0;
  double last_ref_period_s = 0.0;
  uint64_t next = 0;
  mpc::ControllerOutput out;
  foresight_msg_JointTorqueCommand cmd{};
  foresight_msg_ControllerStatus st{};
  cmd.robot_id = st.robot_id = robot;
  std::strncpy(st.controller, cfg.kind().c_str(), sizeof st.controller - 1);

  node.publish_health(LifeState::kReady);
  uint64_t last_answered = 0;
  bool any = false;
  while (!stop_requested()) {
    ws.wait(DDS_MSECS(500));
    js_r.take_each([&](const foresight_msg_JointState& s) {
      if (!accept_joint_state(node, s)) return;
      js[s.seq % kRing] = {s, true};
    });
    ref_r.take_each([&](const foresight_msg_Reference& s) {
      if (s.robot_id != robot) return;
      RefSlot& slot = rs[s.seq % kRing];
      auto& buf = ref_ring[s.seq % kRing];
      const int n = static_cast<int>(std::min<uint32_t>(s.horizon._length, 1024));
      for (int i = 0; i < n; ++i) {
        const auto& h = s.horizon._buffer[i];
        buf[static_cast<size_t>(i)].pos_m = {h.pos_m[0], h.pos_m[1]};
        buf[static_cast<size_t>(i)].vel_m_s = {h.vel_m_s[0], h.vel_m_s[1]};
        buf[static_cast<size_t>(i)].force_n = h.force_n;
      }
      slot = {s.seq, true, n > 0, n, s.sample_period_s};
    });
    auto on_wrench = [&](uint64_t seq, const double* f, bool c, bool e, const double* onset) {
      if (any_non_finite(f, 2)) {
        ++node.counters().rejected;
        std::fprintf(stderr, "%s: wrench seq %llu has a non-finite force; refused\n", name.c_str(),
                     static_cast<unsigned long long>(seq));
        return;
      }
      wr[seq % kRing] = {seq, {f[0], f[1]}, c, e, {onset[0], onset[1]}, true};
    };
    if (cfg.use_filtered_force()) {
      filt_r.take_each([&](const foresight_msg_FilteredWrench& s) {
        if (s.robot_id == robot) on_wrench(s.seq, s.force_n, s.in_contact, s.contact_event, s.onset_tip_m);
      });
    } else {
      const double zero[2] = {0, 0};
      raw_r.take_each([&](const foresight_msg_RawWrench& s) {
        if (s.robot_id == robot) on_wrench(s.seq, s.force_n, false, false, zero);
      });
    }
    if (cfg.model().use_live_estimate()) {
      est_r.take_each([&](const foresight_msg_ParameterEstimate& e) {
        if (e.robot_id == robot && !any_non_finite(e.theta, 5)) ctrl->set_parameters(e.theta);
      });
    }
    // Answer every step whose inputs are complete, in order.
    for (;;) {
      const int i = static_cast<int>(next % kRing);
      if (!js[i].have || js[i].v.seq != next) {
        if (!lockstep) {
          // Real time: skip ahead to the newest state.
          uint64_t newest = next;
          bool found = false;
          for (int j = 0; j < kRing; ++j)
            if (js[j].have && js[j].v.seq >= newest) { newest = js[j].v.seq; found = true; }
          if (found && newest != next) { next = newest; continue; }
        }
        break;
      }
      const bool ref_ok = rs[i].have && rs[i].seq == next && rs[i].ready;
      const bool wr_ok = wr[i].have && wr[i].seq == next;
      if (lockstep && (!ref_ok || !wr_ok)) break;
      mpc::ControllerInput in;
      in.t_s = static_cast<double>(js[i].v.stamp_ns) * 1e-9;
      in.q_rad = {js[i].v.q_rad[0], js[i].v.q_rad[1]};
      in.qd_rad_s = {js[i].v.qd_rad_s[0], js[i].v.qd_rad_s[1]};
      if (wr_ok) {
        in.force_n = {wr[i].f[0], wr[i].f[1]};
        in.force_valid = true;
        in.in_contact = wr[i].in_contact;
        in.contact_event = wr[i].event;
        in.onset_tip_m = {wr[i].onset[0], wr[i].onset[1]};
      }
      if (ref_ok) {
        in.ref = ref_ring[static_cast<size_t>(i)].data();
        in.ref_count = rs[i].n;
        in.ref_period_s = rs[i].period_s;
        // Kept for real time, where a step's reference may come after its state.
        std::copy_n(ref_ring[static_cast<size_t>(i)].begin(), rs[i].n, last_ref.begin());
        last_ref_n = rs[i].n;
        last_ref_period_s = rs[i].period_s;
      } else if (last_ref_n > 0) {
        in.ref = last_ref.data();
        in.ref_count = last_ref_n;
        in.ref_period_s = last_ref_period_s;
      } else {
        break;  // no reference yet: nothing sensible to command
      }
      // Compute time is measured for the run's measures only; it never feeds the command.
      const int64_t t0 = steady_now_ns();
      ctrl->step(in, &out);
      const int64_t t1 = steady_now_ns();
      if (any_non_finite(out.tau_nm.data(), 2)) {
        ++node.counters().rejected;
        std::fprintf(stderr, "%s: controller %s produced a non-finite torque at step %llu; sending zero\n",
                     name.c_str(), cfg.kind().c_str(), static_cast<unsigned long long>(next));
        out.tau_nm.setZero();
      }
      cmd.seq = st.seq = next;
      cmd.stamp_ns = st.stamp_ns = js[i].v.stamp_ns;
      cmd.tau_nm[0] = st.tau_nm[0] = out.tau_nm[0];
      cmd.tau_nm[1] = st.tau_nm[1] = out.tau_nm[1];
      st.cost = out.cost;
      st.iterations = out.iterations;
      st.compute_s = static_cast<double>(t1 - t0) * 1e-9;
      st.lambda = out.lambda;
      st.wall_x_m = out.wall_x_m;
      cmd_w.write(cmd);
      st_w.write(st);
      node.counters().clamped = out.clamped;
      js[i].have = false;
      rs[i].have = false;
      wr[i].have = false;
      last_answered = next;
      any = true;
      ++next;
    }
    const LifeState plant_state = node.state_of("plant");
    if (plant_state == LifeState::kFailed) break;
    if (plant_state == LifeState::kFinished && (!any || last_answered + 1 >= node.last_seq_of("plant"))) break;
  }
  node.publish_health(LifeState::kFinished, "", last_answered);
  return stop_requested() ? 130 : 0;
}

}  // namespace foresight::cmd
