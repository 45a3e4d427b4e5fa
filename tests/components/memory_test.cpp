// The in-memory loop (components/framework/memory.h MemLoop) with a fake plant: the seam's activate
// step once before the first read, then in lockstep each step's state read, the components run,
// and that step's answer written; a plant that cannot activate fails the run with its reason and
// is never read.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "fake_plant.h"
#include "memory.h"

namespace foresight {
namespace {

using fakes::Echo;
using fakes::FakePlant;

TEST(MemLoop, ActivatesThePlantOnceThenAnswersEveryStepInLockstep) {
  FakePlant plant(/*truth=*/true);
  Echo echo;
  MemLoop loop(plant, 1, 0.001);
  loop.add(echo);
  std::string why;
  ASSERT_TRUE(loop.run(10, &why)) << why;
  ASSERT_FALSE(plant.log.empty());
  EXPECT_EQ(plant.log.front(), "activate");
  EXPECT_EQ(std::count(plant.log.begin(), plant.log.end(), "activate"), 1);
  EXPECT_EQ(plant.reads, 11u);
  ASSERT_EQ(plant.written.size(), 10u);
  for (uint64_t k = 0; k < 10; ++k) EXPECT_EQ(plant.written[k][0], 1000.0 * (1e-3 * static_cast<double>(k))) << k;
  EXPECT_EQ(loop.steps_done(), 11u);
}

TEST(MemLoop, APlantThatCannotActivateFailsTheRunBeforeAnyRead) {
  FakePlant plant(false);
  plant.activate_error = "no robot";
  Echo echo;
  MemLoop loop(plant, 1, 0.001);
  loop.add(echo);
  std::string why;
  EXPECT_FALSE(loop.run(10, &why));
  EXPECT_EQ(why, "no robot");
  EXPECT_EQ(plant.reads, 0u);
}

}  // namespace
}  // namespace foresight
