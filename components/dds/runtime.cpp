#include "runtime.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <unistd.h>
#include <stdexcept>
#include <vector>

#include "cyclone.h"
#include "security.h"

namespace foresight {

namespace {
std::atomic<bool> g_stop{false};
constexpr int kMaxWaitsets = 8;
std::atomic<const dds::WaitSet*> g_waitsets[kMaxWaitsets];

extern "C" void on_signal(int) {
  g_stop.store(true);
  for (auto& w : g_waitsets) {
    const dds::WaitSet* ws = w.load();
    if (ws) ws->stop();
  }
}
}  // namespace

void install_stop_handlers() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void unwake_on_stop(const dds::WaitSet* ws) {
  for (auto& w : g_waitsets) {
    const dds::WaitSet* expected = ws;
    if (w.compare_exchange_strong(expected, nullptr)) return;
  }
}

bool stop_requested() { return g_stop.load(); }

void wake_on_stop(const dds::WaitSet* ws) {
  for (auto& w : g_waitsets) {
    const dds::WaitSet* expected = nullptr;
    if (w.compare_exchange_strong(expected, ws)) return;
  }
}

int64_t steady_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool any_non_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return true;
  return false;
}

bool accept_joint_state(Node& node, const foresight_msg_JointState& s) {
  if (s.robot_id != node.robot_id()) return false;
  if (any_non_finite(s.q_rad, 2) || any_non_finite(s.qd_rad_s, 2)) {
    ++node.counters().rejected;
    std::fprintf(stderr, "%s: joint_state seq %llu has a non-finite value; refused\n", node.component().c_str(),
                 static_cast<unsigned long long>(s.seq));
    return false;
  }
  return true;
}

std::string arm_component_name(const std::string& role, uint32_t robot_id) {
  return role + "@" + std::to_string(robot_id);
}

std::string arm_partition(uint32_t robot_id) { return robot_id == 1 ? std::string() : "robot" + std::to_string(robot_id); }

std::string health_key(const std::string& name, uint32_t robot_id) {
  const size_t at = name.rfind('@');
  if (at == std::string::npos) return name;
  const std::string role = name.substr(0, at), robot = name.substr(at + 1);
  if (role.empty() || robot.empty() || robot.find_first_not_of("0123456789") != std::string::npos ||
      robot != std::to_string(robot_id))
    throw std::invalid_argument("component name '" + name + "' must be ROLE@ROBOT with ROBOT its runtime.robot_id " +
                                std::to_string(robot_id));
  return role;
}

namespace {
// This process's writer identity (dds::WriterIdentity).
std::string node_identity(const std::string& component, uint32_t robot_id) {
  dds::WriterIdentity w;
  w.component = component;
  w.robot_id = robot_id;
  w.pid = static_cast<long>(getpid());
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) == 0) w.host = host;
  return dds::encode_identity(w);
}

// Under a launcher, its launch file's DDS settings (CYCLONEDDS_URI, FORESIGHT_DOMAIN_ID) rule every
// component, so that a launch file alone decides interfaces and peers.
uint32_t launch_domain(const config::DdsConfig& dds) {
  const char* d = std::getenv("FORESIGHT_DOMAIN_ID");
  return d ? static_cast<uint32_t>(std::strtoul(d, nullptr, 10)) : dds.domain_id();
}
// ... and its security folder (FORESIGHT_SECURITY_DIR), to which this process adds its own identity.
std::string launch_xml(const config::DdsConfig& dds, const std::string& component) {
  const bool launched = std::getenv("FORESIGHT_DOMAIN_ID") && std::getenv("CYCLONEDDS_URI");
  const std::string xml = launched ? std::string(std::getenv("CYCLONEDDS_URI")) : cyclone_xml(dds);
  const char* env_dir = launched ? std::getenv("FORESIGHT_SECURITY_DIR") : nullptr;
  const std::string dir = env_dir ? std::string(env_dir) : dds.security_dir();
  if (dir.empty()) return xml;
  security::verify_folder(dir, component);  // what Cyclone would refuse with "Error" only, named here
  return security::with_security(xml, dir, component);
}
}  // namespace

Node::Node(std::string component, const config::RuntimeConfig& rt, const config::DdsConfig& dds)
    : component_(health_key(component, rt.robot_id())),
      rt_(rt),
      participant_(launch_domain(dds), launch_xml(dds, component_), node_identity(component_, rt.robot_id())),
      health_t_(participant_),
      health_w_(participant_, health_t_),
      health_r_(participant_, health_t_) {
  participant_.set_stream_flow_control(rt.clock() == config::LOCKSTEP);
  robots_ = {rt.robot_id()};
  participant_.set_partitions({arm_partition(rt.robot_id())});
  install_stop_handlers();
}

