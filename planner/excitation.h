// Random Cartesian reference of the identification experiment (thesis §6.2.2, figure 6.4): white
// noise through a second-order low-pass per axis, scaled to a configured RMS amplitude, softly kept
// inside a box around the centre, seeded. Pure: no clock; no allocation in excitation_step().
#pragma once

#include <Eigen/Core>

#include <random>

#include "config.pb.h"

namespace foresight::planner {

// Immutable settings of the excitation.
struct ExcitationModel {
  double period_s = 0.001;
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d box_half_m = Eigen::Vector2d::Constant(0.1);
  Eigen::Vector2d omega_rad_s = Eigen::Vector2d::Zero();  // low-pass natural frequency
  double damping = 0.7;
  Eigen::Vector2d noise_sigma = Eigen::Vector2d::Zero();  // per-sample input σ giving rms_m at the output
  double ramp_s = 0.0;
  uint64_t seed = 1;
};

// Builds the model for steps of period_s; throws std::invalid_argument naming the bad setting.
ExcitationModel make_excitation_model(const config::ExcitationConfig& c, double period_s);

// Filter states and the generator.
struct ExcitationData {
  Eigen::Vector2d x = Eigen::Vector2d::Zero(), v = Eigen::Vector2d::Zero();  // low-pass state (deviation)
  double t_s = 0.0;
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
};

// Reset to the centre at rest, generator seeded from the model.
void reset(const ExcitationModel& m, ExcitationData* d);

// Reference position and velocity of one step.
struct ExcitationSample {
  Eigen::Vector2d pos_m = Eigen::Vector2d::Zero(), vel_m_s = Eigen::Vector2d::Zero();
};

// Reference now, then advances one period.
ExcitationSample excitation_step(const ExcitationModel& m, ExcitationData* d);

// Default excitation for this arm: centre (0.28, 0.05) m, 0.04 m RMS, 1.5 Hz, ζ 0.7, box ±(0.06, 0.09) m.
config::ExcitationConfig default_excitation();

}  // namespace foresight::planner
