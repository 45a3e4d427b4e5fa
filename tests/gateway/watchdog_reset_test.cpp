// The gateway's watchdog against held commands and its explicit reset (issue 10): a period in which
// no new command came (the plant driver's hold) does not feed the watchdog (the last valid command
// is replayed for hold_periods, then torque 0), valid commands are refused while it is latched, and
// the reset file or SIGUSR2 clears the latch; torque flows again from the next valid command, never
// from the held one. Lockstep, against the emulator, no DDS.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "emulated_robot.h"
#include "emulator.h"
#include "gateway.h"
#include "gateway_config.h"

namespace foresight::gateway {
namespace {

using test_robot::emulator_config;
using test_robot::Robot;

bool enabled(const Gateway& gw) { return (gw.last_command().flags & kCommandEnable) != 0; }

TEST(GatewayWatchdog, HeldCommandsLatchAfterLatchPeriodsAndOnlyAResetThenANewCommandReEnable) {
  Robot robot(emulator_config());
  config::GatewayConfig g = default_gateway();
  g.set_robot_address("127.0.0.1:" + std::to_string(robot.emu.port()));
  g.set_listen_port(0);
  g.set_reply_timeout_s(0.005);
  const std::string reset = std::string(GATEWAY_TEST_TMP) + "/reset";
  std::remove(reset.c_str());
  g.set_reset_file(reset);
  install_estop_signal();
  Gateway gw(g, false);
  PlantReading r;
  const double tau[2] = {10.0, 1.0};
  const uint32_t hold = g.hold_periods(), latch = g.latch_periods();
  gw.read(&r);
  gw.write(tau);  // period 0: a valid command
  EXPECT_TRUE(enabled(gw));
  // Periods without a new command: the held one goes out for `hold` of them, then torque 0
  // unlatched; the latch_periods-th latches when it ends without a command.
  for (uint32_t p = 1; p <= latch; ++p) {
    gw.read(&r);
    EXPECT_FALSE(gw.watchdog_latched()) << "period " << p;
    gw.hold(tau);
    EXPECT_EQ(enabled(gw), p <= hold) << "period " << p;
  }
  EXPECT_TRUE(gw.watchdog_latched());
  EXPECT_EQ(gw.last_command().torque_dac_counts[0], 0);
  // A new controller's valid commands are refused while latched.
  for (int k = 0; k < 5; ++k) {
    gw.read(&r);
    gw.write(tau);
    EXPECT_FALSE(enabled(gw));
  }
  EXPECT_EQ(gw.counters().watchdog_trips, 1u);
  // The reset file: latch cleared, the file consumed; the held command is not sent after it.
  { std::ofstream(reset) << ""; }
  gw.read(&r);
  gw.hold(tau);
  EXPECT_FALSE(std::filesystem::exists(reset));
  EXPECT_EQ(gw.counters().resets, 1u);
  EXPECT_FALSE(gw.watchdog_latched());
  EXPECT_FALSE(enabled(gw));
  gw.read(&r);
  gw.write(tau);  // the next valid command: torque again
  EXPECT_TRUE(enabled(gw));
  // Latched again (no command for latch_periods), then reset by SIGUSR2.
  for (uint32_t p = 1; p <= latch; ++p) {
    gw.read(&r);
    gw.hold(tau);
  }
  EXPECT_TRUE(gw.watchdog_latched());
  std::raise(SIGUSR2);
  gw.read(&r);
  gw.write(tau);
  EXPECT_FALSE(gw.watchdog_latched());
  EXPECT_TRUE(enabled(gw));
  EXPECT_EQ(gw.counters().watchdog_trips, 2u);
  EXPECT_EQ(gw.counters().resets, 2u);
  EXPECT_EQ(gw.counters().held_periods, 2u * hold);
}

}  // namespace
}  // namespace foresight::gateway
