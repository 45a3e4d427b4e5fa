// The one rule of the end of a run (components/framework/run_end.h), which the component driver,
// the recorder and run's monitor apply: over once the plant has FINISHED, the participant holds
// everything through the plant's last step and whatever it waits for has ended; at once when the
// plant FAILED; never while the plant is still running, whatever else holds.
#include <gtest/gtest.h>

#include <vector>

#include "run_end.h"

namespace foresight {
namespace {

constexpr LifeState kAll[] = {LifeState::kStarting, LifeState::kReady, LifeState::kRunning, LifeState::kFinished,
                              LifeState::kFailed};

TEST(RunEnd, OverOnlyOnceThePlantFinishedEverythingThroughItsLastStepIsInAndTheAwaitedEnded) {
  EXPECT_EQ(run_end(LifeState::kFinished, true), RunEnd::kOver);
  EXPECT_EQ(run_end(LifeState::kFinished, false), RunEnd::kGoing);  // the last steps are still on their way
  const std::vector<LifeState> ended_ones = {LifeState::kFinished, LifeState::kFailed};
  EXPECT_EQ(run_end(LifeState::kFinished, true, ended_ones), RunEnd::kOver);  // a failed component has ended too
  for (LifeState s : {LifeState::kStarting, LifeState::kReady, LifeState::kRunning}) {
    const std::vector<LifeState> waiting = {LifeState::kFinished, s};
    EXPECT_EQ(run_end(LifeState::kFinished, true, waiting), RunEnd::kGoing) << static_cast<int>(s);
  }
}

TEST(RunEnd, ThePlantsFailureEndsTheRunAtOnceAndNothingElseDoesWhileItRuns) {
  for (bool through : {false, true})
    for (LifeState other : kAll) {
      const std::vector<LifeState> awaited = {other};
      EXPECT_EQ(run_end(LifeState::kFailed, through, awaited), RunEnd::kPlantFailed);
      for (LifeState plant : {LifeState::kStarting, LifeState::kReady, LifeState::kRunning})
        EXPECT_EQ(run_end(plant, through, awaited), RunEnd::kGoing) << static_cast<int>(plant);
    }
}

TEST(RunEnd, EndedMeansFinishedOrFailed) {
  for (LifeState s : kAll) EXPECT_EQ(ended(s), s == LifeState::kFinished || s == LifeState::kFailed);
}

}  // namespace
}  // namespace foresight
