#include "planner_config.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli.h"
#include "foresight_bounds.h"  // the Reference horizon's bound, read from the IDL
#include "plant/plant_config.h"

namespace foresight {

config::Scenario thesis_scenario() {  // docs/design.md §5 (figure 6.7)
  config::Scenario s;
  s.set_name("thesis");
  s.add_start_m(0.30);
  s.add_start_m(0.10);
  auto seg = [&](double t_end, double x, double y, double f, double f_step, bool contact) {
    auto* g = s.add_segment();
    g->set_t_end_s(t_end);
    g->add_to_m(x);
    g->add_to_m(y);
    g->set_force_n(f);
    g->set_force_step_s(f_step);
    g->set_contact_expected(contact);
  };
  seg(1.0, 0.30, 0.10, 0, 0, false);     // hold A
  seg(2.0, 0.30, -0.05, 0, 0, false);    // A -> B
  seg(3.0, 0.395, -0.05, 0, 0, true);    // approach, 5 mm past the contact point
  seg(4.5, 0.395, -0.05, 10, 3.2, true); // hold, force step at 3.2 s
  seg(6.5, 0.395, 0.10, 10, 0, true);    // slide under 10 N
  seg(7.0, 0.30, 0.10, 0, 0, true);      // retreat
  seg(8.0, 0.30, 0.10, 0, 0, false);     // hold
  *s.mutable_environment() = default_environment();
  s.set_static_friction_ratio(1.1);
  return s;
}

config::PlannerConfig default_planner() {
  config::PlannerConfig p;
  *p.mutable_runtime() = default_runtime();
  p.mutable_dds();
  *p.mutable_scenario() = thesis_scenario();
  p.set_horizon_samples(161);  // 0.08 s at 0.5 ms: enough for every controller's horizon
  p.set_sample_period_s(0.0005);
  auto* a = p.mutable_approach();  // docs/controllers.md, "A wall the scenario is unsure of"
  a->set_force_ratio(1.5);         // the force goal: the largest force at most 1.5 × the request
  a->set_sensing_lag_s(0.012);     // the force estimator's filter lag (docs/estimators.md)
  a->set_decel_m_s2(5.0);
  *a->mutable_arm() = default_plant().arm();
  return p;
}

void validate(const config::Scenario& s, const ConfigSource* src) {
  Checker c(s, src);
  c.count("start_m", 2, 2).finite("start_m").count("segment", 1, 100000);
  check_environment(c, "environment");
  c.in_range("static_friction_ratio", 1.0, 10.0).in_range("wall_uncertainty_m", 0.0, kMaxPressDepthM);
  double prev = 0;
  for (int i = 0; i < s.segment_size(); ++i) {
    const auto& g = s.segment(i);
    const std::string at = "segment";
    if (!std::isfinite(g.t_end_s()))
      c.fail_at(at, i, "t_end_s must be finite (got " + std::to_string(g.t_end_s()) + ")");
    else if (!(g.t_end_s() > prev))
      c.fail_at(at, i, "ends at " + std::to_string(g.t_end_s()) +
                     " s, not after the previous end " + std::to_string(prev) + " s");
    if (g.to_m_size() != 0 && g.to_m_size() != 2) c.fail_at(at, i, "to_m needs 0 or 2 values");
    if (!std::isfinite(g.force_n()) || g.force_n() < 0) c.fail_at(at, i, "force_n must be finite and >= 0");
    for (int k = 0; k < g.to_m_size(); ++k)
      if (!std::isfinite(g.to_m(k))) c.fail_at(at, i, "to_m must be finite");
    if (!std::isfinite(g.force_step_s()) || g.force_step_s() < 0)
      c.fail_at(at, i, "force_step_s must be finite and >= 0");
    if (std::isfinite(g.t_end_s()) && g.t_end_s() > kMaxRunDurationS)
      c.fail_at(at, i, "ends at " + std::to_string(g.t_end_s()) + " s, past the longest run there is, " +
                           std::to_string(kMaxRunDurationS) + " s");
    if (std::isfinite(g.t_end_s())) prev = g.t_end_s();
  }
  c.all_finite().throw_if_any();
}

void validate(const config::PlannerConfig& p, const ConfigSource* src) {
  Checker c(p, src);
  check_runtime(c, "");
  c.in_range("horizon_samples", 1, kReferenceHorizonMax).positive("sample_period_s");
  c.in_range("approach.force_ratio", 1.0, 100.0).in_range("approach.sensing_lag_s", 0.0, 1.0)
      .in_range("approach.decel_m_s2", 0.01, 1000.0);
  check_arm(c, "approach.arm");
  c.all_finite().throw_if_any();
  if (p.scenario_file().empty()) validate(p.scenario(), nested_source(src, p, "scenario").get());
}

namespace {
std::string mm(double v_m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f mm", v_m * 1e3);
  return b;
}
}  // namespace

void validate(const config::Scenario& s, const config::ArmConfig& arm, const ConfigSource* src) {
  validate(s, src);
  const double reach = arm.l1_m() + arm.l2_m();
  const double inner = std::abs(arm.l1_m() - arm.l2_m());
  const double wall = s.environment().wall_x_m();
  const double r = s.environment().tip_radius_m();
  std::vector<std::string> errors;
  auto where = [&](const char* field, int i) { return src ? src->where(s, field, i) : std::string("<scenario>"); };
  // A pose the arm can take: within the annulus of its two links (a margin of 1 µm for rounding).
  auto reachable = [&](double x, double y, const std::string& at, const std::string& what) {
    const double d = std::hypot(x, y);
    if (d > reach + 1e-6)
      errors.push_back(at + ": " + what + " (" + std::to_string(x) + ", " + std::to_string(y) + ") m is " +
                       mm(d - reach) + " beyond the arm's reach l1 + l2 = " + std::to_string(reach) + " m");
    else if (d < inner - 1e-6)
      errors.push_back(at + ": " + what + " (" + std::to_string(x) + ", " + std::to_string(y) + ") m is inside the " +
                       "arm's inner limit |l1 - l2| = " + std::to_string(inner) + " m");
  };
  const double x0 = s.start_m(0), y0 = s.start_m(1);
  reachable(x0, y0, where("start_m", 0), "start_m");
  if (!(x0 + r < wall))
    errors.push_back(where("start_m", 0) + ": start_m x + tip_radius_m = " + std::to_string(x0 + r) +
                     " m is not clear of the wall at environment.wall_x_m = " + std::to_string(wall) +
                     " m: the run would start inside the wall");
  double x = x0, y = y0;
  for (int i = 0; i < s.segment_size(); ++i) {
    const auto& g = s.segment(i);
    if (g.to_m_size() == 2) {
      x = g.to_m(0);
      y = g.to_m(1);
    }
    const std::string at = where("segment", i);
    const std::string name = "segment " + std::to_string(i) + " target";
    reachable(x, y, at, name);
    // A segment that neither asks for force nor expects contact must stay off the wall; one that
    // presses may aim a little past the contact point (the thesis aims 5 mm past it).
    const bool presses = g.force_n() > 0 || g.contact_expected();
    if (!presses && !(x + r < wall))
      errors.push_back(at + ": " + name + " x + tip_radius_m = " + std::to_string(x + r) +
                       " m touches the wall at " + std::to_string(wall) +
                       " m but the segment requests no force and expects no contact");
    if (presses && x + r > wall + kMaxPressDepthM)
      errors.push_back(at + ": " + name + " is " + mm(x + r - wall) + " past the contact point (at most " +
                       mm(kMaxPressDepthM) + ")");
  }
  if (errors.empty()) return;
  std::string all;
  for (const auto& e : errors) all += e + "\n";
  throw ConfigError(all);
}

config::Scenario load_scenario(const std::string& path, const config::ArmConfig& arm) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ConfigError(path + ": is a directory, not a Scenario file");
  // The segments come from the file alone: a file without any is refused, not filled in.
  config::Scenario s = thesis_scenario();
  s.clear_segment();
  auto src = merge_file(path, &s);
  if (src->text().find_first_not_of(" \t\r\n") == std::string::npos)
    throw ConfigError(path + ": is empty (a Scenario needs at least one segment)");
  validate(s, arm, src.get());
  return s;
}