void Node::serve_robots(const std::vector<uint32_t>& robots) {
  robots_ = {rt_.robot_id()};
  for (uint32_t r : robots)
    if (std::find(robots_.begin(), robots_.end(), r) == robots_.end()) robots_.push_back(r);
  std::vector<std::string> parts;
  for (uint32_t r : robots_) parts.push_back(arm_partition(r));
  participant_.set_partitions(std::move(parts));
}

void Node::publish_health(LifeState s, const std::string& message, uint64_t last_seq) {
  foresight_msg_Health h;
  std::memset(&h, 0, sizeof h);
  std::strncpy(h.component, component_.c_str(), sizeof h.component - 1);
  h.seq = health_seq_++;
  h.stamp_ns = 0;
  h.state = static_cast<uint8_t>(s);
  h.rejected = counters_.rejected;
  h.clamped = counters_.clamped;
  h.deadline_misses = counters_.deadline_misses;
  h.last_seq = last_seq;
  std::strncpy(h.message, message.c_str(), sizeof h.message - 1);
  for (uint32_t r : robots_) {  // one Health instance per arm it takes part in
    h.robot_id = r;
    health_w_.write(h);
  }
}

void Node::drain_health() {
  health_r_.take_each([this](const foresight_msg_Health& h) {
    // Another arm's components are not this one's (a process serving several arms tracks each).
    if (std::find(robots_.begin(), robots_.end(), h.robot_id) == robots_.end()) return;
    Seen& seen = seen_[{h.robot_id, h.component}];
    // The first failure reported is the run's reason (the others often follow from it).
    if (h.state == static_cast<uint8_t>(LifeState::kFailed) && seen.state != LifeState::kFailed)
      seen.failed_order = ++failures_;
    seen.state = static_cast<LifeState>(h.state);
    seen.last_seq = h.last_seq;
    seen.deadline_misses = h.deadline_misses;
    seen.message = h.message;
  });
}

LifeState Node::state_of(const std::string& c) { return state_of(c, rt_.robot_id()); }

LifeState Node::state_of(const std::string& c, uint32_t robot) {
  drain_health();
  auto it = seen_.find({robot, c});
  return it == seen_.end() ? LifeState::kStarting : it->second.state;
}

uint64_t Node::last_seq_of(const std::string& c) { return last_seq_of(c, rt_.robot_id()); }

uint64_t Node::last_seq_of(const std::string& c, uint32_t robot) {
  drain_health();
  auto it = seen_.find({robot, c});
  return it == seen_.end() ? 0 : it->second.last_seq;
}

std::string Node::first_failure() {
  drain_health();
  const std::pair<const std::pair<uint32_t, std::string>, Seen>* first = nullptr;
  for (const auto& e : seen_)
    if (e.second.state == LifeState::kFailed && (!first || e.second.failed_order < first->second.failed_order)) first = &e;
  if (!first) return "";
  const auto& [key, s] = *first;
  const std::string who = robots_.size() > 1 ? key.second + " of robot " + std::to_string(key.first) : key.second;
  return who + " failed" + (s.message.empty() ? "" : ": " + s.message);
}

uint64_t Node::deadline_misses_seen() {
  drain_health();
  uint64_t n = 0;
  for (const auto& [c, s] : seen_) n += s.deadline_misses;
  return n;
}

uint64_t Node::deadline_misses_seen(uint32_t robot) {
  drain_health();
  uint64_t n = 0;
  for (const auto& [key, s] : seen_)
    if (key.first == robot) n += s.deadline_misses;
  return n;
}

bool Node::wait_ready(const std::vector<std::string>& components, double timeout_s) {
  dds::WaitSet ws(participant_);
  ws.attach(health_r_);
  StopWake wake(&ws);
  const int64_t deadline = steady_now_ns() + static_cast<int64_t>(timeout_s * 1e9);
  for (;;) {
    drain_health();
    bool all = true;
    for (const auto& c : components) {
      auto it = seen_.find({rt_.robot_id(), c});
      if (it == seen_.end() || it->second.state < LifeState::kReady) all = false;
    }
    if (all) return true;
    const int64_t left = deadline - steady_now_ns();
    if (left <= 0 || stop_requested()) return false;
    ws.wait(std::min<int64_t>(left, DDS_MSECS(200)));
  }
}

}  // namespace foresight
