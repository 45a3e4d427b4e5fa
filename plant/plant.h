// The sim plant (docs/design.md §3): rigid two-link arm (eq 6.1) with joint friction (eq 6.2-6.4, or
// Stribeck eq 2.13, LuGre eq 2.14-2.15, viscous), frictional unilateral contact with a flat wall
// (eq 2.31/5.15, 2.32, 2.26, 6.9-6.10), Runge-Kutta-Nyström integration, and the thesis set-up's
// actuators and sensors. Pure: no I/O, no clock, no heap allocation after reset().
//
// Integration (one plant step of integrator.step_s):
//  - Kreyszig's 4th-order Runge-Kutta-Nyström for q̈ = f(t, q, q̇); first-order states (LuGre z)
//    ride along as velocity-like components, so the scheme stays 4th order.
//  - Friction and contact modes (stuck/sliding joint, stuck/sliding tip, free/contact) are held
//    fixed over each (sub-)step, so the right-hand side is smooth inside it; mode switches are
//    handled EVENT-WISE: a trial step whose end shows an event (contact onset d = 0 or loss, a
//    sliding joint's or the sliding tip's velocity reversing, a stuck joint's sticking torque
//    reaching τs, the stuck tip's tangential force leaving the friction cone) is bisected down to
//    the event instant (24 halvings of the trial length), the state is advanced to it, the modes are
//    re-selected there and the step goes on from that instant.
//  - While in contact (d > 0) the rest of the step is cut into integrator.contact_substeps
//    sub-steps (K = 5e4 N/m is stiff).
//  - Sticking (Karnopp band): a joint (or the tip) whose speed is inside its band and whose
//    sticking torque (force) is inside its static limit is stuck: its velocity is removed by the
//    impulse the friction would apply (mass-weighted projection) and its acceleration is
//    constrained to zero; the constraint torque (force) is the friction. A stuck joint's angle is
//    therefore exactly constant, bit for bit. The items inside their bands (up to both joints and
//    the tip) choose stuck / sliding+ / sliding- by enumeration, most stuck first: a stuck item must
//    be within its limit, a sliding one must accelerate the way it slides (so a switch cannot be
//    undone at once, no Zeno). The tip's test is eq 6.10's F_eq against μs·P, and the constraint
//    force that actually holds it must be inside the cone too (eq 6.10 neglects inertia).
//  - Both joints and the tip stuck is statically indeterminate (3 reactions, 2 equations): the
//    reactions are loaded in proportion to their static limits, kept inside every limit when
//    possible. Both joints stuck and the tip not in contact: the joints take everything.
//  - The amplifier (first-order, 120 Hz) is integrated in closed form: its output is an explicit
//    function of time over a control period, τ_a(t) = τ_q + (τ_a0 - τ_q) e^{-ω t}.
#pragma once

#include <cstdint>
#include <random>

#include "arm.h"
#include "config.pb.h"
#include "contact.h"
#include "friction.h"
#include "sensors.h"

