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
  x << "</Interfaces><AllowMulticast>" << (dds.multicast() ? "true" : "false") << "</AllowMulticast>"
    << "</General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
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
