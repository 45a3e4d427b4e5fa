// Optimality gap of an in-loop controller at one recorded step: the full-horizon NLP of eq
// 5.34-5.36 re-solved from the recorded state and reference preview gives the best cost the model
// allows; the controller's own command held constant over the same horizon (its mean-level
// decision, eq 5.37-5.38) is evaluated in the same model and cost (eq 5.35). Pure: no DDS, no files,
// no clock; a solve allocates (Ipopt). Meant for `foresight optimality RUN.mcap --every N`: one
// OptimalityGapSolver per run, evaluate() on every N-th recorded step.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "controller.h"
#include "nlp.h"

namespace foresight::mpc {

// Phase of the task at a step, from the contact state and the reference's force and tangential
// speed (the phases of docs/design.md §5-6).
enum class TaskPhase : uint8_t {
  kFree = 0,    // no contact
  kImpact = 1,  // in contact, no force requested yet (the touch before the force reference rises)
  kHold = 2,    // in contact, a force requested, the reference at rest along the wall
  kSlide = 3,   // in contact, a force requested, the reference moving along the wall
};

// Name of a phase ("free", "impact", "hold", "slide").
const char* task_phase_name(TaskPhase p);

// The phase of a step: in_contact from the force estimator (or the plant's truth), the reference
// now (its normal force and tangential speed); a slide is a tangential reference speed above
// slide_speed_m_s.
TaskPhase classify_phase(bool in_contact, const RefSample& ref_now, double slide_speed_m_s = 1e-4);

// One recorded step to judge.
struct OptimalityStep {
  ControllerInput in;                 // recorded state (q, q̇), contact flag and reference preview
  Vec2 command_tau_nm = Vec2::Zero(); // the in-loop controller's command at that step
  double ref_offset_s = 0.0;          // the preview is this much older than the state, s
  double wall_x_m = 0.0;              // the controller's wall belief then (0: the model's), m
  double stiffness_n_m = 0.0;         // …and its stiffness (0: the model's), N/m
  Vec2 disturbance_m_s2 = Vec2::Zero();  // …and its disturbance estimate (the NLP starts from it), m/s²
};

// What the comparison found (costs of eq 5.35 over the same horizon, model and reference).
struct OptimalityGap {
  double controller_cost = 0.0;  // the command held over the horizon (clipped into the torque bounds)
  double optimal_cost = 0.0;     // the NLP's optimum (never above controller_cost: see status)
  double ratio = 1.0;            // controller_cost / optimal_cost (+inf if the optimum costs 0 and the command does not)
  double difference = 0.0;       // controller_cost − optimal_cost, ≥ 0
  TaskPhase phase = TaskPhase::kFree;
  NlpStatus status = NlpStatus::kFailure;  // the NLP's; on failure the optimum is the held command
  uint32_t iterations = 0;       // Ipopt iterations
  Vec2 optimal_first_tau_nm = Vec2::Zero();  // τ_0 of the optimum, N·m
};

// Re-solves the NLP at recorded steps; holds the Ipopt application between steps. Not copyable.
class OptimalityGapSolver {
 public:
  explicit OptimalityGapSolver(const NlpModel& m);
  // The gap at one step. The NLP starts from the held command (a feasible point whose cost is the
  // controller's), so the optimum reported is at least as good as the command; where Ipopt ends
  // higher or fails, the held command is reported as the optimum (gap 0) with that status.
  OptimalityGap evaluate(const OptimalityStep& s);
  const NlpModel& model() const { return model_; }

 private:
  NlpModel model_;
  NlpSolver solver_;
  NlpProblem problem_;
  std::vector<double> held_;
};

// The gap over the judged steps of one phase: nearest-rank percentiles (components/measures/measures.h) of
// the steps whose NLP did not fail; a failed solve is counted, not summarized (its "optimum" is the
// held command).
struct PhaseGapSummary {
  TaskPhase phase = TaskPhase::kFree;
  size_t steps = 0;           // steps of this phase judged
  size_t failures = 0;        // of which Ipopt failed (left out of the percentiles)
  size_t max_iterations = 0;  // of which Ipopt stopped at max_iterations (kept: the gap is then a lower bound)
  double ratio_p50 = std::numeric_limits<double>::quiet_NaN();  // NaN when no step was summarized
  double ratio_p90 = std::numeric_limits<double>::quiet_NaN();
  double ratio_max = std::numeric_limits<double>::quiet_NaN();
  double difference_p50 = std::numeric_limits<double>::quiet_NaN();
  double difference_p90 = std::numeric_limits<double>::quiet_NaN();
  double difference_max = std::numeric_limits<double>::quiet_NaN();
};

// One summary per phase, in the order free, impact, hold, slide.
std::array<PhaseGapSummary, 4> summarize_gaps(const std::vector<OptimalityGap>& gaps);

// eq 5.35 of the constant torque tau_nm held over the whole horizon of problem p (clipped into the
// model's bounds).
double held_torque_cost(const NlpModel& m, const NlpProblem& p, const Vec2& tau_nm);

}  // namespace foresight::mpc
