#include "apps/identify/identify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "config.h"
#include "estimator/estimator_config.h"
#include "mpc/controller_config.h"
#include "mpc/stiffness.h"
#include "planner/excitation.h"
#include "plant/plant.h"
#include "plant/plant_config.h"

namespace foresight::estimator {

config::IdentifyConfig default_identify() {
  config::IdentifyConfig c;
  *c.mutable_plant() = default_plant();
  c.mutable_plant()->set_contact_off(true);  // no wall: the regressor holds in free motion only
  c.mutable_plant()->mutable_environment()->set_wall_x_m(10.0);
  c.mutable_plant()->clear_start_tip_m();
  c.mutable_plant()->add_start_tip_m(0.28);
  c.mutable_plant()->add_start_tip_m(0.05);
  *c.mutable_controller() = default_controller("stiffness");
  *c.mutable_rls() = default_rls();
  c.mutable_rls()->set_forgetting(1.0);  // one experiment, constant parameters: keep all the data
  *c.mutable_excitation() = planner::default_excitation();
  c.set_duration_s(60.0);
  c.set_log_period_s(0.1);
  return c;
}

config::IdentifyConfig without_sensor_effects(config::IdentifyConfig c) {
  auto* p = c.mutable_plant();
  p->mutable_actuators()->set_enabled(false);
  p->mutable_encoders()->set_enabled(false);
  p->mutable_force_sensor()->set_enabled(false);
  p->mutable_force_sensor()->set_platform_modes(false);
  c.mutable_rls()->set_actuator_bandwidth_hz(0.0);
  return c;
}

void validate_identify(const config::IdentifyConfig& c) {
  validate(c.plant(), nullptr);
  validate(c.controller(), nullptr);
  validate(c.rls(), nullptr);
  Checker k(c, nullptr);
  k.positive("duration_s").positive("log_period_s");
  if (c.controller().kind() != "stiffness") k.fail("controller.kind", "must be stiffness (thesis §6.2.2)");
  if (std::abs(c.plant().runtime().control_period_s() - c.rls().runtime().control_period_s()) > 1e-12)
    k.fail("rls.runtime.control_period_s", "must equal plant.runtime.control_period_s");
  k.throw_if_any();
}

IdentifyResult run_identify(const config::IdentifyConfig& cfg) {
  const double period_s = cfg.plant().runtime().control_period_s();
  const plant::PlantModel pm = plant::make_plant_model(cfg.plant());
  plant::PlantData pd;
  plant::reset(pm, &pd);
  mpc::StiffnessController stiffness(cfg.controller());  // eq 3.17 (thesis §6.2.2)
  mpc::Controller* controller = &stiffness;
  const RlsModel rm = make_rls_model(cfg.rls());
  RlsData rd = make_rls_data(rm);
  const planner::ExcitationModel em = planner::make_excitation_model(cfg.excitation(), period_s);
  planner::ExcitationData ed;
  planner::reset(em, &ed);

  IdentifyResult r;
  r.truth << pm.arm.theta1_kgm2, pm.arm.theta2_kgm2, pm.arm.theta3_kgm2, pm.friction.kinetic_nm[0], pm.friction.kinetic_nm[1];
  const uint64_t n = static_cast<uint64_t>(std::llround(cfg.duration_s() / period_s));
  const uint64_t log_every = std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(cfg.log_period_s() / period_s)));
  r.history.reserve(static_cast<size_t>(n / log_every + 2));
  r.tip_min_m = r.tip_max_m = plant::outputs(pd).tip_m;
  double err2 = 0.0;
  mpc::RefSample ref;
  mpc::ControllerInput in;
  in.ref = &ref;
  in.ref_count = 1;
  in.ref_period_s = period_s;
  mpc::ControllerOutput out;
  for (uint64_t k = 0; k < n; ++k) {
    const plant::PlantOutputs& o = plant::outputs(pd);
    const planner::ExcitationSample ex = planner::excitation_step(em, &ed);
    ref.pos_m = ex.pos_m;
    ref.vel_m_s = ex.vel_m_s;
    ref.force_n = 0.0;
    in.t_s = static_cast<double>(k) * period_s;
    in.q_rad = o.q_meas_rad;
    in.qd_rad_s = o.qd_meas_rad_s;
    controller->step(in, &out);
    rls_step(rm, &rd, o.q_meas_rad, out.tau_nm, o.contact_force_n.norm() == 0.0);
    r.tip_min_m = r.tip_min_m.cwiseMin(o.tip_m);
    r.tip_max_m = r.tip_max_m.cwiseMax(o.tip_m);
    err2 += (o.tip_m - ex.pos_m).squaredNorm();
    if (o.contact_force_n.norm() > 0.0) r.contact = true;
    if (k % log_every == 0) r.history.push_back({in.t_s, rd.rls.theta, rd.rls.p.trace(), rd.rls.updates});
    plant::step_control_period(pm, &pd, out.tau_nm);
  }
  r.history.push_back({static_cast<double>(n) * period_s, rd.rls.theta, rd.rls.p.trace(), rd.rls.updates});
  r.theta = rd.rls.theta;
  r.covariance = rd.rls.p;
  r.steps = n;
  r.updates = rd.rls.updates;
  r.tracking_rms_m = n > 0 ? std::sqrt(err2 / static_cast<double>(n)) : 0.0;
  r.clamped_commands = plant::outputs(pd).clamped_commands;
  r.convergence = rls_convergence(rm, r.theta, r.covariance, r.updates);
  return r;
}

std::string model_params_text(const IdentifyResult& r, const std::string& how) {
  std::ostringstream s;
  s << "# Identified arm parameters (eq 6.12): theta1..theta3 kg*m^2, theta4, theta5 N*m.\n";
  s << "# " << how << "\n";
  s << "# " << r.updates << " RLS updates over " << r.steps << " steps.\n";
  s.precision(6);
  for (int i = 0; i < 5; ++i) {
    s << "# theta" << i + 1 << " = " << r.theta[i] << " (sd " << std::sqrt(std::max(0.0, r.covariance(i, i)))
      << "; plant truth " << r.truth[i] << ", error " << r.error_pct(i) << " %)\n";
  }
  // Only θ: the file is merged over a controller's model, whose arm lengths must stay.
  char line[256];
  std::snprintf(line, sizeof line, "theta: [%.17g, %.17g, %.17g, %.17g, %.17g]\n", r.theta[0], r.theta[1], r.theta[2],
                r.theta[3], r.theta[4]);
  s << line;
  return s.str();
}

}  // namespace foresight::estimator
