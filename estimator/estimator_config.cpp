#include "estimator_config.h"

#include "plant/plant_config.h"

namespace foresight {

config::ForceEstimatorConfig default_force_estimator() {
  config::ForceEstimatorConfig f;
  *f.mutable_runtime() = default_runtime();
  f.mutable_dds();
  f.set_bias_window_s(1.0);
  f.set_butterworth_order(2);
  f.set_cutoff_hz(50.0);
  f.set_notch_q(2.0);
  f.set_contact_on_n(2.0);
  f.set_contact_off_n(1.0);
  f.set_sample_hz(1000.0);
  set2(f.mutable_notch_hz(), 25.0, 30.0);  // platform modes (§6.2.4); lag in docs/estimators.md
  *f.mutable_arm() = default_arm();
  f.set_onset_lookback_s(0.064);
  f.set_rebias_after_contact(false);
  return f;
}

config::RlsConfig default_rls() {
  config::RlsConfig r;
  *r.mutable_runtime() = default_runtime();
  r.mutable_dds();
  r.set_forgetting(0.9995);
  r.set_covariance_max(1.0e-2);  // long-run trace bound of P (θ² units); see docs/estimators.md
  r.set_covariance_init(100.0);
  for (double t : {0.833, 0.1084, 0.1156, 0.0, 0.0}) r.add_theta0(t);  // eq 6.14
  r.set_min_speed_rad_s(0.05);
  r.set_derivative_cutoff_hz(20.0);
  r.set_publish_period_s(0.01);
  set2(r.mutable_torque_noise_nm(), 0.2, 0.02);  // 8-bit amplifier steps / √12, N·m
  r.set_actuator_bandwidth_hz(120.0);
  r.set_holdoff_s(0.05);
  r.set_skip_in_contact(true);
  r.set_covariance_min_eig(0.0);
  r.set_min_accel_rad_s2(1.0);
  return r;
}

void validate(const config::ForceEstimatorConfig& f, const ConfigSource* src) {
  Checker c(f, src);
  check_runtime(c, "");
  c.non_negative("bias_window_s").in_range("butterworth_order", 1, 8).positive("sample_hz")
      .in_range("cutoff_hz", 1e-6, 0.499 * f.sample_hz()).count("notch_hz", 0, 4)
      .in_range("notch_hz", 1e-6, 0.499 * f.sample_hz()).positive("notch_q")
      .finite("contact_on_n").finite("contact_off_n").in_range("onset_lookback_s", 1e-3, 0.5);
  check_arm(c, "arm");
  if (!(f.contact_off_n() < f.contact_on_n())) c.fail("contact_off_n", "must be below contact_on_n (hysteresis)");
  c.all_finite().throw_if_any();
}

void validate(const config::RlsConfig& r, const ConfigSource* src) {
  Checker c(r, src);
  check_runtime(c, "");
  c.in_range("forgetting", 1e-3, 1.0).positive("covariance_max").positive("covariance_init")
      .count("theta0", 5, 5).finite("theta0").non_negative("min_speed_rad_s")
      .in_range("derivative_cutoff_hz", 1e-3, 0.499 / r.runtime().control_period_s()).positive("publish_period_s")
      .count("torque_noise_nm", 2, 2).positive("torque_noise_nm").non_negative("actuator_bandwidth_hz")
      .in_range("holdoff_s", 0.0, 10.0).non_negative("covariance_min_eig")
      .non_negative("min_accel_rad_s2");
  c.all_finite().throw_if_any();
}

}  // namespace foresight