namespace foresight::plant {

// Immutable plant parameters, built once from a PlantConfig by make_plant_model().
struct PlantModel {
  config::PlantConfig config;  // the configuration it was built from
  ArmParams arm;
  ContactParams contact;
  bool contact_enabled = true;
  JointFrictionParams friction;
  // integration
  double step_s = 5e-4;
  int steps_per_period = 2;
  double control_period_s = 1e-3;
  int contact_substeps = 8;
  bool locate_events = true;
  // actuators
  bool actuators_enabled = true;
  double amplifier_omega_rad_s = 0.0;  // 2π·bandwidth
  SymmetricQuantizer amp_quant[2];
  // encoders
  bool encoders_enabled = true;
  Vec2 counts_per_rev = Vec2::Zero();
  LowPass1 velocity_filter;            // at the control period
  // force sensor
  bool force_sensor_enabled = true;
  Vec2 force_offset_n = Vec2::Zero();
  double force_noise_n = 0.0;
  LowPass1 force_filter;               // analog low-pass, at step_s
  double sample_period_s = 2.5e-3;
  AdcQuantizer force_adc;
  bool platform_modes = false;
  int n_modes = 0;
  Mode2 modes[4];                      // at step_s
  // initial state
  Vec2 q0_rad = Vec2::Zero();
  uint64_t seed = 1;
};

// Builds the model; throws std::invalid_argument naming the field at fault.
PlantModel make_plant_model(const config::PlantConfig& cfg);

// The configuration with friction, contact and every sensor and actuator effect switched off
// (what `foresight sim --ideal` runs).
config::PlantConfig ideal_config(config::PlantConfig cfg);

// What the plant reports after reset() and after every control period.
struct PlantOutputs {
  double t_s = 0;
  Vec2 q_meas_rad = Vec2::Zero(), qd_meas_rad_s = Vec2::Zero();  // encoders
  Vec2 force_meas_n = Vec2::Zero();                              // force sensor (held sample)
  bool force_fresh = false;                                      // a new sample this period
  Vec2 q_rad = Vec2::Zero(), qd_rad_s = Vec2::Zero();            // true state
  Vec2 tip_m = Vec2::Zero(), tip_vel_m_s = Vec2::Zero();
  Vec2 contact_force_n = Vec2::Zero();  // force of the tip ON the wall: +x pushes in, y tangential
  double penetration_m = 0;             // d = x_tip + R - x_wall (negative: gap)
  Vec2 tau_applied_nm = Vec2::Zero();   // amplifier output
  bool joint_stuck[2] = {false, false};
  bool surface_stuck = false;
  uint64_t clamped_commands = 0;        // commands with a joint beyond its limit (or not finite)
};

// Friction mode of a joint or of the tip on the wall.
enum class SlipMode : int8_t { kSmooth = 0, kStuck = 1, kSliding = 2 };

// Modes held fixed over one integration (sub-)step.
struct Modes {
  SlipMode joint[2] = {SlipMode::kSmooth, SlipMode::kSmooth};
  double joint_dir[2] = {0, 0};        // sign of the sliding velocity
  SlipMode surface = SlipMode::kSmooth;  // kSmooth: no contact load
  double surface_dir = 0;
  double restitution = 0.5;            // e of the current contact episode
};

// Integration state: q, q̇ and the LuGre bristle states.
struct State {
  Vec2 q = Vec2::Zero(), qd = Vec2::Zero(), z = Vec2::Zero();
};

// Every mutable thing of a run: state, modes, filters, RNG. Default-construct, then reset().
struct PlantData {
  uint64_t step_count = 0;             // plant steps since reset; t = step_count · step_s
  State x;
  Modes modes;
  bool in_contact = false;
  // actuators: held quantized command and amplifier output at the start of the period
  Vec2 tau_target_nm = Vec2::Zero(), tau_amp_nm = Vec2::Zero();
  double period_t0_s = 0;
  uint64_t clamped_commands = 0;
  // encoders
  Vec2 q_meas_prev = Vec2::Zero(), qd_meas = Vec2::Zero();
  // force sensor: platform modes [axis][mode][y, y'], analog filter, held sample
  double mode_state[2][4][2] = {};
  Vec2 analog_n = Vec2::Zero(), held_n = Vec2::Zero();
  uint64_t sample_index = 0;
  bool fresh = false;
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  // diagnostics
  uint64_t events = 0;                 // located events
  uint64_t event_overflows = 0;        // steps that hit the per-step event limit
  uint64_t mode_switches = 0;          // stick/slip transitions (joints and tip)
  PlantOutputs out;
};

// Initial state at rest from q0_rad (or start_tip_m, elbow positive), t = 0, filters settled.
void reset(const PlantModel& m, PlantData* d);
// Same from a given joint state (tests, open-loop runs), t = 0.
void reset_to(const PlantModel& m, PlantData* d, const Vec2& q_rad, const Vec2& qd_rad_s);

// Advances one control period (runtime.control_period_s) under tau_cmd_nm held.
void step_control_period(const PlantModel& m, PlantData* d, const Vec2& tau_cmd_nm);

// Outputs of the last reset() or step_control_period().
const PlantOutputs& outputs(const PlantData& d);

// Total mechanical energy: kinetic + stored in the wall spring (loading branch) + LuGre bristles, J.
double mechanical_energy(const PlantModel& m, const PlantData& d);

// The plant's right-hand side at one state, every joint sliding the way it moves (no stiction
// constraint; LuGre bristles at rest) and the tip sliding on the wall the way it moves: what the
// integrator evaluates between events. The controllers' models are checked against it.
struct SlidingRhs {
  Vec2 qdd_rad_s2 = Vec2::Zero();                   // joint accelerations
  Vec2 tip_m = Vec2::Zero(), tip_vel_m_s = Vec2::Zero();
  double normal_n = 0;                              // normal load P of the tip on the wall, N
  double tangential_n = 0;                          // tangential force of the wall on the tip, N
  Vec2 friction_nm = Vec2::Zero();                  // joint friction torque τ_f, N·m
};
// Evaluates it under torque tau_nm with the contact episode's restitution e.
SlidingRhs sliding_rhs(const PlantModel& m, const Vec2& q_rad, const Vec2& qd_rad_s, const Vec2& tau_nm,
                       double restitution);

}  // namespace foresight::plant
