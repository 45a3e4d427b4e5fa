#include "plant_driver.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <exception>
#include <memory>
#include <optional>

#include "composed.h"
#include "driver.h"
#include "realtime.h"
#include "runtime.h"

namespace foresight {

int run_plant(PlantInterface& plant, const config::RuntimeConfig& rt, const config::DdsConfig& dds,
              const PlantDriverOptions& o) {
  apply_realtime_from_env(o.name);  // before the participant: its threads inherit the settings
  Node node(o.name, rt, dds);
  dds::WaitSet ws(node.participant());
  PlantPorts ports(o.name, rt.robot_id(), plant.has_truth());
  DdsBinder binder(node.participant(), ws, o.name, rt.robot_id());
  // Composed members: their ports join the plant's (outputs first, so that an input knows whether
  // its topic is written in the process), each with a Health of its own.
  ComposedBinder composed(binder);
  Binder& bind = o.members.empty() ? static_cast<Binder&>(binder) : composed;
  for (OutputBase* out : ports.outputs()) out->bind_to(bind);
  for (const auto& m : o.members)
    for (OutputBase* out : m.component->outputs()) out->bind_to(bind);
  for (InputBase* in : ports.inputs()) in->bind_to(bind);
  for (const auto& m : o.members)
    for (InputBase* in : m.component->inputs()) in->bind_to(bind);
  std::vector<std::unique_ptr<Node>> member_nodes;
  std::vector<std::unique_ptr<StepEngine>> engines;
  for (const auto& m : o.members) {
    member_nodes.push_back(std::make_unique<Node>(m.component->name(), m.runtime, m.dds));
    const bool member_lockstep = m.runtime.clock() == config::LOCKSTEP && !m.component->out_of_loop();
    engines.push_back(std::make_unique<StepEngine>(*m.component, member_lockstep, &steady_now_ns));
    m.component->start();
    member_nodes.back()->publish_health(LifeState::kReady);
  }
  StopWake wake(&ws);
  node.publish_health(LifeState::kReady);

  const int64_t wait_from_ns = steady_now_ns();
  if (!node.wait_ready(o.wait_for, rt.start_timeout_s())) {
    const double waited_s = 1e-9 * static_cast<double>(steady_now_ns() - wait_from_ns);
    std::string missing;
    for (const auto& c : o.wait_for)
      if (node.state_of(c) < LifeState::kReady) missing += " " + c;
    // Stopped while it waited (another component failed, Ctrl-C): said so, not taken for a timeout.
    char why[512];
    if (stop_requested())
      std::snprintf(why, sizeof why, "stopped after %.1f s, before its first step (still waiting for:%s)", waited_s,
                    missing.empty() ? " nothing" : missing.c_str());
    else
      std::snprintf(why, sizeof why, "components not ready after %.1f s:%s", waited_s, missing.c_str());
    node.publish_health(LifeState::kFailed, why);
    std::fprintf(stderr, "%s: %s\n", o.name.c_str(), why);
    return 1;
  }
  // The seam's activate step: a plant that cannot run (a gateway whose robot does not answer) fails
  // the run now, with its reason on Health, before any step.
  try {
    plant.activate();
  } catch (const std::exception& e) {
    node.publish_health(LifeState::kFailed, e.what());
    std::fprintf(stderr, "%s: %s\n", o.name.c_str(), e.what());
    return 1;
  }
  node.publish_health(LifeState::kRunning);

  const double period_s = rt.control_period_s();
  const uint64_t steps = static_cast<uint64_t>(std::llround(rt.duration_s() / period_s));
  const bool lockstep = rt.clock() == config::LOCKSTEP;
  const int64_t step_timeout_ns = static_cast<int64_t>(rt.step_timeout_s() * 1e9);
  const int64_t period_ns = static_cast<int64_t>(period_s * 1e9 + 0.5);
  PeriodClock clock(steady_now_ns(), period_ns);  // real time
  double tau[2] = {0.0, 0.0};
  PlantReading reading;
  uint64_t k = 0;
  std::string why;
  // A composed member that throws fails the process: `failed_member` names it.
  std::string failed_member;
  auto pump = [&] {
    for (bool progress = true; progress && failed_member.empty();) {
      progress = false;
      for (size_t i = 0; i < engines.size(); ++i) {
        try {
          if (engines[i]->run_ready() > 0) progress = true;
        } catch (const std::exception& e) {
          failed_member = o.members[i].component->name();
          why = failed_member + " failed: " + e.what();
          member_nodes[i]->publish_health(LifeState::kFailed, e.what(), engines[i]->last_done());
          return;
        }
      }
    }
  };
  auto take = [&] {
    const int n = binder.poll([](const InputBase&) { return true; }, 64);
    if (!engines.empty()) pump();
    return n;
  };
  StepLatency latency(o.name, steps);  // sensor samples out -> command in (reported only, never fed back)
  uint64_t skipped = 0;                // real time: periods passed while the loop itself was not running
  // Real time: the step of the newest command applied, and whether one came this period (else the
  // held one is applied again; before the first, the torque is 0).
  std::optional<uint64_t> applied_seq;
  bool fresh = true;

  for (; k <= steps && !stop_requested(); ++k) {
    binder.report_liveliness();
    // A second controller (or any second writer of an input) would move the arm too: stop.
    if (std::string conflict = binder.writer_conflict(); !conflict.empty()) {
      why = std::move(conflict);
      break;
    }
    if (!lockstep) {
      // Whole periods passed while this process was not scheduled: deadline misses, and the step
      // starts in the current period (a gateway would count catch-up steps toward its watchdog).
      const uint64_t n = clock.catch_up(steady_now_ns());
      node.counters().deadline_misses += n;
      skipped += n;
    }
    plant.read(&reading);
    ports.publish(reading, k, step_stamp_ns(k, period_s));
    latency.sent(k, steady_now_ns(), lockstep ? INT64_MAX : clock.deadline_ns());
    if (k == steps) break;
    if (lockstep) {
      // Wait for the command that answers step k; nothing else moves the plant on.
      const int64_t deadline = steady_now_ns() + step_timeout_ns;
      bool got = false;
      while (!stop_requested()) {
        take();
        if ((got = ports.command_for(k, tau))) break;
        if (!failed_member.empty()) break;
        const int64_t left = deadline - steady_now_ns();
        if (left <= 0) break;
        ws.wait(left);
      }
      if (got) latency.answered(k, steady_now_ns());
      if (!got) {
        if (!stop_requested() && failed_member.empty())
          why = "no command for step " + std::to_string(k) + " within " + std::to_string(rt.step_timeout_s()) + " s";
        break;
      }
    } else {
      // Real time: the command of step k must come before the next tick; else the last is held.
      const int64_t deadline_ns = clock.deadline_ns();
      bool exact = false, any = false, in_time = false;
      uint64_t seq = 0;
      for (;;) {
        take();
        exact = ports.newest_command(k, tau, &any, &seq);
        const int64_t now = steady_now_ns();
        if (any) latency.answered(seq, now);  // a late answer to an earlier step counts too
        const int64_t left = deadline_ns - now;
        in_time = exact && left >= 0;  // taken after the tick (this process ran late): applied, but a miss
        if (exact || left <= 0 || stop_requested() || !failed_member.empty()) break;
        ws.wait(left);
      }
      if (!failed_member.empty()) break;
      if (!in_time) ++node.counters().deadline_misses;
      fresh = !any || !applied_seq || seq > *applied_seq;
      if (any && fresh) applied_seq = seq;
    }
    // The command goes out as soon as it is in (a gateway sends its frame now, not a period late);
    // the next state is read at the next tick.
    if (fresh) plant.write(tau);
    else plant.hold(tau);
    if (!lockstep) {
      clock.next();
      const int64_t left = clock.start_ns() - steady_now_ns();
      if (left > 0) {
        timespec ts{static_cast<time_t>(left / 1000000000), static_cast<long>(left % 1000000000)};
        nanosleep(&ts, nullptr);
      }
    }
    if (plant.failed()) {
      const PlantHealth h = plant.health();
      why = h.message.empty() ? "the plant failed" : h.message;
      break;
    }
  }
  // The members see the plant's final state, as they would in processes of their own; then they end.
  if (failed_member.empty() && !engines.empty()) {
    take();
    for (size_t i = 0; i < o.members.size() && failed_member.empty(); ++i) {
      Component& c = *o.members[i].component;
      c.finish();
      Counters& counters = member_nodes[i]->counters();
      counters = c.counters();
      counters.rejected += engines[i]->rejected();
      std::string msg = c.summary();
      if (!why.empty()) msg += (msg.empty() ? "" : "; ") + std::string("plant failed");
      member_nodes[i]->publish_health(LifeState::kFinished, msg, engines[i]->last_done());
    }
  }
  if (skipped > 0)
    std::fprintf(stderr, "%s: %llu periods passed while the loop itself was not scheduled (counted as deadline misses)\n",
                 o.name.c_str(), static_cast<unsigned long long>(skipped));
  // A run that ends in a safety latch (a gateway's watchdog or emergency stop, never reset) held
  // the arm at zero torque: it did not do its scenario.
  if (why.empty() && !stop_requested()) why = plant.end_fault();
  const PlantHealth h = plant.health();
  node.counters().clamped = h.clamped;
  node.counters().rejected = ports.rejected();
  if (!why.empty()) {
    node.publish_health(LifeState::kFailed, why, k);
    std::fprintf(stderr, "%s: %s\n", o.name.c_str(), why.c_str());
    return 1;
  }
  std::string msg = h.message;
  if (const std::string f = binder.foreign_note(); !f.empty()) {
    std::fprintf(stderr, "%s: %s\n", o.name.c_str(), f.c_str());
    msg += (msg.empty() ? "" : "; ") + f;
  }
  if (const std::string l = binder.liveliness_note(); !l.empty()) msg += (msg.empty() ? "" : "; ") + l;  // Health only
  node.publish_health(LifeState::kFinished, msg, k);
  return stop_requested() ? 130 : 0;
}

}  // namespace foresight
