// The life cycle a component's Health carries, and the one rule of the end of a run that every
// participant applies (docs/design.md §2.1, step 4): the component driver, the recorder and the
// run's monitor. Pure: the states and what the caller holds come in, nothing is read here.
#pragma once

#include <cstdint>
#include <span>

namespace foresight {

// Component life cycle states carried by Health.state.
enum class LifeState : uint8_t { kStarting = 0, kReady = 1, kRunning = 2, kFinished = 3, kFailed = 4 };

// True once a component's run is over, whichever way it ended (FINISHED or FAILED).
inline bool ended(LifeState s) { return s >= LifeState::kFinished; }

// How the run stands for one participant of one arm.
enum class RunEnd : uint8_t {
  kGoing,        // the plant is still running, or what the participant waits for has not come
  kOver,         // the plant FINISHED, everything through its last step is in, the awaited have ended
  kPlantFailed,  // the plant FAILED: the run is over at once, without its last steps
};

// The end of the run for one participant: kPlantFailed once the plant's Health says FAILED; kOver
// once it says FINISHED, `through_last` (the participant holds what it needs up to the last_seq of
// that FINISHED: every step answered, recorded or seen) and every component of `awaited` has ended;
// kGoing otherwise.
RunEnd run_end(LifeState plant, bool through_last, std::span<const LifeState> awaited = {});

}  // namespace foresight
