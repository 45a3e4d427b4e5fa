#include "controller_config.h"

#include <cmath>
#include <string>
#include <utility>

#include "foresight_bounds.h"  // the NlpSolution's bound, read from the IDL
#include "mpc/controller.h"
#include "plant/plant_config.h"

namespace foresight {

config::ControllerConfig default_controller(const std::string& kind) {
  config::ControllerConfig c;
  *c.mutable_runtime() = default_runtime();
  c.mutable_dds();
  c.set_kind(kind);
  auto* m = c.mutable_model();
  for (double t : {0.8893, 0.1356, 0.1705, 4.386, 0.01492}) m->add_theta(t);  // Table 6.2
  *m->mutable_arm() = default_arm();
  *c.mutable_model_environment() = default_environment();
  set2(c.mutable_torque_limit_nm(), 90.0, 10.0);
  c.set_use_filtered_force(false);
  auto* st = c.mutable_stiffness();
  set2(st->mutable_kp_n_m(), 2000.0, 2000.0);
  set2(st->mutable_kd_n_s_m(), 80.0, 80.0);
  st->set_force_gain(0.0);
  auto* im = c.mutable_impedance();
  set2(im->mutable_kp_n_m(), 2000.0, 2000.0);
  set2(im->mutable_kd_n_s_m(), 80.0, 80.0);
  set2(im->mutable_mass_kg(), 2.0, 2.0);
  im->set_force_kp(0.5);
  im->set_force_ki(20.0);
  auto* hy = c.mutable_hybrid();
  set2(hy->mutable_kp_n_m(), 2000.0, 2000.0);
  set2(hy->mutable_kd_n_s_m(), 80.0, 80.0);
  hy->set_force_kp(0.5);
  hy->set_force_ki(20.0);
  auto* em = c.mutable_empi();  // eq 6.31
  for (double q : {2e5, 2e5, 200.0, 200.0, 50.0}) em->add_q1(q);
  set2(em->mutable_q2(), 0.0, 0.0);
  em->set_horizon_s(0.02);
  em->set_step_s(0.0005);
  em->set_gamma_x(4.0);
  em->set_gamma_v(1.0);
  em->set_gamma_f(0.03);
  em->set_max_iterations(40);
  em->set_tolerance(1e-6);
  em->set_friction_band_rad_s(0.01);
  // Every other setting at the value the law uses: none of them stands for another value. Those
  // only `empi` reads (the thesis's law and `pi` have none of its additions) are `empi`'s own
  // where they are not a switch; the switches (gains, speeds, costs) are off here.
  em->set_predicted_band_rad_s(0.01);  // as friction_band_rad_s
  em->set_static_friction_ratio(1.0);
  em->set_stick_band_rad_s(0.002);
  em->set_surface_band_m_s(0.002);
  em->set_contact_preload_n(1.0);      // `empi` and `nlp`
  em->set_contact_force_n(1.0);
  em->set_contact_release_s(0.05);
  em->set_force_rise_s(0.03);
  em->set_force_lag_s(0.012);          // the force filter's lag (docs/estimators.md), as stiffness_delay_s
  em->set_wall_reset_sigma_m(6e-4);
  em->set_seek_ramp_m(1e-4);
  em->set_approach_decel_m_s2(10.0);
  // The wall estimator (mpc/wall_estimator.h; `empi` and `nlp`).
  em->set_stiffness_delay_s(0.012);
  em->set_stiffness_forgetting(0.999);
  em->set_wall_sigma_m(1e-4);
  em->set_stiffness_sigma(1.0);
  if (kind == "empi") {  // the improved law (mpc/empi.h); tuning from the closed-loop fixture
    em->set_max_iterations(6);
    em->set_tolerance(1e-4);
    em->set_contact_preload_n(1.0);
    em->set_predicted_band_rad_s(0.001);
    em->set_disturbance_gain(0.1);
    em->set_force_ki(8.0);
    em->set_surface_band_m_s(2e-4);
    // Wall stiffness and position estimated in contact (mpc/wall_estimator.h); a predicted gap
    // costs while engaged. Tuned over plant seeds 1-20 with closed_loop_tune (tests/fixtures).
    em->set_stiffness_delay_s(0.012);      // the force filter's lag (docs/estimators.md)
    em->set_stiffness_forgetting(1.0);     // none within a contact: each onset restarts the wall prior
    em->set_wall_sigma_m(2e-5);            // the onset position is good to ~20-30 µm at touch speed
    em->set_stiffness_sigma(4.0);
    em->set_gap_cost_n(5.0);
    em->set_contact_preload_depth_m(2e-5);  // 1 N at the believed K, 4 N at K ×4
    // Issue 13, tuned over plant seeds 1-20 of the robustness grid's cells (mpc_tune --variant
    // custom): 10 µm of gate floor (6-20 µm tried), an 11 mm/s seek (5, 8, 11, 15 mm/s tried) past
    // 50 µm beyond the found wall (0, 50, 100 µm tried).
    em->set_stiffness_gate_floor_m(1e-5);
    em->set_seek_speed_m_s(0.011);
    em->set_seek_margin_m(5e-5);
    em->set_seek_ramp_m(1e-4);
  }
  auto* bf = c.mutable_bfgs();  // eq 6.30
  for (double q : {1e4, 1e6, 0.1, 0.1, 10.0}) bf->add_q1(q);
  set2(bf->mutable_q2(), 0.0, 0.0);
  bf->set_horizon_s(0.04);
  bf->set_step_s(0.0005);
  bf->set_max_iterations(10);
  bf->set_tolerance(1e-4);
  auto* nl = c.mutable_nlp();
  for (double q : {1e4, 1e6, 0.1, 0.1, 10.0}) nl->add_q1(q);
  set2(nl->mutable_q2(), 1e-6, 1e-6);
  nl->set_horizon_s(0.04);
  nl->set_step_s(0.002);
  nl->set_max_iterations(100);
  nl->set_solve_period_s(0.05);
  nl->set_hessian("gauss-newton");
  nl->set_friction_band_rad_s(0.02);
  nl->set_surface_band_m_s(0.005);
  nl->set_static_friction_ratio(1.1);
  nl->set_stribeck_speed_rad_s(0.01);
  nl->set_disturbance_gain(0.1);
  nl->set_smooth_width_m(5e-5);
  nl->set_resolve_steps(2);  // one NLP step (nlp.step_s) of control periods
  nl->set_warm_mu_init(1e-6);
  return c;
}

void validate(const config::ControllerConfig& k, const ConfigSource* src) {
  Checker c(k, src);
  check_runtime(c, "");
  c.one_of("kind", mpc::controller_kind_names());  // the kinds make_controller builds
  c.count("model.theta", 5, 5).in_range("model.theta", -1e3, 1e3).count("torque_limit_nm", 2, 2)
      .in_range("torque_limit_nm", 1e-3, 1e4);
  // Gains and weights a controller of a real arm can have (kp: 1e308 passed once): bounded, so
  // that no product of them and a state overflows.
  for (const char* g : {"stiffness.kp_n_m", "stiffness.kd_n_s_m", "impedance.kp_n_m", "impedance.kd_n_s_m",
                        "hybrid.kp_n_m", "hybrid.kd_n_s_m"})
    c.in_range(g, 0.0, 1e8);
  for (const char* g : {"stiffness.force_gain", "impedance.force_kp", "impedance.force_ki", "impedance.mass_kg",
                        "hybrid.force_kp", "hybrid.force_ki", "empi.gamma_x", "empi.gamma_v", "empi.gamma_f",
                        "empi.force_ki", "empi.disturbance_gain"})
    c.in_range(g, 0.0, 1e4);
  for (const char* g : {"empi.q1", "empi.q2", "bfgs.q1", "bfgs.q2", "nlp.q1", "nlp.q2"}) c.in_range(g, 0.0, 1e12);
  for (const char* g : {"empi.horizon_s", "bfgs.horizon_s", "nlp.horizon_s"}) c.in_range(g, 1e-6, 10.0);
  check_arm(c, "model.arm");
  check_environment(c, "model_environment");
  c.count("stiffness.kp_n_m", 2, 2).non_negative("stiffness.kp_n_m")
      .count("stiffness.kd_n_s_m", 2, 2).non_negative("stiffness.kd_n_s_m");
  c.count("empi.q1", 5, 5).non_negative("empi.q1").count("empi.q2", 2, 2).non_negative("empi.q2")
      .positive("empi.horizon_s").positive("empi.step_s").in_range("empi.max_iterations", 1, 10000);
  if (k.empi().dither_nm_size() != 0 && k.empi().dither_nm_size() != 2)
    c.fail("empi.dither_nm", "needs none (off) or one amplitude per joint (2), has " +
                                 std::to_string(k.empi().dither_nm_size()));
  c.count("bfgs.q1", 5, 5).non_negative("bfgs.q1").positive("bfgs.horizon_s").positive("bfgs.step_s");
  c.count("nlp.q1", 5, 5).non_negative("nlp.q1").count("nlp.q2", 2, 2).non_negative("nlp.q2").positive("nlp.horizon_s")
      .positive("nlp.step_s").positive("nlp.solve_period_s").in_range("nlp.max_iterations", 1, 100000)
      .one_of("nlp.hessian", {"", "gauss-newton", "limited-memory"}).non_negative("nlp.warm_mu_init")
      .finite("nlp.warm_mu_init").positive("nlp.friction_band_rad_s").positive("nlp.surface_band_m_s")
      .positive("nlp.stribeck_speed_rad_s").non_negative("nlp.disturbance_gain").positive("nlp.smooth_width_m");
  if (!(k.nlp().static_friction_ratio() >= 1.0))
    c.fail("nlp.static_friction_ratio", "must be >= 1 (static friction is at least the kinetic)");
  if (k.nlp().step_s() > 0 && k.nlp().resolve_steps() > std::llround(k.nlp().horizon_s() / k.nlp().step_s()))
    c.fail("nlp.resolve_steps", "must be at most the horizon's steps (nlp.horizon_s / nlp.step_s)");
  if (k.nlp().step_s() > 0 && k.nlp().horizon_s() / k.nlp().step_s() > kNlpSolutionMax + 0.5)
    c.fail("nlp.horizon_s", "is more than " + std::to_string(kNlpSolutionMax) +
                               " steps of nlp.step_s (NlpSolution's bound)");
  // Gains and tolerances: a negative gain drives away from the target, NaN or inf poisons the loop.
  c.non_negative("stiffness.force_gain")
      .non_negative("impedance.kp_n_m").non_negative("impedance.kd_n_s_m").non_negative("impedance.mass_kg")
      .non_negative("impedance.force_kp").non_negative("impedance.force_ki")
      .non_negative("hybrid.kp_n_m").non_negative("hybrid.kd_n_s_m").non_negative("hybrid.force_kp")
      .non_negative("hybrid.force_ki")
      .non_negative("empi.gamma_x").non_negative("empi.gamma_v").non_negative("empi.gamma_f")
      .non_negative("empi.disturbance_gain").non_negative("empi.contact_preload_n").non_negative("empi.force_ki")
      .non_negative("empi.stiffness_gate_floor_m").non_negative("empi.seek_speed_m_s").non_negative("empi.seek_margin_m")
      .non_negative("empi.approach_speed_m_s").non_negative("empi.approach_margin_m").non_negative("empi.dither_nm")
      .non_negative("empi.dither_band_rad_s").in_range("empi.stiffness_forgetting", 0.0, 1.0)
      .non_negative("empi.contact_preload_depth_m").non_negative("empi.gap_cost_n").non_negative("empi.torque_step_nm")
      .non_negative("empi.force_lag_s")
      .count("bfgs.q2", 0, 2).non_negative("bfgs.q2").in_range("bfgs.max_iterations", 1, 100000);
  // Settings the laws divide by or need above zero, where 0 once stood for a default value: a
  // configuration printed before every default was written out has 0 there. Refused, with what to
  // write instead.
  const auto& e = k.empi();
  const std::pair<const char*, double> once_default[] = {
      {"empi.tolerance", e.tolerance()},
      {"empi.friction_band_rad_s", e.friction_band_rad_s()},
      {"empi.predicted_band_rad_s", e.predicted_band_rad_s()},
      {"empi.static_friction_ratio", e.static_friction_ratio()},
      {"empi.stick_band_rad_s", e.stick_band_rad_s()},
      {"empi.surface_band_m_s", e.surface_band_m_s()},
      {"empi.contact_force_n", e.contact_force_n()},
      {"empi.contact_release_s", e.contact_release_s()},
      {"empi.wall_reset_sigma_m", e.wall_reset_sigma_m()},
      {"empi.seek_ramp_m", e.seek_ramp_m()},
      {"empi.approach_decel_m_s2", e.approach_decel_m_s2()},
      {"empi.stiffness_delay_s", e.stiffness_delay_s()},
      {"empi.stiffness_forgetting", e.stiffness_forgetting()},
      {"empi.wall_sigma_m", e.wall_sigma_m()},
      {"empi.stiffness_sigma", e.stiffness_sigma()},
      {"bfgs.tolerance", k.bfgs().tolerance()},
      {"nlp.warm_mu_init", k.nlp().warm_mu_init()},
  };
  for (const auto& [path, v] : once_default) {
    if (v == 0)
      c.fail(path, "must be > 0 (got 0; 0 no longer stands for a default: write the value, as "
                   "`foresight config --print-default controller` prints it)");
    else
      c.positive(path);
  }
  c.all_finite();
  c.throw_if_any();
}

}  // namespace foresight
