// The launcher's watch of the components on a launch's other hosts (components/launcher/launcher.h
// HostWatch) over a real DDS domain on loopback: with several arms, the Health of plant@1 and
// plant@2 (role "plant", robot ids 1 and 2) is that of two components.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "dds.h"
#include "launcher.h"
#include "runtime.h"

namespace foresight {
namespace {

TEST(HostWatch, KeysTheHealthOfSeveralArmsByTheirLaunchNames) {
  config::DdsConfig dds;
  dds.set_domain_id(93);
  dds.set_multicast(false);
  HostWatch watch(dds, "control", {{"plant@1", "robot"}, {"plant@2", "robot"}, {"controller@1", "control"}});
  // Arm 2's plant, as its Node publishes it: role "plant", robot id 2. (The watch made the domain
  // in this process: a second participant joins it as it is.)
  dds::Participant p(dds.domain_id(), "");
  dds::Writer<foresight_msg_Health> w(p);
  foresight_msg_Health h{};
  h.robot_id = 2;
  std::snprintf(h.component, sizeof h.component, "plant");
  h.state = static_cast<uint8_t>(LifeState::kRunning);
  w.write(h);
  for (int i = 0; i < 200 && watch.state_of("plant@2") != static_cast<int>(LifeState::kRunning); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(watch.state_of("plant@2"), static_cast<int>(LifeState::kRunning)) << watch.summary();
  EXPECT_EQ(watch.state_of("plant@1"), -1) << "arm 2's Health taken for arm 1's: " << watch.summary();
}

}  // namespace
}  // namespace foresight
