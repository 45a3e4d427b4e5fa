#include "launch_config.h"

#include <map>
#include <string>

#include "cyclone.h"

namespace foresight {

config::LaunchFile default_launch() {
  config::LaunchFile l;
  l.mutable_dds();
  l.set_timeout_s(600.0);
  return l;
}

void validate(const config::LaunchFile& l, const ConfigSource* src) {
  Checker c(l, src);
  c.in_range("dds.domain_id", 0, 230).positive("timeout_s").count("component", 1, 64);
  for (int i = 0; i < l.component_size(); ++i)
    if (l.component(i).kind().empty()) c.fail("component", "number " + std::to_string(i) + " has no kind");
  // Names are Health keys and log prefixes: two components of one name would be taken for one.
  std::map<std::string, int> first;
  for (int i = 0; i < l.component_size(); ++i) {
    const auto& k = l.component(i);
    const std::string name = component_name(k);
    auto [it, fresh] = first.emplace(name, i);
    if (!fresh)
      c.fail("component", "numbers " + std::to_string(it->second) + " and " + std::to_string(i) +
                              " are both named '" + name + "' (names must be unique)");
  }
  validate_hosts(l, c);
  // SCHED_FIFO 99 is the kernel's own (migration, watchdog threads); a busy loop at 99 hangs the machine.
  c.in_range("realtime.fifo_priority", 0, 98).in_range("realtime.cpu", 0, 1023);
  for (int i = 0; i < l.component_size(); ++i) {
    const auto& r = l.component(i).realtime();
    const std::string at = "component " + std::to_string(i) + " ('" + l.component(i).kind() + "') realtime";
    if (r.fifo_priority() > 98) c.fail("component", at + ".fifo_priority must be in [0, 98] (got " + std::to_string(r.fifo_priority()) + ")");
    for (uint32_t cpu : r.cpu())
      if (cpu > 1023) c.fail("component", at + ".cpu must be in [0, 1023] (got " + std::to_string(cpu) + ")");
  }
  for (int i = 0; i < l.component_size(); ++i) {
    const auto& r = l.component(i).restart();
    const std::string at = "component " + std::to_string(i) + " ('" + component_name(l.component(i)) + "') restart";
    if (!(r.backoff_s() >= 0) || !(r.max_backoff_s() >= 0))
      c.fail("component", at + ".backoff_s and max_backoff_s must be >= 0 s (got " + std::to_string(r.backoff_s()) +
                              ", " + std::to_string(r.max_backoff_s()) + ")");
    if (r.max_backoff_s() > 0 && r.backoff_s() > r.max_backoff_s())
      c.fail("component", at + ".backoff_s must not exceed max_backoff_s (got " + std::to_string(r.backoff_s()) + " > " +
                              std::to_string(r.max_backoff_s()) + ")");
    if (r.max_restarts() > 1000)
      c.fail("component", at + ".max_restarts must be at most 1000 (got " + std::to_string(r.max_restarts()) + ")");
    if (r.policy() == config::RESTART_NEVER && (r.max_restarts() > 0 || r.backoff_s() > 0))
      c.fail("component", at + " sets max_restarts or backoff_s, but its policy is RESTART_NEVER");
  }
  // A composed process: one host, no restart of its own members (the process is one), a name of its own.
  std::map<std::string, int> process_first;
  for (int i = 0; i < l.component_size(); ++i) {
    const auto& k = l.component(i);
    if (k.process().empty()) continue;
    const std::string who = "'" + component_name(k) + "'";
    if (first.count(k.process()))
      c.fail("component", who + " runs in process '" + k.process() + "', which is also a component's name");
    if (k.restart().policy() != config::RESTART_NEVER)
      c.fail("component", who + " runs composed in process '" + k.process() +
                              "' and has a restart policy: a composed process is restarted as a whole, never (run it in a process of its own)");
    const auto [it, fresh] = process_first.emplace(k.process(), i);
    if (!fresh && l.component(it->second).host() != k.host())
      c.fail("component", who + " runs in process '" + k.process() + "' on host '" + k.host() + "', and '" +
                              component_name(l.component(it->second)) + "' in it on host '" +
                              l.component(it->second).host() + "': a process is on one host");
  }
  c.all_finite().throw_if_any();
}

bool is_plant_kind(const std::string& kind) { return kind == "plant" || kind == "gateway"; }

std::string component_name(const config::ComponentLaunch& c) {
  return !c.name().empty() ? c.name() : (c.kind() == "gateway" ? std::string("plant") : c.kind());
}

namespace {

const config::LaunchHost* find_host(const config::LaunchFile& l, const std::string& name) {
  for (const auto& h : l.host())
    if (h.name() == name) return &h;
  return nullptr;
}

}  // namespace

void validate_hosts(const config::LaunchFile& l, Checker& c) {
  std::map<std::string, int> first;
  for (int i = 0; i < l.host_size(); ++i) {
    const auto& h = l.host(i);
    if (h.name().empty()) c.fail("host", "number " + std::to_string(i) + " has no name");
    auto [it, fresh] = first.emplace(h.name(), i);
    if (!fresh && !h.name().empty())
      c.fail("host", "numbers " + std::to_string(it->second) + " and " + std::to_string(i) + " are both named '" +
                         h.name() + "' (names must be unique)");
  }
  for (int i = 0; i < l.component_size(); ++i) {
    const auto& k = l.component(i);
    const std::string who = "'" + component_name(k) + "'";
    if (l.host_size() == 0 && !k.host().empty())
      c.fail("component", who + " runs on host '" + k.host() + "', but the file names no host");
    else if (l.host_size() > 0 && k.host().empty())
      c.fail("component", who + " names no host (a file with hosts puts every component on one)");
    else if (l.host_size() > 0 && !find_host(l, k.host()))
      c.fail("component", who + " runs on host '" + k.host() + "', which the file does not name");
  }
  // Without multicast, a host finds the others only at their addresses.
  for (const auto& h : l.host()) {
    if (!h.peers().empty() || l.dds().multicast()) continue;
    for (const auto& o : l.host())
      if (o.name() != h.name() && !o.interface().empty() && !is_ip_address(o.interface()))
        c.fail("host", "named '" + h.name() + "' has no peers, and host '" + o.name() + "' gives its interface by name ('" +
                           o.interface() + "'): give its address, or peers for '" + h.name() + "'");
  }
}

config::DdsConfig host_dds(const config::LaunchFile& l, const std::string& host) {
  config::DdsConfig d = l.dds();
  const config::LaunchHost* h = find_host(l, host);
  if (!h || h->interface().empty()) return d;
  d.clear_interfaces();
  d.add_interfaces(h->interface());
  d.clear_peers();
  // Its own address first: the components of one host find each other there (loopback when the
  // interface is given by name).
  d.add_peers(is_ip_address(h->interface()) ? h->interface() : std::string("127.0.0.1"));
  if (!h->peers().empty()) {
    for (const auto& p : h->peers())
      if (p != d.peers(0)) d.add_peers(p);
  } else {
    for (const auto& o : l.host())
      if (o.name() != host && is_ip_address(o.interface())) d.add_peers(o.interface());
  }
  return d;
}

config::LaunchFile launch_for_host(const config::LaunchFile& l, const std::string& host) {
  if (!find_host(l, host)) {
    std::string names;
    for (const auto& h : l.host()) names += (names.empty() ? "" : ", ") + h.name();
    throw ConfigError("--host " + host + ": the launch file names no such host" +
                      (names.empty() ? std::string(" (it names none)") : " (it names " + names + ")"));
  }
  config::LaunchFile mine = l;
  mine.clear_component();
  for (const auto& k : l.component())
    if (k.host() == host) *mine.add_component() = k;
  *mine.mutable_dds() = host_dds(l, host);
  return mine;
}

std::map<std::string, std::string> component_hosts(const config::LaunchFile& l) {
  std::map<std::string, std::string> m;
  for (const auto& k : l.component()) m[component_name(k)] = k.host();
  return m;
}

}  // namespace foresight
