#include "friction.h"

namespace foresight::plant {

JointFrictionParams joint_friction_params(const config::JointFrictionConfig& f) {
  JointFrictionParams p;
  p.model = f.model();
  for (int i = 0; i < 2; ++i) {
    p.kinetic_nm[i] = i < f.kinetic_nm_size() ? f.kinetic_nm(i) : 0.0;
    p.static_nm[i] = i < f.static_nm_size() ? f.static_nm(i) : 0.0;
    p.viscous_nm_s_rad[i] = i < f.viscous_nm_s_rad_size() ? f.viscous_nm_s_rad(i) : 0.0;
  }
  if (p.model == config::NONE) {
    p.kinetic_nm.setZero();
    p.static_nm.setZero();
    p.viscous_nm_s_rad.setZero();
  }
  p.stick_band_rad_s = f.stick_band_rad_s();
  p.stribeck_speed_rad_s = f.stribeck_speed_rad_s();
  p.stribeck_exponent = f.stribeck_exponent();
  p.lugre_sigma0_nm_rad = f.lugre_sigma0_nm_rad();
  p.lugre_sigma1_nm_s_rad = f.lugre_sigma1_nm_s_rad();
  return p;
}

}  // namespace foresight::plant
