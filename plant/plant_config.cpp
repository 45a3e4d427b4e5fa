#include "plant_config.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace foresight {

config::ArmConfig default_arm() {  // Table 6.1
  config::ArmConfig a;
  a.set_l1_m(0.2195);
  a.set_l2_m(0.271);
  a.set_r1_m(0.16);
  a.set_r2_m(0.13);
  a.set_m1_kg(12.88);
  a.set_m2_kg(4.05);
  a.set_i1_kgm2(0.2);
  a.set_i2_kgm2(0.04);
  return a;
}

config::EnvironmentConfig default_environment() {  // docs/design.md §5
  config::EnvironmentConfig e;
  e.set_wall_x_m(0.40);
  e.set_tip_radius_m(0.01);
  e.set_stiffness_n_m(5.0e4);
  e.set_restitution(0.5);
  e.set_mu_kinetic(0.2);
  e.set_mu_static(0.2);
  e.set_law(config::RESTITUTION);
  e.set_unload_band_m_s(0.002);
  e.set_restitution_speed_m_s(0.5);
  e.set_smooth_width_m(2.0e-4);
  e.set_restitution_exponent(2.0);
  e.set_smooth_exponent(2.0);
  e.set_surface_stick_band_m_s(1.0e-4);
  return e;
}

config::PlantConfig default_plant() {
  config::PlantConfig p;
  *p.mutable_runtime() = default_runtime();
  p.mutable_dds();
  *p.mutable_arm() = default_arm();
  auto* f = p.mutable_friction();
  f->set_model(config::COULOMB_STICTION);
  set2(f->mutable_kinetic_nm(), 4.386, 0.01492);               // Table 6.2
  set2(f->mutable_static_nm(), 1.1 * 4.386, 1.1 * 0.01492);   // docs/design.md §5
  set2(f->mutable_viscous_nm_s_rad(), 0.0, 0.0);
  f->set_stick_band_rad_s(1.0e-4);
  f->set_stribeck_speed_rad_s(0.01);
  f->set_stribeck_exponent(2.0);
  f->set_lugre_sigma0_nm_rad(1.0e4);
  f->set_lugre_sigma1_nm_s_rad(10.0);
  *p.mutable_environment() = default_environment();
  auto* in = p.mutable_integrator();
  in->set_step_s(0.0005);
  in->set_contact_substeps(8);
  in->set_locate_onset(true);
  auto* a = p.mutable_actuators();
  a->set_enabled(true);
  a->set_bandwidth_hz(120.0);
  a->set_resolution_bits(8);
  set2(a->mutable_limit_nm(), 90.0, 10.0);
  auto* e = p.mutable_encoders();
  e->set_enabled(true);
  set2(e->mutable_counts_per_rev(), 640000.0, 409600.0);
  e->set_velocity_filter_hz(200.0);
  auto* s = p.mutable_force_sensor();
  s->set_enabled(true);
  set2(s->mutable_offset_n(), 2.0, -1.0);
  s->set_noise_n(0.05);
  s->set_filter_hz(120.0);
  s->set_sample_hz(400.0);
  s->set_resolution_bits(12);
  s->set_range_n(100.0);
  s->set_platform_modes(false);
  set2(s->mutable_mode_hz(), 25.0, 30.0);
  s->set_mode_damping(0.02);
  set2(p.mutable_start_tip_m(), 0.30, 0.10);
  p.set_seed(1);
  return p;
}

