// The interface every controller shares: measured state, force, reference with its future samples
// and model parameters in; torque and a status out. Pure: no DDS, no clock, no allocation in step().
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "config.pb.h"
#include "planner/trajectory.h"
#include "plant/arm.h"

namespace foresight::mpc {

using plant::Mat2;
using plant::Vec2;

using planner::RefSample;

// What a controller sees at one step.
struct ControllerInput {
  double t_s = 0.0;
  Vec2 q_rad = Vec2::Zero();        // measured joint angles
  Vec2 qd_rad_s = Vec2::Zero();     // measured joint speeds
  Vec2 force_n = Vec2::Zero();      // measured force on the wall (+x pushes into it), N
  bool force_valid = false;         // a force measurement is available
  bool in_contact = false;          // force estimator's contact decision
  bool contact_event = false;       // onset or loss at this step
  Vec2 onset_tip_m = Vec2::Zero();  // tip position at the latest onset
  const RefSample* ref = nullptr;   // ref[0] is now, ref[i] is i·ref_period_s ahead
  int ref_count = 0;
  double ref_period_s = 0.0;
};

// What a controller decided and what it cost.
struct ControllerOutput {
  Vec2 tau_nm = Vec2::Zero();
  double cost = 0.0;
  uint32_t iterations = 0;
  double lambda = 0.0;      // scalar decision where the controller has one (EMPI λ, m/s²)
  double wall_x_m = 0.0;    // current wall estimate, m
  double stiffness_n_m = 0.0;  // current contact stiffness estimate (0: the controller has none), N/m
  uint64_t clamped = 0;     // steps whose torque hit a limit, cumulative
  uint32_t rollouts = 0;    // predictor rollouts this step (0: the controller has no predictor)
};

// A controller: immutable configuration set at construction, mutable state inside; step() does
// not allocate.
class Controller {
 public:
  virtual ~Controller() = default;
  // Name as in the configuration's `kind`.
  virtual const char* name() const = 0;
  // Back to the initial state (integrators, wall estimate, warm starts).
  virtual void reset() = 0;
  // Computes the command of one step.
  virtual void step(const ControllerInput& in, ControllerOutput* out) = 0;
  // Replaces the model parameters θ1..θ5 (eq 6.12), e.g. from the live RLS estimate.
  virtual void set_parameters(const double theta[5]) = 0;
};

// One controller kind: its name in ControllerConfig.kind, its factory and one line of help.
struct ControllerKind {
  const char* name;
  std::unique_ptr<Controller> (*make)(const config::ControllerConfig& c);
  const char* help;
};

// Every kind make_controller builds: the one table that the factory, the configuration check
// (validate(ControllerConfig)) and the `--help` texts read.
std::span<const ControllerKind> controller_kinds();

// The names of controller_kinds(), in table order.
std::vector<std::string> controller_kind_names();

// "name: help" for each kind, one per line with the given indent (for `--help` texts).
std::string controller_kinds_help(const std::string& indent = "  ");

// The controller a configuration selects; throws std::invalid_argument on a kind not in the table.
std::unique_ptr<Controller> make_controller(const config::ControllerConfig& c);

// Model of the arm a controller uses (θ from the configuration, lengths from model.arm).
plant::ArmParams model_params(const config::ControllerConfig& c);

// Saturates tau to ±limit joint by joint; returns true if it had to.
bool clamp_torque(const Vec2& limit_nm, Vec2* tau_nm);

// Reference at time offset dt_s ahead (linear interpolation over the samples, held at the end).
RefSample reference_at(const ControllerInput& in, double dt_s);

}  // namespace foresight::mpc
