// The robot of the gateway tests: the emulator serving on loopback from its own thread, in lockstep
// (one physics step per command frame), ending once its link has been idle for 0.3 s.
#pragma once

#include <thread>

#include "emulator.h"
#include "gateway_config.h"

namespace foresight::gateway::test_robot {

// An emulator in lockstep on an ephemeral loopback port.
inline config::EmulatorConfig emulator_config() {
  config::EmulatorConfig e = default_emulator();
  e.set_listen_port(0);
  e.set_lockstep(true);
  e.set_idle_exit_s(0.3);
  return e;
}

// An emulator running in a thread for the life of the object.
struct Robot {
  explicit Robot(const config::EmulatorConfig& c) : emu(c), th([this] { emu.run(nullptr); }) {}
  ~Robot() { th.join(); }
  Emulator emu;
  std::thread th;
};

}  // namespace foresight::gateway::test_robot
