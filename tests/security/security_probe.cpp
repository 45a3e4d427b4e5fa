// A participant that tries to read the joint state and write torque commands on a Foresight domain,
// with no identity or with a given one; prints what it could do (for tests/security).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <thread>

#include "cyclone.h"
#include "dds.h"
#include "security.h"

int main(int argc, char** argv) {
  CLI::App app{"Try to read foresight/joint_state and write foresight/joint_torque_command; print the outcome."};
  uint32_t domain = 0;
  std::string dir, identity;
  double seconds = 3.0;
  bool read_only = false;
  app.add_option("--domain", domain, "DDS domain")->required();
  app.add_option("--security", dir, "security folder (none: an unauthenticated participant)");
  app.add_option("--identity", identity, "identity to use from the security folder");
  app.add_option("--seconds", seconds, "how long to listen and offer, s");
  app.add_flag("--read-only", read_only, "do not offer commands (a control beside an unsecured run)");
  CLI11_PARSE(app, argc, argv);
  std::string xml = foresight::cyclone_xml(foresight::config::DdsConfig());
  if (!dir.empty()) xml = foresight::security::with_security(xml, dir, identity);
  try {
    foresight::dds::Participant p(domain, xml);
    std::optional<foresight::dds::Reader<foresight_msg_JointState>> r;
    std::optional<foresight::dds::Writer<foresight_msg_JointTorqueCommand>> w;
    try {
      r.emplace(p);
    } catch (const std::exception& e) {
      std::printf("reader: refused (%s)\n", e.what());
    }
    try {
      if (!read_only) w.emplace(p);
    } catch (const std::exception& e) {
      std::printf("writer: refused (%s)\n", e.what());
    }
    long samples = 0;
    uint32_t matched = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (r) samples += r->take_each([](const foresight_msg_JointState&) {});
      if (w) matched = std::max(matched, w->matched());
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (r) std::printf("reader: %ld samples\n", samples);
    if (w) std::printf("writer: matched %u readers\n", matched);
  } catch (const std::exception& e) {
    std::printf("participant: refused (%s)\n", e.what());
  }
  return 0;
}