void check_environment(Checker& c, const std::string& e) {
  c.in_range(e + ".wall_x_m", -10.0, 10.0).in_range(e + ".tip_radius_m", 1e-5, 1.0)
      .in_range(e + ".stiffness_n_m", 1.0, 1e9)
      .in_range(e + ".restitution", 1e-6, 1.0).non_negative(e + ".mu_kinetic")
      .non_negative(e + ".mu_static").non_negative(e + ".unload_band_m_s")
      .positive(e + ".restitution_speed_m_s").positive(e + ".smooth_width_m")
      .non_negative(e + ".surface_stick_band_m_s").in_range(e + ".restitution_exponent", 0.1, 20.0)
      .in_range(e + ".smooth_exponent", 0.1, 20.0);
}
void check_arm(Checker& c, const std::string& a) {
  // What an arm on a bench can be: links up to 5 m, masses up to 1000 kg, inertias to 1000 kg·m²
  // (a 1e308 m link gave NaN torques that a run sent as zero for all its steps).
  for (const char* f : {"l1_m", "l2_m", "r1_m", "r2_m"}) c.in_range(a + "." + f, 1e-4, 5.0);
  for (const char* f : {"m1_kg", "m2_kg"}) c.in_range(a + "." + f, 1e-4, 1000.0);
  for (const char* f : {"i1_kgm2", "i2_kgm2"}) c.in_range(a + "." + f, 1e-7, 1000.0);
}

void validate(const config::PlantConfig& p, const ConfigSource* src) {
  Checker c(p, src);
  check_runtime(c, "");
  check_arm(c, "arm");
  check_environment(c, "environment");
  c.count("friction.kinetic_nm", 2, 2).count("friction.static_nm", 2, 2)
      .non_negative("friction.kinetic_nm").non_negative("friction.static_nm")
      .count("friction.viscous_nm_s_rad", 0, 2).non_negative("friction.viscous_nm_s_rad")
      .positive("friction.stick_band_rad_s").positive("friction.stribeck_speed_rad_s")
      .in_range("friction.stribeck_exponent", 0.1, 20.0)
      .positive("integrator.step_s").in_range("integrator.contact_substeps", 1, 1000)
      .count("actuators.limit_nm", 2, 2).positive("actuators.limit_nm")
      .positive("actuators.bandwidth_hz").in_range("actuators.resolution_bits", 1, 32)
      .count("encoders.counts_per_rev", 2, 2).positive("encoders.counts_per_rev")
      .non_negative("encoders.velocity_filter_hz")
      .count("force_sensor.offset_n", 2, 2).finite("force_sensor.offset_n")
      .non_negative("force_sensor.noise_n").positive("force_sensor.filter_hz")
      .positive("force_sensor.sample_hz").in_range("force_sensor.resolution_bits", 1, 32)
      .positive("force_sensor.range_n").positive("force_sensor.mode_hz")
      .in_range("force_sensor.mode_damping", 0.0, 1.0)
      .count("q0_rad", 0, 2).finite("q0_rad").count("start_tip_m", 0, 2).finite("start_tip_m");
  if (p.q0_rad_size() == 1) c.fail("q0_rad", "needs 2 values");
  if (p.q0_rad_size() == 0 && p.start_tip_m_size() != 2) c.fail("start_tip_m", "needs 2 values when q0_rad is empty");
  if (p.q0_rad_size() == 0 && p.start_tip_m_size() == 2) {
    // The arm reaches the annulus |l1 - l2| <= |p| <= l1 + l2 only.
    const double d = std::hypot(p.start_tip_m(0), p.start_tip_m(1));
    const double reach = p.arm().l1_m() + p.arm().l2_m(), inner = std::abs(p.arm().l1_m() - p.arm().l2_m());
    if (std::isfinite(d) && (d > reach + 1e-6 || d < inner - 1e-6))
      c.fail("start_tip_m", "is " + std::to_string(d) + " m from the base, outside the arm's reach [" +
                                std::to_string(inner) + ", " + std::to_string(reach) + "] m");
  }
  for (int i = 0; i < std::min(p.friction().kinetic_nm_size(), p.friction().static_nm_size()); ++i)
    if (p.friction().static_nm(i) < p.friction().kinetic_nm(i))
      c.fail("friction.static_nm", "must be >= friction.kinetic_nm joint by joint");
  const double ratio = p.runtime().control_period_s() / p.integrator().step_s();
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1)
    c.fail("integrator.step_s", "must divide runtime.control_period_s into a whole number of steps");
  c.all_finite().throw_if_any();
}

}  // namespace foresight
