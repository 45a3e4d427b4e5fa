// Force estimator (thesis §6.2.4, §6.4): bias removal over a window while no contact is expected,
// a designed low-pass (Butterworth) with optional notches at the platform modes, and contact
// detection with hysteresis on the filtered normal force, with the tip position at onset.
// Pure: no DDS, no clock; no allocation in force_step().
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>

#include "config.pb.h"
#include "estimator/filters.h"

namespace foresight::estimator {

using Vec2 = Eigen::Vector2d;

// Longest look-back for the onset position, samples.
inline constexpr int kMaxOnsetLookback = 512;

// Immutable settings of the force estimator, designed from a ForceEstimatorConfig.
struct ForceModel {
  double sample_hz = 1000.0;     // rate at which force_step() is called, Hz
  Cascade filter;                // low-pass and notches (state unused: a prototype)
  double bias_window_s = 1.0;    // bias averaging time while no contact is expected, s
  double contact_on_n = 2.0;     // onset when the filtered normal force rises above this, N
  double contact_off_n = 1.0;    // loss when it falls below this, N
  int onset_lookback = 64;       // samples searched back for the onset position
  bool rebias_after_contact = false;  // re-bias when contact stops being expected and none is seen
};

// Designs the model; throws std::invalid_argument naming the bad setting.
ForceModel make_force_model(const config::ForceEstimatorConfig& c);

// Mutable state of the force estimator.
struct ForceData {
  std::array<Cascade, 2> filter;  // per axis, with state
  bool started = false;
  // Bias window being collected.
  bool collecting = true;
  double sum_n[2] = {0.0, 0.0};
  uint64_t count = 0;             // fresh samples in the window
  double collected_s = 0.0;       // time collected, s
  // Bias in use.
  double bias_n[2] = {0.0, 0.0};
  bool bias_ready = false;        // a full window has been averaged at least once
  bool bias_any = false;          // some bias estimate (possibly partial) exists
  // Contact decision.
  bool in_contact = false;
  Vec2 onset_tip_m = Vec2::Zero();
  uint64_t onsets = 0, losses = 0;
  bool prev_expected = false;
  // Ring buffer of recent (tip, de-biased raw normal force) for the onset position.
  std::array<Vec2, kMaxOnsetLookback> ring_tip{};
  std::array<double, kMaxOnsetLookback> ring_fn{};
  int ring_head = 0, ring_size = 0;
};

// Allocates and resets the state for a model.
ForceData make_force_data(const ForceModel& m);
// Back to the start (no bias, no contact, filters empty).
void reset(const ForceModel& m, ForceData* d);
// Starts a new bias window; the old bias stays in use until the new window is full.
void request_rebias(ForceData* d);

// One sample in.
struct ForceInput {
  Vec2 raw_n = Vec2::Zero();      // sensor reading (offset included), N; +x pushes into the wall
  bool fresh = true;              // a new sensor sample (else the last one held)
  bool contact_expected = false;  // from the planner's Reference
  Vec2 tip_m = Vec2::Zero();      // measured tip position now, m
};

// One sample out.
struct ForceOutput {
  Vec2 force_n = Vec2::Zero();    // de-biased, filtered force, N
  Vec2 bias_n = Vec2::Zero();     // bias in use, N
  bool bias_ready = false;
  bool in_contact = false;
  bool contact_event = false;     // onset or loss at this sample
  Vec2 onset_tip_m = Vec2::Zero();// tip at the latest onset (the last sample before the raw force rose)
};

// Processes one sample (§6.4: bias, filter, contact trigger).
ForceOutput force_step(const ForceModel& m, ForceData* d, const ForceInput& in);

// Time from a step of `step_n` on the normal axis (from zero, settled filter) to detection, s.
double detection_delay_s(const ForceModel& m, double step_n);

}  // namespace foresight::estimator
