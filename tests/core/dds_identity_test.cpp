// Writers carry who they are (component, robot, pid, host) in USER_DATA, and a reader that matched a
// second writer of a one-writer topic for its robot names both (issue 14); writers of another
// robot are another arm on the domain, not a conflict.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "cyclone.h"
#include "dds.h"

namespace foresight::dds {
namespace {

// Outside the ids runs take (1-230), so no run on this machine shares it.
constexpr uint32_t kDomain = 231;

std::string loopback_xml() { return cyclone_xml(config::DdsConfig()); }
// The domain exists once per process: the first participant creates it, the others join it ("").
const std::string kJoin;

std::string identity(const char* component, uint32_t robot, long pid) {
  WriterIdentity w;
  w.component = component;
  w.robot_id = robot;
  w.pid = pid;
  w.host = "h";
  return encode_identity(w);
}

// Waits (at most 10 s) until the reader has matched n writers.
bool matched(const Reader<foresight_msg_JointTorqueCommand>& r, size_t n) {
  for (int i = 0; i < 1000; ++i) {
    if (matched_writers(r.get()).size() == n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(DdsIdentity, RoundTripsAndToleratesMissingFields) {
  const WriterIdentity w = decode_identity(identity("controller", 3, 4242));
  EXPECT_EQ(w.component, "controller");
  EXPECT_EQ(w.robot_id, 3u);
  EXPECT_EQ(w.pid, 4242);
  EXPECT_EQ(w.host, "h");
  const WriterIdentity partial = decode_identity("component=plant;junk;robot=");
  EXPECT_EQ(partial.component, "plant");
  EXPECT_EQ(partial.robot_id, 0u);
  EXPECT_EQ(describe(w), "'controller' (pid 4242 on host h)");
}

TEST(DdsIdentity, ASecondWriterForTheSameRobotIsNamedAnotherRobotsIsNot) {
  Participant reader_p(kDomain, loopback_xml(), identity("plant", 0, 1));
  Reader<foresight_msg_JointTorqueCommand> r(reader_p);
  std::atomic<bool> changed{false};
  r.watch_writers(&changed);
  EXPECT_TRUE(changed.load());  // set once at once: the first check runs without waiting for an event
  changed = false;

  Participant a(kDomain, kJoin, identity("controller", 0, 101));
  Writer<foresight_msg_JointTorqueCommand> wa(a);
  ASSERT_TRUE(matched(r, 1));
  EXPECT_TRUE(changed.load());  // the listener saw the match
  EXPECT_EQ(second_writer(r.get(), "foresight/joint_torque_command", 0), "");

  Participant other_arm(kDomain, kJoin, identity("controller", 1, 102));
  Writer<foresight_msg_JointTorqueCommand> wo(other_arm);
  ASSERT_TRUE(matched(r, 2));
  EXPECT_EQ(second_writer(r.get(), "foresight/joint_torque_command", 0), "") << "robot 1 is another arm";

  Participant stray(kDomain, kJoin, identity("controller", 0, 103));
  Writer<foresight_msg_JointTorqueCommand> ws(stray);
  ASSERT_TRUE(matched(r, 3));
  const std::string why = second_writer(r.get(), "foresight/joint_torque_command", 0);
  EXPECT_NE(why.find("foresight/joint_torque_command has 2 writers for robot 0"), std::string::npos) << why;
  EXPECT_NE(why.find("'controller' (pid 101 on host h)"), std::string::npos) << why;
  EXPECT_NE(why.find("'controller' (pid 103 on host h)"), std::string::npos) << why;
  EXPECT_EQ(why.find("pid 102"), std::string::npos) << why;

  // A writer without an identity (another DDS tool) counts for every robot, named by its GUID.
  Participant anon(kDomain, kJoin);
  Writer<foresight_msg_JointTorqueCommand> wn(anon);
  ASSERT_TRUE(matched(r, 4));
  const std::string why2 = second_writer(r.get(), "foresight/joint_torque_command", 1);
  EXPECT_NE(why2.find("2 writers for robot 1"), std::string::npos) << why2;
  EXPECT_NE(why2.find("without a Foresight identity (participant "), std::string::npos) << why2;
}

}  // namespace
}  // namespace foresight::dds