config::Scenario planner_scenario(const config::PlannerConfig& p, const std::string& config_path,
                                  const ConfigSource* src, const config::ArmConfig& arm) {
  if (p.scenario_file().empty()) {
    validate(p.scenario(), arm, nested_source(src, p, "scenario").get());
    return p.scenario();
  }
  const std::string file = resolve_path(config_dir(config_path), p.scenario_file());
  try {
    return load_scenario(file, arm);
  } catch (const ConfigError& e) {
    const std::string at = src ? src->where(p, "scenario_file") : (config_path.empty() ? "<planner>" : config_path);
    throw ConfigError(at + ": field 'scenario_file' is refused:\n" + e.what());
  }
}

config::PlantConfig plant_config_for(const config::Scenario& s, const PlantVariant& v, config::PlantConfig pc) {
  *pc.mutable_environment() = s.environment();
  auto* env = pc.mutable_environment();
  env->set_wall_x_m(s.environment().wall_x_m() + v.wall_offset_m);
  env->set_stiffness_n_m(s.environment().stiffness_n_m() * v.stiffness_scale);
  env->set_mu_kinetic(s.environment().mu_kinetic() * v.friction_scale);
  env->set_mu_static(s.environment().mu_static() * v.friction_scale);
  if (v.restitution >= 0) env->set_restitution(v.restitution);
  for (int i = 0; i < 2; ++i) pc.mutable_friction()->set_static_nm(i, s.static_friction_ratio() * pc.friction().kinetic_nm(i));
  pc.clear_start_tip_m();
  pc.add_start_tip_m(s.start_m(0));
  pc.add_start_tip_m(s.start_m(1));
  pc.clear_q0_rad();
  return pc;
}

}  // namespace foresight
