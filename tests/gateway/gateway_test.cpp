// The gateway against the emulator over loopback UDP, in lockstep (deterministic), without DDS:
// equivalence with the sim plant, each injected fault detected and counted, the safety rules.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <thread>

#include "emulated_robot.h"
#include "emulator.h"
#include "gateway.h"
#include <Eigen/LU>

#include "config.h"
#include "gateway_config.h"
#include "plant/arm.h"
#include "plant/plant_config.h"
#include "plant/sim_plant.h"

namespace foresight::gateway {
namespace {

using test_robot::emulator_config;
using test_robot::Robot;

config::GatewayConfig gateway_config(uint16_t port) {
  config::GatewayConfig g = default_gateway();
  g.set_robot_address("127.0.0.1:" + std::to_string(port));
  g.set_listen_port(0);
  g.set_reply_timeout_s(0.005);
  g.set_dead_link_frames(20);
  return g;
}

// The emulator served on its own thread for one test.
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
  EXPECT_EQ(gw.counters().implausible, 0u);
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
    EXPECT_EQ(gw.counters().implausible, 0u) << "a link fault taken for an impossible reading: " << gw.health().message;
    EXPECT_EQ(gw.counters().foreign, 0u);
    EXPECT_EQ(gw.health().failed, fc.fails) << gw.health().message;
    EXPECT_EQ(gw.failed(), fc.fails);
    EXPECT_GT(gw.health().faults, 0u);
    // Health carries 255 characters: the cause comes first and only counters that moved follow.
    EXPECT_LE(gw.health().message.size(), 255u) << gw.health().message;
    if (fc.fails) {
      EXPECT_EQ(gw.health().message.rfind("link dead", 0), 0u) << gw.health().message;
      EXPECT_EQ(gw.last_command().flags & kCommandEnable, 0);
    }
  }
}

// One period without a new command is a deadline miss (the held command goes out); the next
// period's command keeps the watchdog quiet.
TEST(Gateway, ASingleMissedPeriodDoesNotLatchTheWatchdog) {
  Robot robot(emulator_config());
  const config::GatewayConfig g = gateway_config(robot.emu.port());
  Gateway gw(g, false);
  PlantReading r;
  const double tau[2] = {10.0, 1.0};
  for (int k = 0; k < 20; ++k) {
    gw.read(&r);
    if (k % 2) gw.hold(tau);  // every other period late
    else gw.write(tau);
    EXPECT_FALSE(gw.watchdog_latched()) << "period " << k;
    EXPECT_NE(gw.last_command().flags & kCommandEnable, 0) << "period " << k;
  }
  EXPECT_EQ(gw.counters().watchdog_trips, 0u);
}

// The watchdog on FCI's terms with the defaults (hold 5, latch 20): a controller that stops
// answering gets its last command replayed for 5 periods, torque 0 from the 6th (hold_periods + 1)
// without a latch, and the latch in the 20th, until a reset.
TEST(Gateway, WatchdogHoldsThenZeroesThenLatchesOnAMissingCommandUntilReset) {
  Robot robot(emulator_config());
  const config::GatewayConfig g = gateway_config(robot.emu.port());
  ASSERT_EQ(g.hold_periods(), 5u);
  ASSERT_EQ(g.latch_periods(), 20u);
  Gateway gw(g, false);
  PlantReading r;
  const double tau[2] = {10.0, 1.0};
  gw.read(&r);
  gw.write(tau);  // period 0: the last valid command
  const CommandFrame valid = gw.last_command();
  EXPECT_NE(valid.flags & kCommandEnable, 0);
  for (int p = 1; p <= 25; ++p) {
    gw.read(&r);
    if (p == 20) {
      EXPECT_FALSE(gw.watchdog_latched()) << "a late command of the period before may still come";
    }
    gw.hold(tau);
    const CommandFrame& c = gw.last_command();
    if (p <= 5) {  // held: the same torque again
      EXPECT_NE(c.flags & kCommandEnable, 0) << "period " << p;
      EXPECT_EQ(c.torque_dac_counts[0], valid.torque_dac_counts[0]) << "period " << p;
      EXPECT_EQ(c.torque_dac_counts[1], valid.torque_dac_counts[1]) << "period " << p;
    } else {  // torque 0 (the robot told: disabled)
      EXPECT_EQ(c.flags & kCommandEnable, 0) << "period " << p;
      EXPECT_EQ(c.torque_dac_counts[0], 0) << "period " << p;
    }
    EXPECT_EQ(gw.watchdog_latched(), p >= 20) << "period " << p;
  }
  // A valid command in period 26: refused while latched.
  gw.read(&r);
  gw.write(tau);
  EXPECT_EQ(gw.last_command().flags & kCommandEnable, 0);
  const GatewayCounters& n = gw.counters();
  EXPECT_EQ(n.watchdog_trips, 1u);
  EXPECT_EQ(n.held_periods, 5u);
  EXPECT_EQ(n.zeroed_periods, 14u);  // periods 6 to 19
  EXPECT_EQ(n.longest_gap_periods, 25u);
  const std::string m = gw.health().message;
  EXPECT_NE(m.find("held 5, zeroed 14, longest gap 25, watchdog trips 1"), std::string::npos) << m;
  // A run that ended here held the arm at zero torque: it says so, with the period it latched in.
  EXPECT_EQ(gw.end_fault(), "the watchdog latched in period 20 and was not reset: torque 0 for the last 7 of 27 periods");
  gw.reset();
  gw.read(&r);
  gw.write(tau);
  EXPECT_FALSE(gw.watchdog_latched());
  EXPECT_NE(gw.last_command().flags & kCommandEnable, 0);
  EXPECT_EQ(gw.end_fault(), "") << "reset: the run may end well";
}

