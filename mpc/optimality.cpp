#include "optimality.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "measures.h"

namespace foresight::mpc {

const char* task_phase_name(TaskPhase p) {
  switch (p) {
    case TaskPhase::kFree: return "free";
    case TaskPhase::kImpact: return "impact";
    case TaskPhase::kHold: return "hold";
    case TaskPhase::kSlide: return "slide";
  }
  return "free";
}

TaskPhase classify_phase(bool in_contact, const RefSample& ref_now, double slide_speed_m_s) {
  if (!in_contact) return TaskPhase::kFree;
  if (!(ref_now.force_n > 0.0)) return TaskPhase::kImpact;
  return std::abs(ref_now.vel_m_s[1]) > slide_speed_m_s ? TaskPhase::kSlide : TaskPhase::kHold;
}

double held_torque_cost(const NlpModel& m, const NlpProblem& p, const Vec2& tau_nm) {
  const Vec2 t = tau_nm.cwiseMax(-m.limit_nm).cwiseMin(m.limit_nm);
  std::vector<double> seq(static_cast<size_t>(2 * m.steps));
  for (int k = 0; k < m.steps; ++k) {
    seq[static_cast<size_t>(2 * k)] = t[0];
    seq[static_cast<size_t>(2 * k + 1)] = t[1];
  }
  return nlp_objective(m, p, seq.data(), nullptr);
}

OptimalityGapSolver::OptimalityGapSolver(const NlpModel& m) : model_(m), solver_(m) {}

OptimalityGap OptimalityGapSolver::evaluate(const OptimalityStep& s) {
  WallModel wall = model_.wall;
  if (s.wall_x_m > 0) wall.x_wall_m = s.wall_x_m;
  if (s.stiffness_n_m > 0) wall.stiffness_n_m = s.stiffness_n_m;
  solver_.update_model(model_.arm, model_.friction.kinetic_nm, wall);
  const NlpModel& m = solver_.model();
  fill_nlp_problem(m, s.in, s.ref_offset_s, &problem_);
  set_disturbance(m, s.disturbance_m_s2, &problem_);
  OptimalityGap g;
  g.phase = classify_phase(s.in.in_contact, reference_at(s.in, s.ref_offset_s));
  g.controller_cost = held_torque_cost(m, problem_, s.command_tau_nm);
  const Vec2 t = s.command_tau_nm.cwiseMax(-m.limit_nm).cwiseMin(m.limit_nm);
  held_.assign(static_cast<size_t>(2 * m.steps), 0.0);
  for (int k = 0; k < m.steps; ++k) {
    held_[static_cast<size_t>(2 * k)] = t[0];
    held_[static_cast<size_t>(2 * k + 1)] = t[1];
  }
  // Each step is its own problem (steps N apart share no useful warm start): from the held command.
  const NlpResult r = solver_.solve_from(problem_, held_);
  g.status = r.status;
  g.iterations = r.iterations;
  if (r.status != NlpStatus::kFailure && r.cost <= g.controller_cost) {
    g.optimal_cost = r.cost;
    g.optimal_first_tau_nm = r.tau_nm.front();
  } else {
    g.optimal_cost = g.controller_cost;
    g.optimal_first_tau_nm = t;
  }
  g.difference = g.controller_cost - g.optimal_cost;
  g.ratio = g.optimal_cost > 0 ? g.controller_cost / g.optimal_cost
                               : (g.controller_cost > 0 ? std::numeric_limits<double>::infinity() : 1.0);
  return g;
}

std::array<PhaseGapSummary, 4> summarize_gaps(const std::vector<OptimalityGap>& gaps) {
  std::array<PhaseGapSummary, 4> out;
  std::array<std::vector<double>, 4> ratio, diff;
  for (size_t i = 0; i < out.size(); ++i) out[i].phase = static_cast<TaskPhase>(i);
  for (const OptimalityGap& g : gaps) {
    const size_t i = static_cast<size_t>(g.phase);
    ++out[i].steps;
    if (g.status == NlpStatus::kFailure) {
      ++out[i].failures;
      continue;
    }
    if (g.status == NlpStatus::kMaxIterations) ++out[i].max_iterations;
    ratio[i].push_back(g.ratio);
    diff[i].push_back(g.difference);
  }
  for (size_t i = 0; i < out.size(); ++i) {
    if (ratio[i].empty()) continue;
    out[i].ratio_p50 = percentile(ratio[i], 50);
    out[i].ratio_p90 = percentile(ratio[i], 90);
    out[i].ratio_max = percentile(ratio[i], 100);
    out[i].difference_p50 = percentile(diff[i], 50);
    out[i].difference_p90 = percentile(diff[i], 90);
    out[i].difference_max = percentile(diff[i], 100);
  }
  return out;
}

}  // namespace foresight::mpc
