// The NLP process: beside the loop, every nlp.solve_period_s of the run's clock (the JointState
// stamps: sim time in lockstep), solves the full-horizon NLP of eq 5.34-5.36 (mpc/nlp.h) from the
// latest state and reference and publishes the solution. It only reads the loop's topics, through
// best-effort keep-last-1 readers, so a slow solve never holds the lockstep loop back, and it never
// publishes a torque command. Thin: the problem and the solver are in mpc/nlp.cpp.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "commands.h"
#include "cli.h"
#include "controller_config.h"
#include "nlp.h"
#include "runtime.h"

namespace foresight::cmd {

namespace {

// Copies a sequence of doubles into a bounded DDS sequence backed by `buf` (no DDS allocation).
void set_seq(dds_sequence_double* s, std::vector<double>* buf) {
  s->_buffer = buf->data();
  s->_length = static_cast<uint32_t>(buf->size());
  s->_maximum = static_cast<uint32_t>(buf->size());
  s->_release = false;
}

}  // namespace

int nlp(int argc, char** argv) {
  CLI::App app{"Full-horizon NLP (eq 5.34-5.36, Ipopt) out of the loop: joint state, reference and force in; "
               "NlpSolution out every nlp.solve_period_s. Never commands the arm."};
  std::string config_path, name = "nlp";
  bool verbose = false;
  app.add_option("--config", config_path, "ControllerConfig textproto; its nlp block, model and model_environment are used "
                                          "(default: the empi configuration's)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  app.add_flag("--verbose", verbose, "Ipopt's own iteration log on stdout (print_level 5)");
  CLI11_PARSE(app, argc, argv);

  auto cfg = load_config(config_path, default_controller("empi"));
  if (!cfg.model().parameter_file().empty()) {
    // Identified parameters (foresight identify) replace θ, as for the controller.
    config::ModelParams mp = cfg.model();
    mp.clear_theta();
    auto src = merge_file(resolve_path(config_dir(config_path), cfg.model().parameter_file()), &mp);
    if (mp.theta_size() != 5) throw ConfigError(src->file() + ": needs 5 values of theta (got " + std::to_string(mp.theta_size()) + ")");
    *cfg.mutable_model()->mutable_theta() = mp.theta();
  }
  mpc::NlpModel model = mpc::nlp_model(cfg);
  if (model.steps > 400)
    throw ConfigError((config_path.empty() ? std::string("nlp") : config_path) + ": nlp.horizon_s / nlp.step_s = " +
                      std::to_string(model.steps) + " steps, more than the 400 NlpSolution carries");
  if (verbose) model.print_level = 5;
  const double period_s = cfg.nlp().solve_period_s() > 0 ? cfg.nlp().solve_period_s() : 0.05;
  mpc::NlpSolver solver(model);

  Node node(name, cfg.runtime(), cfg.dds());
  const auto& p = node.participant();
  // Latest value only, best effort: the loop's reliable writers never wait for this reader.
  dds::Reader<foresight_msg_JointState> js_r(p, dds::Profile::kBestEffort);
  dds::Reader<foresight_msg_Reference> ref_r(p, dds::Profile::kBestEffort);
  dds::Reader<foresight_msg_FilteredWrench> filt_r(p, dds::Profile::kBestEffort);
  dds::Writer<foresight_msg_NlpSolution> sol_w(p);
  dds::WaitSet ws(p);
  ws.attach(js_r);
  ws.attach(node.health_reader());
  StopWake wake(&ws);

  const uint32_t robot = node.robot_id();
  foresight_msg_JointState js{};
  bool have_js = false;
  std::vector<mpc::RefSample> ref(1024);
  int ref_n = 0;
  double ref_period_s = 0.0;
  int64_t ref_stamp_ns = 0;
  foresight_msg_FilteredWrench wr{};
  bool have_wr = false;

  const size_t n = static_cast<size_t>(model.steps);
  std::vector<double> tau1(n), tau2(n), tip_x(n), tip_y(n), force(n);
  foresight_msg_NlpSolution sol{};
  sol.robot_id = robot;
  sol.step_s = model.step_s;

  node.publish_health(LifeState::kReady);
  uint64_t solves = 0;
  int64_t next_ns = INT64_MIN, prev_ns = 0;
  bool any = false;
  while (!stop_requested()) {
    ws.wait(DDS_MSECS(500));
    js_r.take_each([&](const foresight_msg_JointState& s) {
      if (!accept_joint_state(node, s)) return;
      if (!have_js || s.seq >= js.seq) js = s;
      have_js = true;
    });
    ref_r.take_each([&](const foresight_msg_Reference& s) {
      if (s.robot_id != robot || s.horizon._length == 0) return;
      const int m = static_cast<int>(std::min<uint32_t>(s.horizon._length, 1024));
      for (int i = 0; i < m; ++i) {
        const auto& h = s.horizon._buffer[i];
        ref[static_cast<size_t>(i)].pos_m = {h.pos_m[0], h.pos_m[1]};
        ref[static_cast<size_t>(i)].vel_m_s = {h.vel_m_s[0], h.vel_m_s[1]};
        ref[static_cast<size_t>(i)].force_n = h.force_n;
      }
      ref_n = m;
      ref_period_s = s.sample_period_s;
      ref_stamp_ns = s.stamp_ns;
    });
    filt_r.take_each([&](const foresight_msg_FilteredWrench& s) {
      if (s.robot_id != robot || any_non_finite(s.force_n, 2)) return;
      wr = s;
      have_wr = true;
    });
    if (have_js && ref_n > 0 && js.stamp_ns >= next_ns) {
      mpc::ControllerInput in;
      in.t_s = static_cast<double>(js.stamp_ns) * 1e-9;
      in.q_rad = {js.q_rad[0], js.q_rad[1]};
      in.qd_rad_s = {js.qd_rad_s[0], js.qd_rad_s[1]};
      if (have_wr) {  // carried for completeness; the NLP's force is its own prediction
        in.force_n = {wr.force_n[0], wr.force_n[1]};
        in.force_valid = true;
        in.in_contact = wr.in_contact;
      }
      in.ref = ref.data();
      in.ref_count = ref_n;
      in.ref_period_s = ref_period_s;
      // The reference may be a step or two older than the state: read it that much further ahead.
      const double ref_offset_s = std::max(0.0, static_cast<double>(js.stamp_ns - ref_stamp_ns) * 1e-9);
      const mpc::NlpProblem prob = mpc::nlp_problem(model, in, ref_offset_s);
      const int shift = any ? static_cast<int>(std::lround(static_cast<double>(js.stamp_ns - prev_ns) * 1e-9 / model.step_s)) : 0;
      const int64_t t0 = steady_now_ns();
      const mpc::NlpResult r = solver.solve(prob, shift);
      const int64_t t1 = steady_now_ns();
      for (size_t k = 0; k < n; ++k) {
        tau1[k] = r.tau_nm[k][0];
        tau2[k] = r.tau_nm[k][1];
        tip_x[k] = r.predicted.tip_m[k][0];
        tip_y[k] = r.predicted.tip_m[k][1];
        force[k] = r.predicted.force_n[k];
      }
      set_seq(&sol.tau1_nm, &tau1);
      set_seq(&sol.tau2_nm, &tau2);
      set_seq(&sol.tip_x_m, &tip_x);
      set_seq(&sol.tip_y_m, &tip_y);
      set_seq(&sol.force_n, &force);
      sol.seq = solves;
      sol.stamp_ns = js.stamp_ns;
      sol.state_seq = js.seq;
      sol.cost = r.cost;
      sol.iterations = r.iterations;
      sol.status = static_cast<uint8_t>(r.status);
      sol.ipopt_code = r.ipopt_code;
      sol.solve_us = static_cast<double>(t1 - t0) * 1e-3;
      sol_w.write(sol);
      if (r.status == mpc::NlpStatus::kFailure) {
        ++node.counters().rejected;
        std::fprintf(stderr, "%s: solve %llu at t = %.3f s failed: %s\n", name.c_str(),
                     static_cast<unsigned long long>(solves), in.t_s, r.ipopt_status.c_str());
      }
      ++solves;
      any = true;
      prev_ns = js.stamp_ns;
      next_ns = js.stamp_ns + static_cast<int64_t>(std::llround(period_s * 1e9));
    }
    const LifeState plant_state = node.state_of("plant");
    if (plant_state == LifeState::kFailed || plant_state == LifeState::kFinished) break;
  }
  node.publish_health(LifeState::kFinished, std::to_string(solves) + " solves", solves > 0 ? solves - 1 : 0);
  return stop_requested() ? 130 : 0;
}

}  // namespace foresight::cmd
