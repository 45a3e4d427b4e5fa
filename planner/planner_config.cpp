#include "planner_config.h"

#include <cmath>
#include <string>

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
  return p;
}

void validate(const config::Scenario& s, const ConfigSource* src) {
  Checker c(s, src);
  c.count("start_m", 2, 2).finite("start_m").count("segment", 1, 100000);
  check_environment(c, "environment");
  c.in_range("static_friction_ratio", 1.0, 10.0);
  double prev = 0;
  for (int i = 0; i < s.segment_size(); ++i) {
    const auto& g = s.segment(i);
    const std::string at = "segment";
    if (!(g.t_end_s() > prev))
      c.fail(at, "number " + std::to_string(i) + " ends at " + std::to_string(g.t_end_s()) +
                     " s, not after the previous end " + std::to_string(prev) + " s");
    if (g.to_m_size() != 0 && g.to_m_size() != 2) c.fail(at, "number " + std::to_string(i) + ": to_m needs 0 or 2 values");
    if (!std::isfinite(g.force_n()) || g.force_n() < 0) c.fail(at, "number " + std::to_string(i) + ": force_n must be >= 0");
    prev = g.t_end_s();
  }
  c.throw_if_any();
}

void validate(const config::PlannerConfig& p, const ConfigSource* src) {
  Checker c(p, src);
  check_runtime(c, "");
  c.in_range("horizon_samples", 1, 1024).positive("sample_period_s");
  c.throw_if_any();
  if (p.scenario_file().empty()) validate(p.scenario(), src);
}

}  // namespace foresight
