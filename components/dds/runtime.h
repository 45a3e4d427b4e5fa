// The component runtime: a process's participant on its configured domain, its Health, stop
// signals, and the two clocks (lockstep sim time, steady real time). Processes are thin: they bind
// a pure library to topics through this.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "component.h"
#include "config.pb.h"
#include "dds.h"
#include "run_end.h"  // LifeState

namespace foresight {

// Installs SIGINT/SIGTERM handlers that request a stop (idempotent).
void install_stop_handlers();
// True once SIGINT/SIGTERM arrived.
bool stop_requested();
// Registers a waitset to be woken by a stop signal (at most a few per process); unregister it
// before it is destroyed.
void wake_on_stop(const dds::WaitSet* ws);
void unwake_on_stop(const dds::WaitSet* ws);

// Registers a waitset for stop signals for the guard's lifetime.
class StopWake {
 public:
  explicit StopWake(const dds::WaitSet* ws) : ws_(ws) { wake_on_stop(ws); }
  StopWake(const StopWake&) = delete;
  StopWake& operator=(const StopWake&) = delete;
  ~StopWake() { unwake_on_stop(ws_); }

 private:
  const dds::WaitSet* ws_;
};

// Steady wall clock in ns since an arbitrary origin (real-time mode only; lockstep never reads it).
int64_t steady_now_ns();

// The name of component `role` of arm `robot_id` in a launch file with several arms: "role@robot"
// (launch names are unique; each arm's components keep their role as their Health key).
std::string arm_component_name(const std::string& role, uint32_t robot_id);

// The DDS partition of robot `robot_id`'s data topics: "" (the default partition) for robot 1, so
// that a single arm and every tool stay as they are, "robotR" for another, so that the readers of one
// arm never match another arm's writers (Health stays in the default partition for every robot).
std::string arm_partition(uint32_t robot_id);

// The Health key of a process named `name` (its --name): "controller@2" is "controller" of robot 2;
// a name without "@" is its own key. Throws std::invalid_argument naming both when the robot after
// "@" is not `robot_id` (the process's runtime.robot_id).
std::string health_key(const std::string& name, uint32_t robot_id);

// One process: participant, Health writer and reader, the run's settings.
class Node {
 public:
  // `component`: the process's name; its Health key is health_key(component, rt.robot_id()).
  Node(std::string component, const config::RuntimeConfig& rt, const config::DdsConfig& dds);
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;
  const std::string& component() const { return component_; }
  const config::RuntimeConfig& runtime() const { return rt_; }
  uint32_t robot_id() const { return rt_.robot_id(); }
  const dds::Participant& participant() const { return participant_; }
  Counters& counters() { return counters_; }
  // Publishes this component's Health with the current counters.
  void publish_health(LifeState s, const std::string& message = "", uint64_t last_seq = 0);
  // Blocks until every named component is READY or later (or stop/timeout); false on timeout/stop.
  bool wait_ready(const std::vector<std::string>& components, double timeout_s);
  // A process beside several arms (the recorder, run's monitor) joins each arm's run: from now on
  // its Health goes out for every robot of `robots` (its own robot_id is always one of them), the
  // Health of every one of them is tracked (state_of(component, robot)), and the readers it makes
  // read every one's partition.
  void serve_robots(const std::vector<uint32_t>& robots);
  const std::vector<uint32_t>& robots() const { return robots_; }
  // Latest Health state seen from a component of this node's robot (kStarting if never seen); drains the reader.
  LifeState state_of(const std::string& component);
  // ... of robot `robot` (one of robots()).
  LifeState state_of(const std::string& component, uint32_t robot);
  // last_seq the component published with its latest Health.
  uint64_t last_seq_of(const std::string& component);
  uint64_t last_seq_of(const std::string& component, uint32_t robot);
  // "<component> failed: <its message>" for a component whose latest Health is FAILED ("<component>
  // of robot R failed: ..." when serving several robots); "" if none.
  std::string first_failure();
  // Sum of deadline_misses over every component's latest Health.
  uint64_t deadline_misses_seen();
  // ... over the components of robot `robot` only.
  uint64_t deadline_misses_seen(uint32_t robot);
  // Reader of every component's Health, to attach to a waitset.
  const dds::Reader<foresight_msg_Health>& health_reader() const { return health_r_; }
  // Processes newly arrived Health samples (call when the health reader triggers).
  void drain_health();

 private:
  std::string component_;
  config::RuntimeConfig rt_;
  dds::Participant participant_;
  dds::Topic<foresight_msg_Health> health_t_;
  dds::Writer<foresight_msg_Health> health_w_;
  dds::Reader<foresight_msg_Health> health_r_;
  Counters counters_;
  uint64_t health_seq_ = 0;
  struct Seen {
    LifeState state = LifeState::kStarting;
    uint64_t last_seq = 0;
    uint64_t deadline_misses = 0;
    std::string message;
    uint64_t failed_order = 0;  // 1 for the first component seen FAILED, 2 for the next, ...
  };
  uint64_t failures_ = 0;
  std::map<std::pair<uint32_t, std::string>, Seen> seen_;  // by (robot, component)
  std::vector<uint32_t> robots_;                            // robots served: the own first
};

// Sim time of step k, ns.
inline int64_t step_stamp_ns(uint64_t k, double period_s) {
  return static_cast<int64_t>(k) * static_cast<int64_t>(period_s * 1e9 + 0.5);
}

// True if any value is NaN or infinite.
bool any_non_finite(const double* v, int n);

// True if a JointState sample is for this node's robot with every value finite; one with a NaN or an
// infinity is refused: counted in the node's `rejected` and reported on stderr with its seq.
bool accept_joint_state(Node& node, const foresight_msg_JointState& s);

}  // namespace foresight
