#include "sim_plant.h"

#include <cmath>

namespace foresight::plant {

SimPlant::SimPlant(const config::PlantConfig& cfg) : model_(make_plant_model(cfg)) { plant::reset(model_, &data_); }

void SimPlant::reset() { plant::reset(model_, &data_); }

void SimPlant::read(PlantReading* r) {
  const PlantOutputs& o = outputs(data_);
  auto& js = r->joint_state;
  auto& raw = r->raw_wrench;
  auto& tr = r->truth;
  for (int i = 0; i < 2; ++i) {
    js.q_rad[i] = o.q_meas_rad[i];
    js.qd_rad_s[i] = o.qd_meas_rad_s[i];
    raw.force_n[i] = o.force_meas_n[i];
    tr.q_rad[i] = o.q_rad[i];
    tr.qd_rad_s[i] = o.qd_rad_s[i];
    tr.tip_m[i] = o.tip_m[i];
    tr.tip_vel_m_s[i] = o.tip_vel_m_s[i];
    tr.contact_force_n[i] = o.contact_force_n[i];
    tr.tau_applied_nm[i] = o.tau_applied_nm[i];
    tr.joint_stuck[i] = o.joint_stuck[i];
  }
  raw.fresh = o.force_fresh;
  tr.penetration_m = o.penetration_m;
  tr.surface_stuck = o.surface_stuck;
}

void SimPlant::write(const double tau_nm[2]) { step_control_period(model_, &data_, Vec2(tau_nm[0], tau_nm[1])); }

bool SimPlant::failed() const {
  const PlantOutputs& o = outputs(data_);
  return !std::isfinite(o.tip_m[0]) || !std::isfinite(o.tip_m[1]);
}

PlantHealth SimPlant::health() const {
  const PlantOutputs& o = outputs(data_);
  PlantHealth h;
  h.clamped = o.clamped_commands;
  if (failed()) {
    h.failed = true;
    h.message = "the plant's state is no longer finite";
  }
  return h;
}

}  // namespace foresight::plant
