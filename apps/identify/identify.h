// The identification experiment of thesis §6.2.2 in one process (figure 6.4): the stiffness
// controller (eq 3.17) tracks the random Cartesian excitation, the sim plant moves, the RLS
// estimator of estimator/rls.h identifies θ1..θ5 from the encoder positions and the torque
// commands. Pure: no files, no clock (the command writes the files). An application: it composes
// the plant, planner, mpc and estimator libraries, so it lives in apps/, above all of them.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "config.pb.h"
#include "estimator/rls.h"

namespace foresight::estimator {

// Defaults of the experiment: thesis plant with every sensor and actuator effect on and no wall,
// stiffness controller with the Table 6.2 model, RLS without forgetting from θ0 of eq 6.14,
// default_excitation(), 60 s.
config::IdentifyConfig default_identify();

// The same plant without sensor and actuator effects (exact encoders, no amplifier, no force
// sensor); joint friction stays (θ4, θ5 are identified). The RLS's amplifier model follows.
config::IdentifyConfig without_sensor_effects(config::IdentifyConfig c);

// Checks an identification configuration; throws ConfigError (components/core/config.h) on error.
void validate_identify(const config::IdentifyConfig& c);

// One row of the convergence history.
struct IdentifyRow {
  double t_s = 0.0;
  Vec5 theta = Vec5::Zero();
  double trace_p = 0.0;
  uint64_t updates = 0;
};

// Outcome of a run.
struct IdentifyResult {
  Vec5 theta = Vec5::Zero();
  Mat5 covariance = Mat5::Zero();
  Vec5 truth = Vec5::Zero();          // the plant's θ (nominal inertia, configured kinetic friction)
  uint64_t steps = 0, updates = 0;
  std::vector<IdentifyRow> history;   // every log_period_s
  Eigen::Vector2d tip_min_m = Eigen::Vector2d::Zero(), tip_max_m = Eigen::Vector2d::Zero();
  double tracking_rms_m = 0.0;        // Cartesian RMS error of the stiffness controller
  uint64_t clamped_commands = 0;      // commands beyond a torque limit
  bool contact = false;               // the tip ever touched the wall (must not)
  RlsConvergence convergence;         // the estimator's status of the final estimate (rls_convergence)
  // Error of θi relative to truth, %.
  double error_pct(int i) const { return 100.0 * (theta[i] - truth[i]) / truth[i]; }
};

// Runs the experiment (cfg validated); deterministic for a given configuration.
IdentifyResult run_identify(const config::IdentifyConfig& cfg);

// The identified parameters in the controllers' format (ModelParams with `theta`), with a header of
// comments saying how they were obtained.
std::string model_params_text(const IdentifyResult& r, const std::string& how);

}  // namespace foresight::estimator
