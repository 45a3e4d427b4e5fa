// `foresight run --plant gateway` takes its UDP ports from the DDS domain it locked, so that runs at
// once never share one; --plant-set sets them; a port another process holds is the reason the run
// reports, named with the component and when (issue 25, items 2 and 8).
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "fixtures/shell.h"

namespace {

namespace fs = std::filesystem;

using foresight::fixtures::sh;
using foresight::fixtures::slurp;

const std::string kBin = FORESIGHT_BIN;
// Two seconds of the thesis scenario behind the gateway, in lockstep.
const std::string kGateway = " run --scenario thesis --quiet --no-record --plant gateway --plant-set 'runtime { duration_s: 2 }";

fs::path tmpdir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("foresight_ports_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The number after `key: ` in a configuration text (-1 if absent).
long field(const std::string& text, const std::string& key) {
  const size_t at = text.find("\n" + key + ": ");
  if (at == std::string::npos) return -1;
  const size_t v = at + key.size() + 3;
  return std::stol(text.substr(v));
}

// A UDP socket bound to a free loopback port, held while it lives: a port "another process" has.
class HeldPort {
 public:
  HeldPort() {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ >= 0 && bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      socklen_t len = sizeof a;
      getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
      port_ = ntohs(a.sin_port);
    }
  }
  ~HeldPort() {
    if (fd_ >= 0) close(fd_);
  }
  int port() const { return port_; }

 private:
  int fd_ = -1;
  int port_ = 0;
};

TEST(RunPorts, TwoGatewayRunsAtOnceTakeTheirPortsFromTheirDomainsAndBothComplete) {
  const fs::path a = tmpdir("a"), b = tmpdir("b");
  auto one = [&](const fs::path& d) {
    return "(" + kBin + kGateway + "' --out " + d.string() + " > " + (d / "log").string() + " 2>&1; echo $? > " +
           (d / "rc").string() + ")";
  };
  sh(one(a) + " & " + one(b) + "; wait");
  long ports[2][2];
  int i = 0;
  for (const fs::path& d : {a, b}) {
    EXPECT_EQ(slurp(d / "rc"), "0\n") << slurp(d / "log");
    const std::string m = slurp(d / "measures.json");
    EXPECT_NE(m.find("\"complete\": true"), std::string::npos) << m << slurp(d / "log");
    const std::string gw = slurp(d / "gateway.textproto"), emu = slurp(d / "emulator.textproto");
    const long domain = field(gw.substr(gw.find("dds {")), "  domain_id");
    ports[i][0] = field(gw, "listen_port");
    ports[i][1] = field(emu, "listen_port");
    // The ports are those of the domain the run took, and the two ends agree.
    EXPECT_EQ(ports[i][1], 20000 + 2 * domain) << gw;
    EXPECT_EQ(ports[i][0], ports[i][1] + 1) << gw;
    EXPECT_NE(gw.find("robot_address: \"127.0.0.1:" + std::to_string(ports[i][1]) + "\""), std::string::npos) << gw;
    EXPECT_NE(emu.find("gateway_address: \"127.0.0.1:" + std::to_string(ports[i][0]) + "\""), std::string::npos) << emu;
    ++i;
  }
  EXPECT_NE(ports[0][0], ports[1][0]);
  EXPECT_NE(ports[0][1], ports[1][1]);
}

TEST(RunPorts, PlantSetChoosesThePortsAndAPortInUseIsTheReasonTheRunReports) {
  // Ports given with --plant-set are written into both ends.
  const fs::path c = tmpdir("set");
  std::string log;
  ASSERT_EQ(sh(kBin + kGateway + " listen_port: 23401 robot_address: \"127.0.0.1:23400\"' --configs-only --out " + c.string(), &log), 0) << log;
  EXPECT_EQ(field(slurp(c / "gateway.textproto"), "listen_port"), 23401);
  EXPECT_EQ(field(slurp(c / "emulator.textproto"), "listen_port"), 23400);
  EXPECT_NE(slurp(c / "emulator.textproto").find("gateway_address: \"127.0.0.1:23401\""), std::string::npos);
  // A robot address the emulated robot cannot take is refused with its place.
  EXPECT_NE(sh(kBin + kGateway + " robot_address: \"10.0.0.1:23400\"' --configs-only --out " + c.string(), &log), 0);
  EXPECT_NE(log.find("--plant-set:1:"), std::string::npos) << log;
  EXPECT_NE(log.find("loopback"), std::string::npos) << log;

  // The gateway's port held by another process: the run fails, and says so.
  for (const char* which : {"listen_port: ", "robot_address: \"127.0.0.1:"}) {
    const HeldPort held;
    ASSERT_GT(held.port(), 0);
    const fs::path d = tmpdir(std::string(which).substr(0, 5));
    const std::string set = std::string(which) + std::to_string(held.port()) + (which[0] == 'r' ? "\"" : "");
    EXPECT_NE(sh(kBin + kGateway + " " + set + "' --out " + d.string(), &log), 0) << log;
    const std::string m = slurp(d / "measures.json");
    EXPECT_NE(m.find("\"complete\": false"), std::string::npos) << m;
    EXPECT_NE(m.find("127.0.0.1:" + std::to_string(held.port()) + ": address already in use"), std::string::npos) << m << log;
    // The component that failed, and when; not a component stopped because of it.
    EXPECT_NE(m.find(which[0] == 'l' ? "plant exited with code 1 after " : "emulator exited with code 1 after "),
              std::string::npos) << m;
    EXPECT_EQ(m.find("not ready"), std::string::npos) << m;
    EXPECT_EQ(log.find("not ready after 20.0 s"), std::string::npos) << log;
  }
}

}  // namespace
