#include "run_monitor.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <atomic>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>
#include <tuple>
#include <signal.h>
#include <unistd.h>

#include "component_kinds.h"
#include "launch_config.h"
#include "progress.h"
#include "realtime.h"
#include "recording/recording_tools.h"
#include "run_end.h"
#include "run_report.h"
#include "runtime.h"
#include "series.h"

namespace foresight {

namespace fs = std::filesystem;

namespace {

// How often the monitor drains its readers (only Health wakes it sooner).
constexpr int64_t kDrainPeriod = DDS_MSECS(10);

// One arm as the monitor sees it while the run goes: its series, commands and estimate, from the
// samples of its robot id.
struct ArmWatch {
  explicit ArmWatch(SeriesBuilder::TipOf tip) : sb(std::move(tip)) {}
  ArmSeen seen;
  fs::path dir;  // its files: the run's folder for one arm, DIR/armR for several
  SeriesBuilder sb;
  std::ofstream cmds;
};

// Whether it publishes Health (the emulator talks UDP only).
bool has_health(const std::string& kind) {
  const ComponentKind* k = find_component_kind(kind);
  return !k || k->has_health;
}

void write_text(const fs::path& p, const std::string& text) { write_run_file(p, text); }

}  // namespace

std::string run_failure(const RunWatch& w) {
  if (!w.process_failure.empty() && (w.first_failure.empty() || w.process_failed_first)) return w.process_failure;
  return w.first_failure;
}

RunWatch launch_and_watch(const RunPlan& plan, const RunOptions& o, const fs::path& dir, bool* started) {
  const uint32_t n_arms = o.arms;
  const config::LaunchFile& launch = plan.launch;
  // The monitor joins the run as a component of every arm: each plant waits for it, so it misses nothing.
  Node mon(kMonitorIdentity, plan.plant.runtime(), plan.dds);
  std::vector<uint32_t> robots;
  for (uint32_t r = 1; r <= n_arms; ++r) robots.push_back(r);
  mon.serve_robots(robots);
  const auto& p = mon.participant();
  dds::Reader<foresight_msg_PlantTruth> tr_r(p);
  dds::Reader<foresight_msg_Reference> ref_r(p);
  dds::Reader<foresight_msg_ControllerStatus> st_r(p);
  dds::Reader<foresight_msg_JointTorqueCommand> cmd_r(p);
  dds::Reader<foresight_msg_ParameterEstimate> est_r(p);
  // Without truth (the gateway), the series comes from the measured joints and force; with it,
  // those readers would only cost every step two more datagrams and wakeups.
  std::optional<dds::Reader<foresight_msg_JointState>> js_r;
  std::optional<dds::Reader<foresight_msg_RawWrench>> raw_r;
  std::optional<dds::Reader<foresight_msg_FilteredWrench>> filt_r;  // measured force: filtered, else raw
  if (!plan.truth) {
    js_r.emplace(p);
    raw_r.emplace(p);
    if (o.with_estimators) filt_r.emplace(p);
  }
  // Its one-writer checks run when a reader's matched writers change.
  std::atomic<bool> cmd_changed{false}, tr_changed{false}, ref_changed{false};
  cmd_r.watch_writers(&cmd_changed);
  tr_r.watch_writers(&tr_changed);
  ref_r.watch_writers(&ref_changed);
  // Only Health wakes the monitor; it drains its data readers every kDrainPeriod instead of
  // waking for each of the ~7 samples a step brings (it is off the loop's critical path, and
  // the readers keep every sample; docs/design.md §1.5).
  dds::WaitSet ws(p);
  ws.attach(mon.health_reader());
  StopWake wake(&ws);

  const SeriesBuilder::TipOf tip = rec::arm_tip(plan.plant.arm());
  std::vector<std::unique_ptr<ArmWatch>> arms;
  for (uint32_t r = 1; r <= n_arms; ++r) {
    arms.push_back(std::make_unique<ArmWatch>(tip));
    ArmWatch& a = *arms.back();
    // The plant's actuator limits: torque_limit_steps counts commands at them (as the recording's measures do).
    if (plan.plant.actuators().limit_nm_size() == 2)
      a.sb.set_torque_limits(plan.plant.actuators().limit_nm(0), plan.plant.actuators().limit_nm(1));
    a.seen.robot_id = r;
    a.dir = dir / plan.arm_dirs[r - 1];
    fs::remove(a.dir / "latency.json");
    a.cmds.open(a.dir / "commands.csv");
    a.cmds << kCommandsCsvHeader;
  }
  // The arm a sample belongs to; nullptr for a robot id that is no arm of this run (ignored).
  auto arm_of = [&](uint32_t robot) -> ArmWatch* {
    return robot >= 1 && robot <= n_arms ? arms[robot - 1].get() : nullptr;
  };

  ProcessGroup group(launch_env(plan.dds));
  *started = true;
  // Until the run ends and says otherwise, the folder says it is not complete (even if killed).
  write_text(dir / "measures.json", "{\n  \"complete\": false,\n  \"reason\": \"the run was killed before it ended\"\n}\n");
  auto start = [&](ChildSpec spec) {
    if (std::any_of(spec.kinds.begin(), spec.kinds.end(), is_plant_kind))
      spec.argv.insert(spec.argv.end(), {"--wait-for", kMonitorIdentity});  // discovery of the monitor
    group.start(spec);
  };
  const std::vector<ChildSpec> processes = processes_for(launch, dir.string());
  if (n_arms == 1) {
    for (const auto& s : processes) start(s);
  } else {
    // Several arms start one after another, each once the previous one's processes are READY, so
    // that discovery meets a few new participants at a time: 81 processes started at once on 2
    // cores left writers blocked (dds_write timed out) on readers that had not yet discovered them.
    for (const auto& s : processes)
      if (s.name.find('@') == std::string::npos) start(s);  // the recorder
    dds::WaitSet ready_ws(p);
    ready_ws.attach(mon.health_reader());
    StopWake ready_wake(&ready_ws);
    for (uint32_t r = 1; r <= n_arms && !stop_requested(); ++r) {
      const std::string tag = "@" + std::to_string(r);
      std::vector<std::string> roles;
      for (const auto& s : processes) {
        if (s.name.size() <= tag.size() || s.name.compare(s.name.size() - tag.size(), tag.size(), tag) != 0) continue;
        start(s);
        for (size_t i = 0; i < s.members.size(); ++i)
          if (has_health(s.kinds[i])) roles.push_back(s.members[i].substr(0, s.members[i].size() - tag.size()));
      }
      const int64_t until = steady_now_ns() + static_cast<int64_t>(plan.plant.runtime().start_timeout_s() * 1e9);
      auto all_ready = [&] {
        for (const auto& role : roles)
          if (mon.state_of(role, r) < LifeState::kReady) return false;
        return true;
      };
      while (r < n_arms && !all_ready() && steady_now_ns() < until && !stop_requested()) ready_ws.wait(DDS_MSECS(50));
    }
  }
  // Every plant waits for the monitor: with several arms, they all take their first step together.
  mon.publish_health(LifeState::kReady);

  RunWatch w;
  std::atomic<bool> group_done{false};
  int64_t health_failure_ns = 0;  // when the monitor first saw a Health FAILED (steady clock)
  const uint64_t total = plan.steps;
  auto on_command = [&](const foresight_msg_JointTorqueCommand& s) {
    ArmWatch* a = arm_of(s.robot_id);
    if (!a) return;
    a->sb.on_command(s);
    // An answer to the plant's final state moves nothing; whether it is sent at all is a race.
    if (s.seq >= total) return;
    char line[128];
    command_csv_line(s, line);
    a->cmds << line;  // hex floats: the exact bits, for bit-identical comparisons
    ++a->seen.commands;
  };
  auto on_estimate = [&](const foresight_msg_ParameterEstimate& e) {
    ArmWatch* a = arm_of(e.robot_id);
    if (!a) return;
    a->seen.has_estimate = true;
    std::copy_n(e.theta, 5, a->seen.theta);
    std::copy_n(e.covariance, 25, a->seen.covariance);
    a->seen.estimate_updates = e.updates;
  };
  // The rate comes from the plant's own write times (the samples' source timestamps), not from
  // when the monitor took them: a monitor behind many arms takes in bursts.
  auto on_truth = [&](const foresight_msg_PlantTruth& s, const dds_sample_info_t& info) {
    ArmWatch* a = arm_of(s.robot_id);
    if (!a || !info.valid_data) return;
    a->sb.on_truth(s);
    ArmSeen& seen = a->seen;
    seen.truth_seen = std::max(seen.truth_seen, s.seq);
    seen.first_ns = seen.first_ns == 0 ? info.source_timestamp : std::min(seen.first_ns, info.source_timestamp);
    seen.last_ns = std::max(seen.last_ns, info.source_timestamp);
  };
  auto drain = [&] {
    tr_r.take_each_with_info(on_truth);
    ref_r.take_each([&](const foresight_msg_Reference& s) { if (ArmWatch* a = arm_of(s.robot_id)) a->sb.on_reference(s); });
    st_r.take_each([&](const foresight_msg_ControllerStatus& s) { if (ArmWatch* a = arm_of(s.robot_id)) a->sb.on_status(s); });
    if (js_r) js_r->take_each([&](const foresight_msg_JointState& s) { if (ArmWatch* a = arm_of(s.robot_id)) a->sb.on_joint_state(s); });
    if (raw_r) raw_r->take_each([&](const foresight_msg_RawWrench& s) { if (ArmWatch* a = arm_of(s.robot_id)) a->sb.on_raw_wrench(s); });
    if (filt_r) filt_r->take_each([&](const foresight_msg_FilteredWrench& s) { if (ArmWatch* a = arm_of(s.robot_id)) a->sb.on_filtered_wrench(s); });
    cmd_r.take_each(on_command);
    est_r.take_each(on_estimate);
  };
  std::thread watcher([&] {
    Progress bar("run " + o.controller + (n_arms > 1 ? " x" + std::to_string(n_arms) + " arms" : ""),
                 static_cast<double>(total * n_arms), o.progress);
    while (!group_done.load() && !stop_requested()) {
      ws.wait(kDrainPeriod);
      drain();
      mon.drain_health();
      if (health_failure_ns == 0 && !mon.first_failure().empty()) health_failure_ns = steady_now_ns();
      // A second controller, plant or planner of an arm on the domain corrupts the run: stop it at
      // once. (The components check their own inputs too; this covers the topics the monitor reads.)
      for (auto [reader, changed, topic] : {std::tuple{cmd_r.get(), &cmd_changed, "foresight/joint_torque_command"},
                                            std::tuple{tr_r.get(), &tr_changed, "foresight/plant_truth"},
                                            std::tuple{ref_r.get(), &ref_changed, "foresight/reference"}}) {
        if (!changed->exchange(false) || !w.conflict.empty()) continue;
        for (uint32_t r = 1; r <= n_arms && w.conflict.empty(); ++r) {
          const std::string why = dds::second_writer(reader, topic, r);
          if (why.empty()) continue;
          w.conflict = why;
          std::fprintf(stderr, "foresight run: %s; stopping the run\n", why.c_str());
          kill(getpid(), SIGTERM);  // the launcher stops every component on a stop request
        }
      }
      if (!w.conflict.empty()) break;
      uint64_t seen = 0;
      bool any_failed = false, all_over = true;
      for (auto& a : arms) {
        seen += a->seen.truth_seen;
        // The arm's run is over when its plant's last step is in and the controller has published
        // its last status; with the RLS running, its final estimate (written before its FINISHED) is
        // part of the run.
        const uint32_t r = a->seen.robot_id;
        const LifeState plant = mon.state_of("plant", r);
        const bool through_last = a->seen.truth_seen >= mon.last_seq_of("plant", r);
        const LifeState awaited[] = {mon.state_of("controller", r),
                                     plan.with_rls ? mon.state_of("rls", r) : LifeState::kFinished};
        const RunEnd end = run_end(plant, through_last, awaited);
        any_failed = any_failed || end == RunEnd::kPlantFailed;
        all_over = all_over && end == RunEnd::kOver;
      }
      bar.update(static_cast<double>(seen));
      if (any_failed || all_over) break;
    }
    // Samples written just before a FINISHED may still be in flight on other writers.
    for (int i = 0; i < 3; ++i) {
      ws.wait(DDS_MSECS(50));
      drain();
    }
    bar.finish();
    mon.publish_health(LifeState::kFinished);
  });
  w.ok = group.wait_all(launch.timeout_s());
  group_done.store(true);
  watcher.join();

  w.processes = group.results();
  w.first_failure = mon.first_failure();
  w.process_failure = group.failure();
  // A Health FAILED seen only after the group began stopping everyone may be a consequence of the
  // stop (a plant stopped while it waited); one of the failed process itself is its own reason.
  if (!w.process_failure.empty()) {
    const std::string name = w.process_failure.substr(0, w.process_failure.find(' '));
    const size_t at = name.find('@');
    const std::string own = at == std::string::npos ? name + " failed:" : name.substr(0, at) + " of robot " + name.substr(at + 1) + " failed:";
    const bool same = w.first_failure.rfind(own, 0) == 0;
    w.process_failed_first = !same && (health_failure_ns == 0 || health_failure_ns > group.failure_ns());
  }
  w.deadline_misses = mon.deadline_misses_seen();
  for (auto& a : arms) {
    a->cmds.close();
    if (a->cmds.fail() && w.write_error.empty())
      w.write_error = (a->dir / "commands.csv").string() + ": cannot be written (" +
                      (errno ? std::string(std::strerror(errno)) : std::string("write failed")) + ")" +
                      (errno == ENOSPC ? ": the disk is full; free space or choose another --out" : "");
    a->seen.series = a->sb.series();
    a->seen.deadline_misses = mon.deadline_misses_seen(a->seen.robot_id);
    w.arms.push_back(std::move(a->seen));
  }
  return w;
}

}  // namespace foresight
