// The plant driver: runs any PlantInterface (sim plant, hardware gateway) over DDS. It owns the
// lockstep master (publish step k, wait for the command of step k, apply it) and the real-time tick
// (publish, wait for the command until the next tick, else hold the last and count a deadline miss).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "component.h"
#include "config.pb.h"
#include "plant_interface.h"

namespace foresight {

// A component composed into the plant's process: run on the plant's thread, after each state.
struct ComposedMember {
  Component* component = nullptr;  // not owned
  config::RuntimeConfig runtime;   // its own (robot id, clock)
  config::DdsConfig dds;           // its own (the process's domain is the plant's)
};

// How the plant driver runs.
struct PlantDriverOptions {
  std::string name = "plant";          // Health key: components end their run on the plant's Health
  std::vector<std::string> wait_for;   // components awaited (READY) before step 0
  // Components composed with the plant (`foresight group`): each has its own Health; their inputs
  // from each other and from the plant are delivered in memory, the rest over DDS, and every
  // output of the process is written to DDS as well. They step in order after each state, until
  // none can; one that throws fails the process, named.
  std::vector<ComposedMember> members;
};

// A plant process's parts, made from its configuration file (the sim plant's, the gateway's).
struct PlantParts {
  std::unique_ptr<PlantInterface> plant;
  config::RuntimeConfig runtime;
  config::DdsConfig dds;
  PlantDriverOptions options;
  std::function<void()> after;  // what the process does once its run is over (counts, summaries); may be empty
};

// Runs `plant` for runtime.duration_s: READY, the wait for o.wait_for, the plant's activate(), then
// steps 0..N. Returns the exit code: 0 when the run ended, 1 if a component was not ready, the plant
// could not activate, a lockstep command never came, or the plant failed; 130 on a stop.
int run_plant(PlantInterface& plant, const config::RuntimeConfig& rt, const config::DdsConfig& dds,
              const PlantDriverOptions& o);

}  // namespace foresight
