#include "cyclone.h"

#include <sstream>

namespace foresight {

bool is_loopback_only(const config::DdsConfig& dds) {
  for (const auto& i : dds.interfaces())
    if (i != "lo") return false;
  for (const auto& p : dds.peers())
    if (p.rfind("127.", 0) != 0 && p != "localhost" && p != "::1") return false;
  return !dds.multicast();
}

std::string cyclone_xml(const config::DdsConfig& dds) {
  std::ostringstream x;
  x << "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>";
  if (dds.interfaces().empty()) {
    x << "<NetworkInterface name=\"lo\"/>";
  } else {
    for (const auto& i : dds.interfaces()) x << "<NetworkInterface name=\"" << i << "\"/>";
  }
  // Loopback carries 64 kB datagrams: with Cyclone's defaults (14720 B messages, 1344 B fragments)
  // a 6.4 kB Reference went out as 5 fragments to every reader, each a datagram and a wakeup.
  x << "</Interfaces><AllowMulticast>" << (dds.multicast() ? "true" : "false") << "</AllowMulticast>"
    << "<MaxMessageSize>65500B</MaxMessageSize><MaxRexmitMessageSize>65500B</MaxRexmitMessageSize>"
    << "<FragmentSize>65000B</FragmentSize></General>"
    << "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    << "<MaxAutoParticipantIndex>40</MaxAutoParticipantIndex><Peers>";
  if (dds.peers().empty()) {
    x << "<Peer Address=\"127.0.0.1\"/>";
  } else {
    for (const auto& p : dds.peers()) x << "<Peer Address=\"" << p << "\"/>";
  }
  x << "</Peers></Discovery></Domain></CycloneDDS>";
  return x.str();
}

}  // namespace foresight
