// The robot of the gateway tests: the emulator serving on loopback from its own thread, in lockstep
// (one physics step per command frame), stopped when the test is done with it.
#pragma once

#include <atomic>
#include <thread>

#include "emulator.h"
#include "gateway_config.h"

namespace foresight::gateway::test_robot {

// An emulator in lockstep on an ephemeral loopback port.
inline config::EmulatorConfig emulator_config() {
  config::EmulatorConfig e = default_emulator();
  e.set_listen_port(0);
  e.set_lockstep(true);
  return e;
}

// An emulator running in a thread until stop() or the end of the object's life.
struct Robot {
  explicit Robot(const config::EmulatorConfig& c) : emu(c), th([this] { rc = emu.run(&stopping); }) {}
  ~Robot() { stop(); }
  // Ends the emulator's run and waits for it: its counters may be read after.
  void stop() {
    stopping.store(true);
    if (th.joinable()) th.join();
  }
  Emulator emu;
  std::atomic<bool> stopping{false};
  int rc = -1;
  std::thread th;
};

}  // namespace foresight::gateway::test_robot
