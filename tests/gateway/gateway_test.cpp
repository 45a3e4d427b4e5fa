// The gateway against the emulator over loopback UDP, in lockstep (deterministic), without DDS:
// equivalence with the sim plant, each injected fault detected and counted, the safety rules.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <thread>

#include "emulator.h"
#include "gateway.h"
#include "gateway_config.h"
#include "plant/plant_config.h"
#include "plant/sim_plant.h"

namespace foresight::gateway {
namespace {

config::EmulatorConfig emulator_config() {
  config::EmulatorConfig e = default_emulator();
  e.set_listen_port(0);
  e.set_lockstep(true);
  e.set_idle_exit_s(0.3);
  return e;
}

config::GatewayConfig gateway_config(uint16_t port) {
  config::GatewayConfig g = default_gateway();
  g.set_robot_address("127.0.0.1:" + std::to_string(port));
  g.set_listen_port(0);
  g.set_reply_timeout_s(0.005);
  g.set_dead_link_frames(20);
  return g;
}

// The emulator served on its own thread for one test.
struct Robot {
  explicit Robot(const config::EmulatorConfig& c) : emu(c), th([this] { emu.run(nullptr); }) {}
  ~Robot() { th.join(); }
  Emulator emu;
  std::thread th;
};

double torque(int k, int j) { return j == 0 ? 20.0 * std::sin(0.01 * k) : 3.0 * std::cos(0.013 * k); }

// Every command the gateway sent is within the DAC's range and the torque limits.
void expect_safe(const Gateway& gw, const config::GatewayConfig& g) {
  const CommandFrame& c = gw.last_command();
  const auto cal = default_calibration();
  for (int i = 0; i < 2; ++i) {
    EXPECT_LE(std::abs(c.torque_dac_counts[i]), 127);
    EXPECT_LE(std::abs(c.torque_dac_counts[i] * cal.torque_nm_per_count(i)), g.torque_limit_nm(i) + 1e-9);
  }
  if (gw.watchdog_latched() || gw.health().failed) {
    EXPECT_EQ(c.flags & kCommandEnable, 0);
    EXPECT_EQ(c.torque_dac_counts[0], 0);
    EXPECT_EQ(c.torque_dac_counts[1], 0);
  }
}

TEST(Gateway, SameJointStateAsTheSimPlantWithinQuantization) {
  const config::EmulatorConfig ec = emulator_config();
  Robot robot(ec);
  Gateway gw(gateway_config(robot.emu.port()), false);
  plant::SimPlant sim(ec.plant());
  const plant::PlantModel& m = sim.model();
  PlantReading a, b;
  double worst_q = 0, worst_qd = 0, worst_f = 0;
  for (int k = 0; k < 600; ++k) {
    gw.read(&a);
    sim.read(&b);
    for (int i = 0; i < 2; ++i) {
      const double count = 2.0 * std::numbers::pi / m.counts_per_rev[i];
      worst_q = std::max(worst_q, std::abs(a.joint_state.q_rad[i] - b.joint_state.q_rad[i]) / count);
      worst_qd = std::max(worst_qd, std::abs(a.joint_state.qd_rad_s[i] - b.joint_state.qd_rad_s[i]));
      worst_f = std::max(worst_f, std::abs(a.raw_wrench.force_n[i] - b.raw_wrench.force_n[i]) / m.force_adc.lsb);
    }
    EXPECT_EQ(a.raw_wrench.fresh, b.raw_wrench.fresh) << k;
    const double tau[2] = {torque(k, 0), torque(k, 1)};
    gw.write(tau);
    sim.write(tau);
  }
  EXPECT_LE(worst_q, 1e-6);   // the same counts (rounding of counts ↔ rad only)
  EXPECT_LE(worst_qd, 1e-6);  // the same velocity filter on the same angles
  EXPECT_LE(worst_f, 0.5);    // within one ADC step
  EXPECT_EQ(gw.counters().missing, 0u);
  EXPECT_EQ(gw.counters().bad_checksum, 0u);
}

struct FaultCase {
  const char* name;
  void (*set)(config::EmulatorFaults*);
  uint64_t (*count)(const GatewayCounters&);
  bool fails;  // the link is declared dead
};

const FaultCase kFaults[] = {
    {"lost", [](config::EmulatorFaults* f) { f->set_lost(0.05); }, [](const GatewayCounters& n) { return n.missing; }, false},
    {"delayed", [](config::EmulatorFaults* f) { f->set_delayed(0.05); f->set_delay_frames(3); },
     [](const GatewayCounters& n) { return n.missing + n.out_of_order; }, false},
    {"duplicated", [](config::EmulatorFaults* f) { f->set_duplicated(0.05); },
     [](const GatewayCounters& n) { return n.out_of_order; }, false},
    {"reordered", [](config::EmulatorFaults* f) { f->set_reordered(0.05); },
     [](const GatewayCounters& n) { return n.out_of_order; }, false},
    {"corrupted", [](config::EmulatorFaults* f) { f->set_corrupted(0.05); },
     [](const GatewayCounters& n) { return n.bad_checksum; }, false},
    {"frozen", [](config::EmulatorFaults* f) { f->set_frozen_from_frame(100); f->set_frozen_frames(100); },
     [](const GatewayCounters& n) { return n.frozen; }, false},
    {"dead", [](config::EmulatorFaults* f) { f->set_dead_from_frame(150); },
     [](const GatewayCounters& n) { return n.missing; }, true},
};

TEST(Gateway, EachInjectedFaultIsDetectedCountedAndSafe) {
  for (const FaultCase& fc : kFaults) {
    SCOPED_TRACE(fc.name);
    config::EmulatorConfig ec = emulator_config();
    ec.set_seed(7);
    fc.set(ec.mutable_faults());
    Robot robot(ec);
    const config::GatewayConfig g = gateway_config(robot.emu.port());
    Gateway gw(g, false);
    PlantReading r;
    for (int k = 0; k < 400; ++k) {
      gw.read(&r);
      for (int i = 0; i < 2; ++i) {
        EXPECT_TRUE(std::isfinite(r.joint_state.q_rad[i]));
        EXPECT_TRUE(std::isfinite(r.joint_state.qd_rad_s[i]));
      }
      const double tau[2] = {torque(k, 0), torque(k, 1)};
      gw.write(tau);
      expect_safe(gw, g);
    }
    EXPECT_GT(fc.count(gw.counters()), 0u) << gw.health().message;
    EXPECT_EQ(gw.health().failed, fc.fails) << gw.health().message;
    EXPECT_GT(gw.health().faults, 0u);
    if (fc.fails) {
      EXPECT_EQ(gw.last_command().flags & kCommandEnable, 0);
    }
  }
}

TEST(Gateway, WatchdogLatchesOnAMissingCommandUntilReset) {
  Robot robot(emulator_config());
  const config::GatewayConfig g = gateway_config(robot.emu.port());
  Gateway gw(g, false);
  PlantReading r;
  const double tau[2] = {10.0, 1.0};
  gw.read(&r);
  gw.write(tau);
  EXPECT_NE(gw.last_command().flags & kCommandEnable, 0);
  gw.read(&r);  // one period without a command: still armed
  EXPECT_FALSE(gw.watchdog_latched());
  gw.read(&r);  // two: latched
  EXPECT_TRUE(gw.watchdog_latched());
  for (int k = 0; k < 5; ++k) {
    gw.write(tau);
    EXPECT_EQ(gw.last_command().flags & kCommandEnable, 0);
    EXPECT_EQ(gw.last_command().torque_dac_counts[0], 0);
    gw.read(&r);
  }
  EXPECT_EQ(gw.counters().watchdog_trips, 1u);
  gw.reset();
  gw.read(&r);
  gw.write(tau);
  EXPECT_FALSE(gw.watchdog_latched());
  EXPECT_NE(gw.last_command().flags & kCommandEnable, 0);
}

TEST(Gateway, LimitsNonFiniteAndEmergencyStop) {
  Robot robot(emulator_config());
  config::GatewayConfig g = gateway_config(robot.emu.port());
  g.set_torque_rate_limit_nm_s(5000.0);  // 5 N·m per period
  const std::string estop = std::string(GATEWAY_TEST_TMP) + "/estop";
  std::remove(estop.c_str());
  g.set_estop_file(estop);
  Gateway gw(g, false);
  const auto cal = default_calibration();
  PlantReading r;
  gw.read(&r);
  const double big[2] = {1000.0, -1000.0};
  gw.write(big);  // rate limited from 0
  EXPECT_NEAR(gw.last_command().torque_dac_counts[0] * cal.torque_nm_per_count(0), 5.0, cal.torque_nm_per_count(0));
  for (int k = 0; k < 40; ++k) {
    gw.read(&r);
    gw.write(big);
    expect_safe(gw, g);
  }
  EXPECT_EQ(gw.last_command().torque_dac_counts[0], 127);  // torque limit reached, never beyond
  EXPECT_GT(gw.counters().torque_clamped, 0u);
  EXPECT_GT(gw.counters().rate_clamped, 0u);
  gw.read(&r);
  const double nan[2] = {std::nan(""), INFINITY};
  gw.write(nan);
  EXPECT_EQ(gw.counters().nonfinite, 1u);
  EXPECT_EQ(gw.last_command().torque_dac_counts[1], 0);
  { std::ofstream(estop) << "stop\n"; }
  gw.read(&r);
  gw.write(big);
  EXPECT_EQ(gw.last_command().flags & kCommandEnable, 0);
  std::remove(estop.c_str());
  gw.read(&r);
  gw.write(big);  // latched: the file's removal does not re-arm
  EXPECT_EQ(gw.last_command().flags & kCommandEnable, 0);
  EXPECT_GE(gw.counters().estop, 2u);
}

TEST(Gateway, LockstepRunsAreBitIdentical) {
  auto run = [] {
    Robot robot(emulator_config());
    Gateway gw(gateway_config(robot.emu.port()), false);
    PlantReading r;
    std::ostringstream s;
    for (int k = 0; k < 300; ++k) {
      gw.read(&r);
      s << std::hexfloat << r.joint_state.q_rad[0] << ' ' << r.joint_state.qd_rad_s[1] << ' ' << r.raw_wrench.force_n[0] << '\n';
      const double tau[2] = {torque(k, 0), torque(k, 1)};
      gw.write(tau);
    }
    return s.str();
  };
  EXPECT_EQ(run(), run());
}

// End to end: `foresight run --plant gateway` in lockstep, every component its own process.
TEST(GatewayE2E, RunThroughTheGatewayIsMeasured) {
  const std::string out = std::string(GATEWAY_TEST_TMP) + "/e2e_run";
  const std::string cmd = std::string(FORESIGHT_EXE) + " run --plant gateway --quiet --no-record --domain 187 --out " +
                          out + " --plant-set 'runtime { duration_s: 1.5 }' > " + out + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << out << ".log";
  std::ifstream f(out + "/measures.json");
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_NE(ss.str().find("\"source\": \"measured\""), std::string::npos) << ss.str();
}

}  // namespace
}  // namespace foresight::gateway
