// The plant driver (components/dds/plant_driver.h run_plant) with a fake PlantInterface, over a
// loopback DDS domain, with an echo component run by the component driver (run_component) and an
// observer in processes of their own (plant_driver_peer.cpp; one domain per process): the seam's activate() comes once, before the first read and after the components
// it waits for are ready; in lockstep the plant reads steps 0..N and writes each step's command,
// the one that answers that step's state, in order; truth is published only by a plant that has it;
// a plant that cannot activate, fails in the run, or ends in a fault fails the run with its reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fake_plant.h"
#include "fixtures/shell.h"
#include "plant_driver.h"
#include "plant_interface.h"
#include "runtime.h"

namespace foresight {
namespace {

using fakes::Echo;
using fakes::FakePlant;

constexpr uint32_t kDomain = 97;  // this suite's own DDS domain (loopback)
using fakes::kSteps;

const std::string kPeer = PLANT_DRIVER_PEER;

// What one run of the fake plant against the echo gave, and what an observer saw of it.
struct Outcome {
  int plant_rc = -1, echo_rc = -1;
  LifeState plant_state = LifeState::kStarting;  // the plant's last Health state, as the observer saw it
  std::string failure;                           // the observer's first_failure()
  uint64_t truth_samples = 0;                    // PlantTruth samples the observer got
};

// What the observer printed: the plant's last state, its truth samples and the first failure.
void read_observer(const std::string& seen, Outcome* out) {
  std::istringstream in(seen);
  std::string key;
  while (in >> key) {
    if (key == "state") {
      int s = 0;
      in >> s;
      out->plant_state = static_cast<LifeState>(s);
    } else if (key == "truth") {
      in >> out->truth_samples;
    } else if (key == "failure") {
      std::getline(in, out->failure);
    }
  }
}

// Runs `plant` under run_plant here, the echo component and an observer each in its process.
Outcome run(FakePlant& plant, config::ClockMode clock = config::LOCKSTEP) {
  Outcome out;
  const std::string args = " " + std::to_string(kDomain) + (clock == config::REALTIME ? " realtime" : " lockstep");
  std::string echo_log, seen;
  std::thread echo([&] { out.echo_rc = fixtures::sh(kPeer + " echo" + args, &echo_log); });
  std::thread observer([&] { fixtures::sh(kPeer + " observe" + args, &seen, false); });
  config::DdsConfig dds;
  dds.set_domain_id(kDomain);
  PlantDriverOptions o;
  o.name = "plant";
  o.wait_for = {"echo", "observer"};
  out.plant_rc = run_plant(plant, fakes::runtime(clock), dds, o);
  echo.join();
  observer.join();
  read_observer(seen, &out);
  return out;
}

TEST(PlantDriver, LockstepActivatesOnceThenWritesEachStepsAnswerInOrder) {
  FakePlant plant(/*truth=*/false);
  const Outcome r = run(plant);
  EXPECT_EQ(r.plant_rc, 0) << r.failure;
  EXPECT_EQ(r.echo_rc, 0);
  EXPECT_EQ(r.plant_state, LifeState::kFinished);
  ASSERT_FALSE(plant.log.empty());
  EXPECT_EQ(plant.log.front(), "activate");
  EXPECT_EQ(std::count(plant.log.begin(), plant.log.end(), "activate"), 1);
  EXPECT_EQ(std::count(plant.log.begin(), plant.log.end(), "reset"), 0);  // activate is the fake's own
  EXPECT_EQ(plant.reads, kSteps + 1);  // steps 0..N: the final state is read, not integrated
  EXPECT_TRUE(plant.held.empty());    // lockstep never holds
  ASSERT_EQ(plant.written.size(), kSteps);
  for (uint64_t k = 0; k < kSteps; ++k) {
    const double q = 1e-3 * static_cast<double>(k);  // the fake's state at step k
    EXPECT_EQ(plant.written[k][0], 1000.0 * q) << k;   // step k's answer, bit for bit
    EXPECT_EQ(plant.written[k][1], 1000.0 * -q) << k;
  }
  // Each write follows the read of its step: read, write, read, write, ..., read.
  for (size_t i = 1; i < plant.log.size(); ++i) EXPECT_EQ(plant.log[i], i % 2 == 1 ? "read" : "write") << i;
  EXPECT_EQ(r.truth_samples, 0u);  // hardware has no truth, and none is published
}

TEST(PlantDriver, APlantWithTruthPublishesItEveryStep) {
  FakePlant plant(/*truth=*/true);
  const Outcome r = run(plant);
  EXPECT_EQ(r.plant_rc, 0) << r.failure;
  EXPECT_EQ(r.truth_samples, kSteps + 1);
}

TEST(PlantDriver, APlantThatCannotActivateFailsTheRunWithItsReasonBeforeAnyStep) {
  FakePlant plant(false);
  plant.activate_error = "the robot at 10.0.0.2:15000 did not answer a reset within 1 s";
  const Outcome r = run(plant);
  EXPECT_EQ(r.plant_rc, 1);
  EXPECT_EQ(r.echo_rc, 0);  // the component ends on the plant's FAILED
  EXPECT_EQ(r.plant_state, LifeState::kFailed);
  EXPECT_NE(r.failure.find("did not answer a reset"), std::string::npos) << r.failure;
  EXPECT_EQ(plant.reads, 0u);
  EXPECT_TRUE(plant.written.empty());
}

TEST(PlantDriver, APlantThatFailsInTheRunOrEndsInAFaultFailsItWithItsMessage) {
  FakePlant dies(false);
  dies.fail_after = 5;
  const Outcome a = run(dies);
  EXPECT_EQ(a.plant_rc, 1);
  EXPECT_EQ(dies.written.size(), 5u);  // nothing after the failure
  EXPECT_NE(a.failure.find("fake: the link died"), std::string::npos) << a.failure;

  FakePlant latched(false);
  latched.end_fault_ = "the watchdog latched in period 12 and was not reset";
  const Outcome b = run(latched);
  EXPECT_EQ(b.plant_rc, 1);
  EXPECT_EQ(latched.written.size(), kSteps);  // the run went on to its end
  EXPECT_NE(b.failure.find("watchdog latched"), std::string::npos) << b.failure;
}

TEST(PlantDriver, RealTimeEveryPeriodIsAWriteOrAHold) {
  FakePlant plant(false);
  const Outcome r = run(plant, config::REALTIME);
  EXPECT_EQ(r.plant_rc, 0) << r.failure;
  EXPECT_EQ(plant.log.front(), "activate");
  EXPECT_EQ(plant.reads, kSteps + 1);
  EXPECT_EQ(plant.written.size() + plant.held.size(), kSteps);
  // A written command is the answer to a step's state, never made up, and the steps answered rise.
  double last = -1.0;
  for (const auto& t : plant.written) {
    bool some_step = false;
    for (uint64_t k = 0; k <= kSteps && !some_step; ++k) some_step = t[0] == 1000.0 * (1e-3 * static_cast<double>(k));
    EXPECT_TRUE(some_step) << t[0];
    EXPECT_EQ(t[1], -t[0]);
    EXPECT_GE(t[0], last);  // before the first answer the driver writes 0 N·m
    last = t[0];
  }
}

// Runs `plant` under run_plant here with `members` composed into it (no echo process), and an
// observer in its process.
Outcome run_composed(FakePlant& plant, std::vector<Component*> members, std::vector<std::string> wait_for) {
  Outcome out;
  const std::string args = " " + std::to_string(kDomain) + " lockstep";
  std::string seen;
  std::thread observer([&] { fixtures::sh(kPeer + " observe" + args, &seen, false); });
  config::DdsConfig dds;
  dds.set_domain_id(kDomain);
  PlantDriverOptions o;
  o.name = "plant";
  o.wait_for = std::move(wait_for);
  for (Component* c : members) o.members.push_back({c, fakes::runtime(config::LOCKSTEP), dds});
  out.plant_rc = run_plant(plant, fakes::runtime(config::LOCKSTEP), dds, o);
  observer.join();
  read_observer(seen, &out);
  return out;
}

TEST(PlantDriver, AComposedComponentAnswersEachStepInMemoryWithTheSameCommands) {
  FakePlant plant(false);
  Echo echo;
  // The plant waits for the echo's READY as for a process's: the member publishes its own Health.
  const Outcome r = run_composed(plant, {&echo}, {"echo", "observer"});
  EXPECT_EQ(r.plant_rc, 0) << r.failure;
  EXPECT_EQ(r.plant_state, LifeState::kFinished);
  ASSERT_EQ(plant.written.size(), kSteps);
  for (uint64_t k = 0; k < kSteps; ++k) {
    EXPECT_EQ(plant.written[k][0], 1e-3 * static_cast<double>(k) * 1000.0) << k;
    EXPECT_EQ(plant.written[k][1], -1e-3 * static_cast<double>(k) * 1000.0) << k;
  }
  EXPECT_TRUE(plant.held.empty());
}

TEST(PlantDriver, AComposedComponentThatThrowsFailsTheProcessNamingIt) {
  FakePlant plant(false);
  Echo echo(/*throw_at=*/7);
  const Outcome r = run_composed(plant, {&echo}, {"echo", "observer"});
  EXPECT_EQ(r.plant_rc, 1);
  EXPECT_EQ(r.plant_state, LifeState::kFailed);
  EXPECT_NE(r.failure.find("echo failed: the law diverged at step 7"), std::string::npos) << r.failure;
  EXPECT_EQ(plant.written.size(), 7u);  // nothing after the failure
}

}  // namespace
}  // namespace foresight
