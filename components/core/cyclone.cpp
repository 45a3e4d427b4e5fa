#include "cyclone.h"

#include <arpa/inet.h>

#include <sstream>

namespace foresight {

namespace {

bool is_loopback_address(const std::string& a) { return a.rfind("127.", 0) == 0 || a == "localhost" || a == "::1"; }

}  // namespace

bool is_ip_address(const std::string& s) {
  unsigned char buf[sizeof(in6_addr)];
  return inet_pton(AF_INET, s.c_str(), buf) == 1 || inet_pton(AF_INET6, s.c_str(), buf) == 1;
}

bool is_loopback_only(const config::DdsConfig& dds) {
  for (const auto& i : dds.interfaces())
    if (i != "lo" && !is_loopback_address(i)) return false;
  for (const auto& p : dds.peers())
    if (!is_loopback_address(p)) return false;
  return !dds.multicast();
}

std::string cyclone_xml(const config::DdsConfig& dds) {
  std::ostringstream x;
  x << "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>";
  if (dds.interfaces().empty()) {
    x << "<NetworkInterface name=\"lo\"/>";
  } else {
    // An interface is named (eth0) or given by its address (a launch file's host: 10.0.0.2).
    for (const auto& i : dds.interfaces())
      x << "<NetworkInterface " << (is_ip_address(i) ? "address" : "name") << "=\"" << i << "\"/>";
  }
  x << "</Interfaces><AllowMulticast>" << (dds.multicast() ? "true" : "false") << "</AllowMulticast>";
  // Loopback carries 64 kB datagrams: with Cyclone's defaults (14720 B messages, 1344 B fragments)
  // a 6.4 kB Reference went out as 5 fragments to every reader, each a datagram and a wakeup. A real
  // link keeps the defaults: a datagram above its MTU would travel as IP fragments, all lost with one.
  bool loopback = true;
  for (const auto& i : dds.interfaces()) loopback = loopback && (i == "lo" || is_loopback_address(i));
  if (loopback)
    x << "<MaxMessageSize>65500B</MaxMessageSize><MaxRexmitMessageSize>65500B</MaxRexmitMessageSize>"
      << "<FragmentSize>65000B</FragmentSize>";
  x << "</General>"
    // A participant whose process or host stopped without a goodbye is dropped after its lease:
    // 5 s (Cyclone's default is 10) bounds how long a dead component's writer still counts and how
    // soon a launcher reports it gone.
    << "<Discovery><LeaseDuration>" << kLeaseDurationS << " s</LeaseDuration><ParticipantIndex>auto</ParticipantIndex>"
    << "<MaxAutoParticipantIndex>119</MaxAutoParticipantIndex><Peers>";  // 120 a host (16 arms: 82); index 119's ports stay below the next domain's
  if (dds.peers().empty()) {
    x << "<Peer Address=\"127.0.0.1\"/>";
  } else {
    for (const auto& p : dds.peers()) x << "<Peer Address=\"" << p << "\"/>";
  }
  x << "</Peers></Discovery></Domain></CycloneDDS>";
  return x.str();
}

}  // namespace foresight
