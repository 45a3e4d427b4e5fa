// Recursive least-squares identification of the arm (thesis §6.2.2-6.2.3): the regressor of eq
// 6.11-6.13 (plant::regressor, corrected as in docs/design.md §3), five parameters θ1..θ5, joint velocity
// and acceleration from the encoder positions by a state-variable filter, the torque through the
// same filter, exponential forgetting, covariance bounds against wind-up, and updates only where the
// regressor holds (free motion, every joint moving). Pure: no DDS, no clock; no allocation in step.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>

#include "config.pb.h"
#include "estimator/filters.h"

namespace foresight::estimator {

using Vec5 = Eigen::Matrix<double, 5, 1>;
using Mat5 = Eigen::Matrix<double, 5, 5>;

// Immutable settings of the RLS estimator, from an RlsConfig.
struct RlsModel {
  double sample_hz = 1000.0;          // rate of rls_step(), Hz
  double forgetting = 0.9995;         // λ per update, (0, 1]
  double covariance_init = 100.0;     // P(0) = this · I (θ² units: the equations are σ-normalized)
  double covariance_max = 1.0e-2;     // long-run bound on trace(P), P ≤ covariance_max/5 · I (wind-up)
  double covariance_min_eig = 0.0;    // lower bound on P's eigenvalues (keeps tracking alive)
  Vec5 theta0 = Vec5::Zero();         // initial estimate (eq 6.14)
  double min_speed_rad_s = 0.05;      // every |q̇| must exceed this for an update
  int holdoff_samples = 50;           // ... for this many consecutive samples
  double min_accel_rad_s2 = 1.0;      // some |q̈| must exceed this (excitation gate)
  int warmup_samples = 100;           // no update before this many samples since the start
  double lead_s = 0.0;                // the filter's low-frequency lag, s (speed predicted this far ahead)
  double torque_noise_nm[2] = {0.2, 0.02};  // σ of each joint's equation
  DerivativeFilterCoeffs deriv;       // q → (q_f, q̇_f, q̈_f)
  double actuator_pole = 0.0;         // exp(−ω T) of the amplifier model; 0: none
  bool use_actuator = false;
};

// Builds the model; throws std::invalid_argument naming the bad setting.
RlsModel make_rls_model(const config::RlsConfig& c);

// The plain RLS recursion on σ-normalized two-row equations y = Φ θ.
struct RlsState {
  Vec5 theta = Vec5::Zero();
  Mat5 p = Mat5::Identity();  // covariance P = R⁻¹ (θ² units: the equations are σ-normalized)
  Mat5 r = Mat5::Identity();  // information R
  uint64_t updates = 0;
};

// One RLS update with forgetting towards a floor of information (P ≤ covariance_max/5 · I in the
// long run) and the optional lower bound; y, phi already σ-normalized.
void rls_update(const RlsModel& m, RlsState* s, const Eigen::Vector2d& y, const Eigen::Matrix<double, 2, 5>& phi);

// Mutable state of the estimator (filters, validity, recursion).
struct RlsData {
  RlsState rls;
  DerivativeFilterState q_filter[2];
  BiquadState tau_filter[2];
  double tau_model_nm[2] = {0.0, 0.0};   // amplifier model output (torque at the sample instant)
  double tau_prev_nm[2] = {0.0, 0.0};    // previous command
  bool started = false;
  int valid_run = 0;                      // consecutive samples with every joint moving
  uint64_t steps = 0;
  uint64_t skipped = 0;                   // samples where the regressor was not valid
};

// Allocates and resets the state.
RlsData make_rls_data(const RlsModel& m);
// Back to θ0, P(0), filters empty.
void reset(const RlsModel& m, RlsData* d);

// Filtered signals of one step (for diagnostics and tests).
struct RlsSignals {
  Eigen::Vector2d q_rad = Eigen::Vector2d::Zero(), qd_rad_s = Eigen::Vector2d::Zero(),
                  qdd_rad_s2 = Eigen::Vector2d::Zero(), tau_nm = Eigen::Vector2d::Zero();
  bool valid = false;  // this step updated the estimate
};

// One step: q measured at step k, tau_cmd the command for step k (applied from t_k on); `free`
// false (in contact) suppresses the update. Returns the filtered signals.
RlsSignals rls_step(const RlsModel& m, RlsData* d, const Eigen::Vector2d& q_rad, const Eigen::Vector2d& tau_cmd_nm,
                    bool free = true);

// Whether an estimate can be trusted: the estimator's status (its Health message, `foresight run`'s
// and `foresight identify`'s last lines).
struct RlsConvergence {
  bool converged = false;
  std::string detail;  // "converged", or the first test that failed, with its figures
};

// Judges an estimate θ (θ1..θ3 kg·m², θ4, θ5 N·m) with covariance P after `updates` updates, from
// the estimate alone so that every reader of a ParameterEstimate judges it alike (rls.cpp has the rule).
RlsConvergence rls_convergence(const RlsModel& m, const Vec5& theta, const Mat5& p, uint64_t updates);

}  // namespace foresight::estimator
