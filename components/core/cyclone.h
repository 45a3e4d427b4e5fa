// Cyclone DDS configuration generated from a DdsConfig: on one machine, loopback only, multicast
// off, 127.0.0.1 as the only peer; across machines, the interfaces and peers the launch file names.
#pragma once

#include <string>

#include "config.pb.h"

namespace foresight {

// Participant lease, s: a process that dies without a goodbye is dropped by the others this long
// after its last sign of life.
constexpr int kLeaseDurationS = 5;

// The Cyclone XML (the content of CYCLONEDDS_URI) for this DDS configuration.
std::string cyclone_xml(const config::DdsConfig& dds);

// True when the configuration keeps all traffic on this machine (loopback, no multicast).
bool is_loopback_only(const config::DdsConfig& dds);

// True when `s` is an IPv4 or IPv6 address (an interface given by address rather than by name).
bool is_ip_address(const std::string& s);

}  // namespace foresight
