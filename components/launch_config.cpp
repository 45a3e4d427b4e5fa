#include "launch_config.h"

#include <map>
#include <string>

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
    const std::string name = !k.name().empty() ? k.name() : (k.kind() == "gateway" ? std::string("plant") : k.kind());
    auto [it, fresh] = first.emplace(name, i);
    if (!fresh)
      c.fail("component", "numbers " + std::to_string(it->second) + " and " + std::to_string(i) +
                              " are both named '" + name + "' (names must be unique)");
  }
  // SCHED_FIFO 99 is the kernel's own (migration, watchdog threads); a busy loop at 99 hangs the machine.
  c.in_range("realtime.fifo_priority", 0, 98).in_range("realtime.cpu", 0, 1023);
  for (int i = 0; i < l.component_size(); ++i) {
    const auto& r = l.component(i).realtime();
    const std::string at = "component " + std::to_string(i) + " ('" + l.component(i).kind() + "') realtime";
    if (r.fifo_priority() > 98) c.fail("component", at + ".fifo_priority must be in [0, 98] (got " + std::to_string(r.fifo_priority()) + ")");
    for (uint32_t cpu : r.cpu())
      if (cpu > 1023) c.fail("component", at + ".cpu must be in [0, 1023] (got " + std::to_string(cpu) + ")");
  }
  c.all_finite().throw_if_any();
}

}  // namespace foresight
