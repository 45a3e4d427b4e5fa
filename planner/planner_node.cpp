// The planner process: on every JointState of step k, publishes the Reference of step k with its
// future samples. Thin: the trajectory is planner/trajectory.h.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstring>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "excitation.h"
#include "planner_config.h"
#include "runtime.h"
#include "trajectory.h"

namespace foresight::cmd {

int planner(int argc, char** argv) {
  CLI::App app{"Reference trajectory process: publishes foresight/reference for every joint state step."};
  std::string config_path, name = "planner";
  app.add_option("--config", config_path, "PlannerConfig textproto (default: the thesis scenario)");
  app.add_option("--name", name, "component name (Health key, log prefix)");
  CLI11_PARSE(app, argc, argv);

  auto cfg = load_config(config_path, default_planner());
  config::Scenario scenario = cfg.scenario();
  if (!cfg.scenario_file().empty()) {
    scenario = load_config(resolve_path(config_dir(config_path), cfg.scenario_file()), thesis_scenario());
  }
  const planner::Trajectory traj(scenario);
  const int n = static_cast<int>(cfg.horizon_samples());
  // Identification (thesis §6.2.2): a seeded random reference instead of the scenario, one sample per
  // step in step order, so a lockstep run is repeatable.
  const bool excite = cfg.excitation().enabled();
  const planner::ExcitationModel exm =
      planner::make_excitation_model(excite ? cfg.excitation() : planner::default_excitation(),
                                       cfg.runtime().control_period_s());
  planner::ExcitationData exd;
  planner::reset(exm, &exd);

  Node node(name, cfg.runtime(), cfg.dds());
  dds::Reader<foresight_msg_JointState> js_r(node.participant());
  dds::Writer<foresight_msg_Reference> ref_w(node.participant());
  dds::WaitSet ws(node.participant());
  ws.attach(js_r);
  ws.attach(node.health_reader());
  StopWake wake(&ws);

  std::vector<planner::RefSample> samples(static_cast<size_t>(n));
  std::vector<foresight_msg_ReferenceSample> wire(static_cast<size_t>(n));
  foresight_msg_Reference ref;
  std::memset(&ref, 0, sizeof ref);
  ref.robot_id = node.robot_id();
  ref.sample_period_s = cfg.sample_period_s();
  ref.horizon._maximum = static_cast<uint32_t>(n);
  ref.horizon._length = static_cast<uint32_t>(n);
  ref.horizon._buffer = wire.data();
  ref.horizon._release = false;

  node.publish_health(LifeState::kReady);
  uint64_t last_seq = 0;
  bool any = false;
  while (!stop_requested()) {
    ws.wait(DDS_MSECS(500));
    js_r.take_each([&](const foresight_msg_JointState& js) {
      if (js.robot_id != node.robot_id()) return;
      const double t_s = static_cast<double>(js.stamp_ns) * 1e-9;
      if (excite) {
        // The future of a random reference is unknown: it is extrapolated at constant velocity.
        const planner::ExcitationSample e = planner::excitation_step(exm, &exd);
        for (int i = 0; i < n; ++i) {
          auto& r = samples[static_cast<size_t>(i)];
          r.pos_m = e.pos_m + e.vel_m_s * (i * cfg.sample_period_s());
          r.vel_m_s = e.vel_m_s;
          r.force_n = 0.0;
        }
      } else {
        traj.sample(t_s, cfg.sample_period_s(), n, samples.data());
      }
      for (int i = 0; i < n; ++i) {
        auto& w = wire[static_cast<size_t>(i)];
        const auto& s = samples[static_cast<size_t>(i)];
        w.pos_m[0] = s.pos_m[0];
        w.pos_m[1] = s.pos_m[1];
        w.vel_m_s[0] = s.vel_m_s[0];
        w.vel_m_s[1] = s.vel_m_s[1];
        w.force_n = s.force_n;
      }
      ref.seq = js.seq;
      ref.stamp_ns = js.stamp_ns;
      ref.contact_expected = !excite && traj.contact_expected(t_s);
      ref_w.write(ref);
      last_seq = js.seq;
      any = true;
    });
    // The run ends when the plant has finished and its last step has been answered.
    if (node.state_of("plant") >= LifeState::kFinished && any && last_seq >= node.last_seq_of("plant")) break;
    if (node.state_of("plant") == LifeState::kFailed) break;
  }
  node.publish_health(LifeState::kFinished, "", last_seq);
  return stop_requested() ? 130 : 0;
}

}  // namespace foresight::cmd
