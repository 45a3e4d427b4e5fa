// The launcher's configuration beside it: default and checks of a launch file (LaunchFile).
#pragma once

#include <map>
#include <string>

#include "config.h"
#include "config.pb.h"

namespace foresight {

// The default launch file: no component, 600 s timeout.
config::LaunchFile default_launch();

// Checks a launch file (domain, timeout, 1 to 64 components each with a kind and a unique name,
// real-time priorities in [0, 98] and CPUs in [0, 1023], restart back-offs >= 0 and at most 1000
// restarts); throws ConfigError.
void validate(const config::LaunchFile& c, const ConfigSource* src);

// A component's name in a launch (log prefix, Health key): its `name`, else its kind (a gateway is "plant").
std::string component_name(const config::ComponentLaunch& c);

// Whether a component kind is the plant seam: the sim plant or the hardware gateway.
bool is_plant_kind(const std::string& kind);

// ---- one launch file over several machines (LaunchFile.host)

// Checks the hosts: unique non-empty names, every component on one of them (a file without hosts:
// no component names one), peers that can be found (an interface given by name needs peers).
void validate_hosts(const config::LaunchFile& l, Checker& c);

// The DDS settings of one host: the file's domain and multicast, the host's interface (else the
// file's interfaces), as peers the host's own and the other hosts' addresses (else its `peers` and
// its own); a host without an interface keeps the file's settings (loopback by default).
config::DdsConfig host_dds(const config::LaunchFile& l, const std::string& host);

// The launch of one host: its components only, with host_dds; throws ConfigError for a host the file
// does not name.
config::LaunchFile launch_for_host(const config::LaunchFile& l, const std::string& host);

// The host of every component of the file, by component name ("" for none).
std::map<std::string, std::string> component_hosts(const config::LaunchFile& l);

}  // namespace foresight
