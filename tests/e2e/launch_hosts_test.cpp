// A launch file over several machines, without starting anything: its checks, the DDS settings and
// Cyclone configuration made for each host, and the part of the file each host runs
// (components/launcher/launch_config.h, components/core/cyclone.h).
#include <gtest/gtest.h>

#include <google/protobuf/text_format.h>

#include <string>

#include "config.h"
#include "cyclone.h"
#include "launch_config.h"

namespace {

using foresight::ConfigError;
namespace config = foresight::config;

const char* kTwoHosts =
    "dds { domain_id: 5 }\n"
    "host { name: \"robot\" interface: \"10.211.0.1\" }\n"
    "host { name: \"control\" interface: \"10.211.0.2\" }\n"
    "component { kind: \"plant\" host: \"robot\" }\n"
    "component { kind: \"planner\" host: \"control\" }\n"
    "component { kind: \"controller\" host: \"control\" }\n"
    "timeout_s: 60\n";

config::LaunchFile parse(const std::string& text) {
  config::LaunchFile l = foresight::default_launch();
  EXPECT_TRUE(google::protobuf::TextFormat::MergeFromString(text, &l)) << text;
  return l;
}

// The refusal of a launch file ("" if it is accepted).
std::string refusal(const std::string& text) {
  try {
    foresight::validate(parse(text), nullptr);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(LaunchHosts, EachHostGetsItsInterfaceByAddressAndEveryHostsAddressAsPeers) {
  const auto l = parse(kTwoHosts);
  ASSERT_EQ(refusal(kTwoHosts), "");
  const config::DdsConfig robot = foresight::host_dds(l, "robot");
  EXPECT_EQ(robot.domain_id(), 5u);
  ASSERT_EQ(robot.interfaces_size(), 1);
  EXPECT_EQ(robot.interfaces(0), "10.211.0.1");
  ASSERT_EQ(robot.peers_size(), 2);
  EXPECT_EQ(robot.peers(0), "10.211.0.1");  // its own: the components of one host find each other
  EXPECT_EQ(robot.peers(1), "10.211.0.2");
  EXPECT_FALSE(robot.multicast());
  EXPECT_FALSE(foresight::is_loopback_only(robot));
  const std::string xml = foresight::cyclone_xml(robot);
  EXPECT_NE(xml.find("<NetworkInterface address=\"10.211.0.1\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<Peer Address=\"10.211.0.2\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos) << xml;
  EXPECT_EQ(xml.find("name=\"lo\""), std::string::npos) << xml;
  EXPECT_EQ(xml.find("<FragmentSize>65000B"), std::string::npos) << "loopback's 64 kB datagrams on a real link: " << xml;
}

TEST(LaunchHosts, AHostRunsOnlyItsComponentsAndAnUnknownHostIsRefusedWithTheKnownOnes) {
  const auto l = parse(kTwoHosts);
  const config::LaunchFile control = foresight::launch_for_host(l, "control");
  ASSERT_EQ(control.component_size(), 2);
  EXPECT_EQ(control.component(0).kind(), "planner");
  EXPECT_EQ(control.component(1).kind(), "controller");
  EXPECT_EQ(control.dds().interfaces(0), "10.211.0.2");
  const auto hosts = foresight::component_hosts(l);
  EXPECT_EQ(hosts.at("plant"), "robot");
  EXPECT_EQ(hosts.at("controller"), "control");
  try {
    foresight::launch_for_host(l, "nowhere");
    FAIL() << "an unknown host was accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("nowhere"), std::string::npos) << m;
    EXPECT_NE(m.find("robot, control"), std::string::npos) << m;
  }
}

TEST(LaunchHosts, GivenPeersAndAnInterfaceByNameAreUsedAsGiven) {
  const auto l = parse("host { name: \"a\" interface: \"eth0\" peers: \"192.168.1.20\" }\n"
                       "host { name: \"b\" interface: \"192.168.1.20\" peers: \"192.168.1.10\" }\n"
                       "component { kind: \"plant\" host: \"a\" }\n");
  const config::DdsConfig a = foresight::host_dds(l, "a");
  ASSERT_EQ(a.peers_size(), 2);
  EXPECT_EQ(a.peers(0), "127.0.0.1");  // its own address is unknown: loopback for its own components
  EXPECT_EQ(a.peers(1), "192.168.1.20");
  EXPECT_NE(foresight::cyclone_xml(a).find("<NetworkInterface name=\"eth0\"/>"), std::string::npos);
}

TEST(LaunchHosts, AFileWithoutHostsKeepsItsOwnSettingsOnLoopback) {
  const auto l = parse("component { kind: \"plant\" }\n");
  EXPECT_EQ(refusal("component { kind: \"plant\" }\n"), "");
  EXPECT_TRUE(foresight::is_loopback_only(l.dds()));
  const std::string xml = foresight::cyclone_xml(l.dds());
  EXPECT_NE(xml.find("<NetworkInterface name=\"lo\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<Peer Address=\"127.0.0.1\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<FragmentSize>65000B"), std::string::npos) << xml;
}

TEST(LaunchHosts, BadHostsAreRefusedSayingWhich) {
  struct Case {
    std::string text, says;
  };
  for (const Case& c : std::vector<Case>{
           {"host { name: \"a\" }\ncomponent { kind: \"plant\" }\n", "'plant' names no host"},
           {"host { name: \"a\" }\ncomponent { kind: \"plant\" host: \"b\" }\n", "host 'b', which the file does not name"},
           {"component { kind: \"plant\" host: \"a\" }\n", "but the file names no host"},
           {"host { name: \"a\" }\nhost { name: \"a\" }\ncomponent { kind: \"plant\" host: \"a\" }\n", "both named 'a'"},
           {"host { name: \"a\" interface: \"10.0.0.1\" }\nhost { name: \"b\" interface: \"eth0\" }\n"
            "component { kind: \"plant\" host: \"a\" }\n",
            "host 'b' gives its interface by name"}}) {
    const std::string m = refusal(c.text);
    EXPECT_NE(m.find(c.says), std::string::npos) << "for\n" << c.text << "got: " << m;
  }
}

}  // namespace
