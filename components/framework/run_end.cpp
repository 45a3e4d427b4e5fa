#include "run_end.h"

namespace foresight {

RunEnd run_end(LifeState plant, bool through_last, std::span<const LifeState> awaited) {
  if (plant == LifeState::kFailed) return RunEnd::kPlantFailed;
  if (plant != LifeState::kFinished || !through_last) return RunEnd::kGoing;
  for (LifeState s : awaited)
    if (!ended(s)) return RunEnd::kGoing;
  return RunEnd::kOver;
}

}  // namespace foresight
