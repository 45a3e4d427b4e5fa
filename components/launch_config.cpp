#include "launch_config.h"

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
  c.throw_if_any();
}

}  // namespace foresight
