// A reader of one robot (dds::Reader's robot constructor) drops the samples of another robot's writer
// on arrival: they never enter its history, so they neither wake its waitset nor reach a take; its
// own robot's samples all arrive (many arms on one domain, issue 11).
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "cyclone.h"
#include "dds.h"

namespace foresight::dds {
namespace {

// Outside the ids runs take (1-230) and beside dds_identity_test's 231.
constexpr uint32_t kDomain = 232;

foresight_msg_JointState state(uint32_t robot, uint64_t seq) {
  foresight_msg_JointState s;
  std::memset(&s, 0, sizeof s);
  s.robot_id = robot;
  s.seq = seq;
  s.q_rad[0] = static_cast<double>(seq);
  return s;
}

TEST(DdsRobotFilter, AReaderOfOneRobotTakesOnlyThatRobotsSamples) {
  Participant p(kDomain, cyclone_xml(config::DdsConfig()));
  Reader<foresight_msg_JointState> mine(p, Profile::kStream, 2);  // robot 2's only
  Reader<foresight_msg_JointState> all(p);                         // every robot's
  Writer<foresight_msg_JointState> w1(p), w2(p);
  for (int i = 0; i < 500 && (w1.matched() < 2 || w2.matched() < 2); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(w1.matched(), 2u);
  ASSERT_EQ(w2.matched(), 2u);

  // Robot 1 first: the filtered reader's waitset must not wake for any of its samples.
  for (uint64_t k = 0; k < 50; ++k) w1.write(state(1, k));
  int all_taken = 0;
  for (int i = 0; i < 200 && all_taken < 50; ++i) {
    all_taken += all.take_each([](const foresight_msg_JointState&) {});
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(all_taken, 50) << "the unfiltered reader is the control: it must see robot 1's samples";
  WaitSet ws(p);
  ws.attach(mine);
  EXPECT_EQ(ws.wait(DDS_MSECS(200)), 0) << "robot 1's samples woke the reader of robot 2";

  for (uint64_t k = 0; k < 50; ++k) {
    w1.write(state(1, 100 + k));
    w2.write(state(2, k));
  }
  uint64_t next = 0;
  int foreign = 0;
  for (int i = 0; i < 200 && next < 50; ++i) {
    ws.wait(DDS_MSECS(50));
    mine.take_each([&](const foresight_msg_JointState& s) {
      if (s.robot_id != 2) ++foreign;
      else if (s.seq == next) ++next;
    });
  }
  EXPECT_EQ(foreign, 0) << "samples of robot 1 reached the reader of robot 2";
  EXPECT_EQ(next, 50u) << "robot 2's samples did not all arrive, in order";
}

}  // namespace
}  // namespace foresight::dds