// A gap shorter than latch_periods rides through: held, then zeroed, and the next valid command
// flows again at once, without a latch or a reset.
TEST(Gateway, AGapShorterThanTheLatchRidesThrough) {
  Robot robot(emulator_config());
  Gateway gw(gateway_config(robot.emu.port()), false);
  PlantReading r;
  const double tau[2] = {10.0, 1.0};
  for (int k = 0; k < 10; ++k) {
    gw.read(&r);
    gw.write(tau);
  }
  for (int gap = 1; gap <= 12; ++gap) {  // 12 periods without a command: 5 held, 7 zeroed
    gw.read(&r);
    gw.hold(tau);
  }
  gw.read(&r);
  gw.write(tau);
  EXPECT_FALSE(gw.watchdog_latched());
  EXPECT_NE(gw.last_command().flags & kCommandEnable, 0);
  EXPECT_EQ(gw.counters().held_periods, 5u);
  EXPECT_EQ(gw.counters().zeroed_periods, 7u);
  EXPECT_EQ(gw.counters().longest_gap_periods, 12u);
  EXPECT_EQ(gw.counters().watchdog_trips, 0u);
  EXPECT_EQ(gw.end_fault(), "");
}

// The watchdog's settings are checked against each other and against the wall-clock rule.
TEST(GatewayConfig, RefusesAWatchdogThatCannotRideThroughOrHoldsTooLong) {
  auto refusal = [](const std::string& text) {
    config::GatewayConfig g = default_gateway();
    ConfigSource src("gw.textproto", text);
    try {
      merge_text("gw.textproto", text, &g, &src);
      validate(g, &src);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refusal("hold_periods: 19\nlatch_periods: 20\n"), "");
  const std::string above = refusal("hold_periods: 20\n");
  EXPECT_NE(above.find("gw.textproto:1"), std::string::npos) << above;
  EXPECT_NE(above.find("hold_periods"), std::string::npos) << above;
  EXPECT_NE(above.find("must be below latch_periods (20)"), std::string::npos) << above;
  EXPECT_NE(refusal("latch_periods: 0\n").find("latch_periods"), std::string::npos);
  const std::string long_hold = refusal("runtime { control_period_s: 0.01 }\nhold_periods: 15\nlatch_periods: 40\n"
                                        "watchdog_timeout_s: 0.5\n");
  EXPECT_NE(long_hold.find("holds the last command for 0.15 s"), std::string::npos) << long_hold;
  const std::string wall = refusal("watchdog_timeout_s: 0.01\n");
  EXPECT_NE(wall.find("watchdog_timeout_s"), std::string::npos) << wall;
  EXPECT_NE(wall.find("at least latch_periods x runtime.control_period_s = 0.02 s"), std::string::npos) << wall;
  EXPECT_EQ(refusal("watchdog_timeout_s: 0\n"), "") << "0: the wall-clock rule off";
  // The old 2-period setting is gone, by name: a file that still sets it says so.
  const std::string old = refusal("watchdog_periods: 2\n");
  EXPECT_NE(old.find("watchdog_periods"), std::string::npos) << old;
  EXPECT_NE(refusal("sensor_fault_frames: 0\n").find("sensor_fault_frames"), std::string::npos);
  EXPECT_NE(refusal("sensor_margin_rad: -0.1\n").find("sensor_margin_rad"), std::string::npos);
  EXPECT_NE(refusal("max_joint_speed_rad_s: [0, 5]\n").find("max_joint_speed_rad_s"), std::string::npos);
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
  testing::internal::CaptureStderr();
  gw.read(&r);
  gw.write(big);
  EXPECT_EQ(gw.last_command().flags & kCommandEnable, 0);
  std::remove(estop.c_str());
  gw.read(&r);
  gw.write(big);  // latched: the file's removal does not re-arm
  EXPECT_EQ(gw.last_command().flags & kCommandEnable, 0);
  // Logged once, when it engaged, with what engaged it.
  const std::string log = testing::internal::GetCapturedStderr();
  const size_t said = log.find("EMERGENCY STOP engaged in period ");
  EXPECT_NE(said, std::string::npos) << log;
  EXPECT_NE(log.find("the estop file exists: " + estop), std::string::npos) << log;
  EXPECT_EQ(log.find("EMERGENCY STOP", said + 1), std::string::npos) << "logged more than once: " << log;
  EXPECT_GE(gw.counters().estop, 2u);
  EXPECT_NE(gw.end_fault().find("emergency stop"), std::string::npos) << gw.end_fault();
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

// The tip force a joint torque pushes with (statics τ = Jᵀ F), at the gateway's measured angles.
plant::Vec2 tip_force(const PlantReading& r, const double tau_nm[2]) {
  const plant::ArmParams arm = plant::arm_params(default_arm());
  const plant::Mat2 J = plant::jacobian(arm, plant::Vec2(r.joint_state.q_rad[0], r.joint_state.q_rad[1]));
  return J.transpose().lu().solve(plant::Vec2(tau_nm[0], tau_nm[1]));
}

// The torque that pushes the tip with force F at the gateway's measured angles.
void torque_for(const PlantReading& r, const plant::Vec2& F, double tau_nm[2]) {
  const plant::ArmParams arm = plant::arm_params(default_arm());
  const plant::Vec2 t =
      plant::jacobian(arm, plant::Vec2(r.joint_state.q_rad[0], r.joint_state.q_rad[1])).transpose() * F;
  tau_nm[0] = t[0];
  tau_nm[1] = t[1];
}

// The torque the last command frame carried, N·m.
void sent_torque(const Gateway& gw, double tau_nm[2]) {
  const auto cal = default_calibration();
  for (int i = 0; i < 2; ++i) tau_nm[i] = gw.last_command().torque_dac_counts[i] * cal.torque_nm_per_count(i);
}

// One Cartesian rule at a time: beyond it (the start tip is at x 0.30 m), a push further out loses
// its outward part, a pull back passes whole; each cut is counted by its own counter.
void expect_outward_push_cut(config::GatewayConfig g, const std::function<uint64_t(const GatewayCounters&)>& counter,
                             const std::function<uint64_t(const GatewayCounters&)>& other) {
  Robot robot(emulator_config());
  g.set_robot_address("127.0.0.1:" + std::to_string(robot.emu.port()));
  Gateway gw(g, false);
  PlantReading r;
  gw.read(&r);
  double tau[2], sent[2];
  torque_for(r, plant::Vec2(-4.0, 2.0), tau);  // back towards the base: allowed
  gw.write(tau);
  sent_torque(gw, sent);
  EXPECT_NEAR(tip_force(r, sent)[0], -4.0, 0.5);
  EXPECT_EQ(counter(gw.counters()), 0u);
  gw.read(&r);
  torque_for(r, plant::Vec2(6.0, 2.0), tau);  // further out: the x part is removed, y kept
  gw.write(tau);
  sent_torque(gw, sent);
  const plant::Vec2 F = tip_force(r, sent);
  EXPECT_LT(F[0], 0.5) << "the outward push went through";
  EXPECT_NEAR(F[1], 2.0, 0.5);
  EXPECT_EQ(counter(gw.counters()), 1u);
  EXPECT_EQ(other(gw.counters()), 0u);
  EXPECT_NE(gw.health().message.find("limited 1"), std::string::npos) << gw.health().message;
}

config::GatewayConfig no_cartesian_rules() {
  config::GatewayConfig g = gateway_config(0);
  g.clear_workspace_min_m();
  g.clear_workspace_max_m();
  g.set_workspace_radius_m(0.0);
  g.set_max_penetration_m(0.0);
  g.set_torque_rate_limit_nm_s(0.0);
  return g;
}

TEST(Gateway, WorkspaceLimitLetsTheTipOnlyBeDrawnBack) {
  config::GatewayConfig box = no_cartesian_rules();
  set2(box.mutable_workspace_min_m(), 0.0, -0.3);
  set2(box.mutable_workspace_max_m(), 0.25, 0.3);  // the tip (x 0.30) is beyond the box's x edge
  expect_outward_push_cut(box, [](const GatewayCounters& n) { return n.workspace_limited; },
                          [](const GatewayCounters& n) { return n.wall_limited; });
}

TEST(Gateway, WallPenetrationLimitLetsTheTipOnlyBeDrawnBack) {
  config::GatewayConfig wall = no_cartesian_rules();
  wall.set_wall_x_m(0.27);  // with a 10 mm tip: 40 mm into the wall, past the 10 mm allowed
  wall.set_tip_radius_m(0.01);
  wall.set_max_penetration_m(0.01);
  expect_outward_push_cut(wall, [](const GatewayCounters& n) { return n.wall_limited; },
                          [](const GatewayCounters& n) { return n.workspace_limited; });
}

TEST(Gateway, InsideTheWorkspaceAndShortOfTheWallNothingIsCut) {
  Robot robot(emulator_config());
  const config::GatewayConfig g = gateway_config(robot.emu.port());  // the defaults: the thesis cell
  Gateway gw(g, false);
  PlantReading r;
  for (int k = 0; k < 200; ++k) {
    gw.read(&r);
    const double tau[2] = {torque(k, 0), torque(k, 1)};
    gw.write(tau);
  }
  EXPECT_EQ(gw.counters().workspace_limited, 0u);
  EXPECT_EQ(gw.counters().wall_limited, 0u);
}

// An arm at rest repeats its encoder counts, but the force sensor's noise moves the ADC: not frozen.
TEST(Gateway, AnArmAtRestIsNotAFrozenSensor) {
  Robot robot(emulator_config());
  Gateway gw(gateway_config(robot.emu.port()), false);
  PlantReading r;
  const double zero[2] = {0.0, 0.0};
  double q0 = 0;
  for (int k = 0; k < 1000; ++k) {
    gw.read(&r);
    if (k == 0) q0 = r.joint_state.q_rad[0];
    gw.write(zero);
  }
  EXPECT_EQ(r.joint_state.q_rad[0], q0) << "the arm moved: this test needs it at rest";
  EXPECT_EQ(gw.counters().frozen, 0u) << gw.health().message;
}

// The same arm at rest with its sensor frozen (counts held while the robot's clock goes on) is caught.
TEST(Gateway, AFrozenSensorOnAnArmAtRestIsCaught) {
  config::EmulatorConfig ec = emulator_config();
  ec.mutable_faults()->set_frozen_from_frame(100);
  ec.mutable_faults()->set_frozen_frames(200);
  Robot robot(ec);
  Gateway gw(gateway_config(robot.emu.port()), false);
  PlantReading r;
  const double zero[2] = {0.0, 0.0};
  uint64_t frozen_before = 0;
  for (int k = 0; k < 400; ++k) {
    gw.read(&r);
    if (k == 99) frozen_before = gw.counters().frozen;
    gw.write(zero);
  }
  EXPECT_EQ(frozen_before, 0u);
  // Detected after 8 fresh force samples (400 Hz: 20 frames), then counted to the end of the fault.
  EXPECT_GT(gw.counters().frozen, 150u) << gw.health().message;
  EXPECT_LE(gw.counters().frozen, 200u) << gw.health().message;
}

// The configuration's checks name the file, the line and the field at fault.
TEST(GatewayConfig, RefusesNonFiniteAndInvertedRangesWithFileAndLine) {
  auto refusal = [](const std::string& text) {
    config::GatewayConfig g = default_gateway();
    ConfigSource src("gw.textproto", text);
    merge_text("gw.textproto", text, &g, &src);
    try {
      validate(g, &src);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refusal("listen_port: 15001\n"), "");
  const std::string nan = refusal("listen_port: 1\ntorque_limit_nm: [nan, 10]\n");
  EXPECT_NE(nan.find("gw.textproto:2"), std::string::npos) << nan;
  EXPECT_NE(nan.find("torque_limit_nm"), std::string::npos) << nan;
  const std::string inf = refusal("wall_x_m: inf\n");
  EXPECT_NE(inf.find("gw.textproto:1"), std::string::npos) << inf;
  EXPECT_NE(refusal("workspace_min_m: [0.5, 0]\nworkspace_max_m: [0.4, 0.3]\n").find("workspace_max_m"), std::string::npos);
  config::GatewayConfig half = default_gateway();
  half.clear_workspace_max_m();  // a box with one corner only
  EXPECT_THROW(
      try { validate(half, nullptr); } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("both"), std::string::npos) << e.what();
        throw;
      },
      ConfigError);
  EXPECT_NE(refusal("joint_min_rad: [1, -1]\njoint_max_rad: [0, 1]\n").find("joint_max_rad"), std::string::npos);
  EXPECT_NE(refusal("max_penetration_m: -0.01\n").find("max_penetration_m"), std::string::npos);
  EXPECT_NE(refusal("robot_address: \"localhost\"\n").find("robot_address"), std::string::npos);
  EXPECT_NE(refusal("calibration { counts_per_rad: [0, 1] force_n_per_count: [1, 1] torque_nm_per_count: [1, 1] torque_max_count: 127 }\n")
                .find("counts_per_rad"),
            std::string::npos);
}

// End to end: `foresight run --plant gateway` in lockstep, every component its own process. The
// run is measured from what the gateway publishes, and `foresight measure` gives the same measures
// from the run's recording (the recorded arm's kinematics, the filtered force).
TEST(GatewayE2E, RunThroughTheGatewayIsMeasured) {
  const std::string out = std::string(GATEWAY_TEST_TMP) + "/e2e_run";
  const std::string cmd = std::string(FORESIGHT_EXE) + " run --plant gateway --quiet --domain 187 --out " + out +
                          " --plant-set 'runtime { duration_s: 1.5 }' > " + out + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << out << ".log";
  auto read = [](const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  const std::string live = read(out + "/measures.json");
  EXPECT_NE(live.find("\"source\": \"measured\""), std::string::npos) << live;
  const std::string again = out + "/measured_again.json";
  ASSERT_EQ(std::system((std::string(FORESIGHT_EXE) + " measure " + out + "/run.mcap > " + again).c_str()), 0);
  const std::string recorded = read(again);
  auto free_rms = [](const std::string& j) {
    const auto at = j.find("\"free_rms_mm\": ");
    return at == std::string::npos ? std::string("absent") : j.substr(at, j.find(',', at) - at);
  };
  EXPECT_EQ(free_rms(recorded), free_rms(live)) << recorded;
  EXPECT_EQ(free_rms(live).find("null"), std::string::npos) << live;
  // Its figures come from the measured joint state and force, and say so.
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed (Debian: gnuplot-nox)";
  ASSERT_EQ(std::system((std::string(FORESIGHT_EXE) + " plot " + out + "/run.mcap --out " + out + "/plots > " + out +
                         ".plot.log 2>&1").c_str()),
            0)
      << "see " << out << ".plot.log";
  const std::string script = read(out + "/plots/plots.gp");
  EXPECT_NE(script.find("f_n (measured)"), std::string::npos);
  EXPECT_EQ(script.find("plant truth"), std::string::npos);
  EXPECT_GT(std::filesystem::file_size(out + "/plots/force.png"), 1000u);
}

}  // namespace
}  // namespace foresight::gateway
