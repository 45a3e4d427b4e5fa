// The plant driver: runs any PlantInterface (sim plant, hardware gateway) over DDS. It owns the
// lockstep master (publish step k, wait for the command of step k, apply it) and the real-time tick
// (publish, wait for the command until the next tick, else hold the last and count a deadline miss).
#pragma once

#include <string>
#include <vector>

#include "config.pb.h"
#include "plant_interface.h"

namespace foresight {

// How the plant driver runs.
struct PlantDriverOptions {
  std::string name = "plant";          // Health key: components end their run on the plant's Health
  std::vector<std::string> wait_for;   // components awaited (READY) before step 0
};

// Runs `plant` for runtime.duration_s: READY, the wait for o.wait_for, the plant's activate(), then
// steps 0..N. Returns the exit code: 0 when the run ended, 1 if a component was not ready, the plant
// could not activate, a lockstep command never came, or the plant failed; 130 on a stop.
int run_plant(PlantInterface& plant, const config::RuntimeConfig& rt, const config::DdsConfig& dds,
              const PlantDriverOptions& o);

}  // namespace foresight
