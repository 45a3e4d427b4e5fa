// The emulator's idle limit (issue 25 item 3): never shorter than the slowest start a gateway
// tolerates, so a slow start's reset still finds the robot; in real time the end of the gateway's
// run still ends the emulator's at once; and `run` generates configurations that keep the rule.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include "config.h"
#include "emulated_robot.h"
#include "emulator.h"
#include "gateway.h"
#include "gateway_config.h"

namespace foresight::gateway {
namespace {

using Clock = std::chrono::steady_clock;
using test_robot::emulator_config;
using test_robot::Robot;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

TEST(EmulatorIdle, AnIdleLimitShorterThanTheSlowestStartIsRefused) {
  auto refusal = [](const std::string& text) {
    config::EmulatorConfig e = default_emulator();
    ConfigSource src("emu.textproto", text);
    try {
      merge_text("emu.textproto", text, &e, &src);
      validate(e, &src);
    } catch (const ConfigError& err) {
      return std::string(err.what());
    }
    return std::string();
  };
  // The default runtime: 20 s of discovery, then 20 s for the reset's answer.
  EXPECT_DOUBLE_EQ(slowest_start_s(default_runtime()), 40.0);
  const std::string one = refusal("idle_exit_s: 1\n");
  EXPECT_NE(one.find("emu.textproto:1"), std::string::npos) << one;
  EXPECT_NE(one.find("idle_exit_s"), std::string::npos) << one;
  EXPECT_NE(one.find("shorter than the slowest start a gateway of this runtime tolerates, 40 s"), std::string::npos) << one;
  EXPECT_EQ(refusal("idle_exit_s: 0\n"), "");
  EXPECT_EQ(refusal("idle_exit_s: 40\n"), "");
  EXPECT_EQ(refusal("plant { runtime { start_timeout_s: 0.2 } }\nidle_exit_s: 1.2\n"), "");
  EXPECT_NE(refusal("gateway_address: \"nowhere\"\n").find("gateway_address"), std::string::npos);
  // Unchecked, it still never leaves sooner: the limit is at least the slowest start.
  config::EmulatorConfig e = default_emulator();
  e.set_idle_exit_s(1.0);
  EXPECT_DOUBLE_EQ(emulator_idle_limit_s(e), 40.0);
  e.set_idle_exit_s(60.0);
  EXPECT_DOUBLE_EQ(emulator_idle_limit_s(e), 60.0);
}

// The failure of issue 25: the generated emulator left after 1 s with 0 steps while a loaded start
// was slower. A gateway that comes 1.5 s late (within its runtime's 2 s) is served.
TEST(EmulatorIdle, AGatewayThatStartsLateWithinItsToleranceIsServed) {
  config::EmulatorConfig ec = emulator_config();
  ec.mutable_plant()->mutable_runtime()->set_start_timeout_s(1.0);  // slowest start: 1 + 1 s
  Robot robot(ec);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  config::GatewayConfig g = default_gateway();
  *g.mutable_runtime() = ec.plant().runtime();
  g.set_robot_address("127.0.0.1:" + std::to_string(robot.emu.port()));
  g.set_listen_port(0);
  g.set_reply_timeout_s(0.005);
  Gateway gw(g, false);
  PlantReading r;
  for (int k = 0; k < 100; ++k) {
    gw.read(&r);
    const double tau[2] = {1.0, 0.0};
    gw.write(tau);
  }
  EXPECT_EQ(gw.counters().missing, 0u) << gw.health().message;
  robot.stop();
  EXPECT_EQ(robot.emu.counters().steps, 100u);
}

// With no gateway at all, the emulator leaves after its limit, not before.
TEST(EmulatorIdle, WithNoGatewayItLeavesAfterTheSlowestStart) {
  config::EmulatorConfig ec = emulator_config();
  ec.mutable_plant()->mutable_runtime()->set_start_timeout_s(0.2);  // slowest start: 0.2 + 1 s
  Emulator emu(ec);
  const auto t0 = Clock::now();
  EXPECT_EQ(emu.run(nullptr), 0);
  const double waited = seconds_since(t0);
  EXPECT_GE(waited, 1.2);
  EXPECT_LT(waited, 3.0);
}

// Real time: the run's steps served and the gateway gone, the emulator ends within a fraction of a
// second (not after the long idle limit); a gateway that re-arms its link mid-run gets the reset's
// answer.
TEST(EmulatorIdle, RealTimeEndsSoonAfterTheGatewaysRun) {
  config::EmulatorConfig ec = default_emulator();
  ec.set_listen_port(0);
  ec.mutable_plant()->mutable_runtime()->set_duration_s(0.3);
  Emulator emu(ec);
  int rc = -1;
  Clock::time_point ended;
  std::thread th([&] {
    rc = emu.run(nullptr);
    ended = Clock::now();
  });
  Clock::time_point gateway_gone;
  {
    config::GatewayConfig g = default_gateway();
    *g.mutable_runtime() = ec.plant().runtime();
    g.mutable_runtime()->set_clock(config::REALTIME);
    g.set_robot_address("127.0.0.1:" + std::to_string(emu.port()));
    g.set_listen_port(0);
    Gateway gw(g, true);
    PlantReading r;
    auto next = Clock::now();
    for (int k = 0; k < 400; ++k) {
      gw.read(&r);
      const double tau[2] = {0.0, 0.0};
      gw.write(tau);
      if (k == 100) gw.reset();  // throws if the robot does not answer
      next += std::chrono::milliseconds(1);
      std::this_thread::sleep_until(next);
    }
    EXPECT_GT(gw.counters().state_frames, 200u) << gw.health().message;
    gateway_gone = Clock::now();
  }
  th.join();
  EXPECT_EQ(rc, 0);
  const double after = std::chrono::duration<double>(ended - gateway_gone).count();
  std::printf("emulator ended %.3f s after the gateway\n", after);
  EXPECT_LT(after, 1.0);
  EXPECT_GT(emu.counters().steps, 300u);
}

// `run --plant gateway` writes configurations that keep the rule: the emulator's idle limit is no
// shorter than the slowest start of the gateway's runtime, and it takes commands from its gateway.
TEST(EmulatorIdle, TheGeneratedEmulatorConfigKeepsTheRule) {
  for (const char* mode : {"", " --realtime"}) {
    SCOPED_TRACE(mode);
    const std::string out = std::string(GATEWAY_TEST_TMP) + "/idle_configs" + (*mode ? "_rt" : "");
    const std::string cmd = std::string(FORESIGHT_EXE) + " run --plant gateway --configs-only --quiet --domain 189" + mode +
                            " --out " + out + " > " + out + ".log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << out << ".log";
    const config::EmulatorConfig e = load_config(out + "/emulator.textproto", default_emulator());  // validated
    const config::GatewayConfig g = load_config(out + "/gateway.textproto", default_gateway());
    EXPECT_GE(emulator_idle_limit_s(e), slowest_start_s(g.runtime()));
    EXPECT_TRUE(e.idle_exit_s() == 0 || e.idle_exit_s() >= slowest_start_s(g.runtime())) << e.idle_exit_s();
    EXPECT_EQ(e.gateway_address(), "127.0.0.1:" + std::to_string(g.listen_port()));
    EXPECT_EQ(g.robot_address(), "127.0.0.1:" + std::to_string(e.listen_port()));
  }
}

}  // namespace
}  // namespace foresight::gateway
